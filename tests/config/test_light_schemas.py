"""Validating the config (every Snakemake start) imports the groups' schema modules only: no
scipy and no matplotlib (a schema lives in a light ``config.py``-style module of its stage)."""
from __future__ import annotations

import subprocess
import sys


def test_validating_the_config_imports_no_scipy_or_matplotlib():
    code = ("import sys\n"
            "from iptm.pipeline import workflow\n"          # what the Snakefile imports
            "from iptm.run.sweep import SweepSetup, expand, scenario_runs, sweep_trips\n"
            "from iptm.traffic.ego import representative\n"
            "from iptm.config import load_config, validate_config\n"
            "cfg = load_config()\n"
            "validate_config(cfg)\n"
            "expand(SweepSetup.from_config(cfg))\n"
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'scipy', 'matplotlib'}))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
