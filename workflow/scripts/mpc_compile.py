"""Rule mpc_compile: compile every MPC NLP structure of the sweep the cache lacks (runs beside the
traffic simulation; a report of what was compiled, found in the cache, or why nothing was)."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.control.nlp_compile import compile_ahead  # noqa: E402
from iptm.io import atomic_write_text  # noqa: E402

sm = snakemake  # noqa: F821
log = setup_logging(sm)
report = compile_ahead(sm.params.cfg, [(int(h), c, pv) for h, c, pv in sm.params.variants])
atomic_write_text(json.dumps(report, indent=1, sort_keys=True), sm.output.report)
log.info("mpc_compile: %s, %d NLP structures (%d compiled now)", report["status"], len(report["structures"]),
         sum(s["compiled_now"] for s in report["structures"]))
