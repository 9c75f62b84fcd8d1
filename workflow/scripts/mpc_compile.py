"""Rule mpc_compile: compile every MPC NLP structure of the sweep the cache lacks (runs beside the
traffic simulation; a report of what was compiled, found in the cache, or why nothing was)."""
import json

from iptm.control.nlp_compile import CompileSetup, compile_ahead
from iptm.config import validate_group
from iptm.io import atomic_write_text
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/mpc_compile.py [--help]
    snakemake = mock_snakemake("mpc_compile")

sm = snakemake
log = setup_logging(sm)
report = compile_ahead(CompileSetup.from_config(sm.params.cfg),
                       [(int(h), validate_group("conditions", c), pv) for h, c, pv in sm.params.variants])
atomic_write_text(json.dumps(report, indent=1, sort_keys=True), sm.output.report)
log.info("mpc_compile: %s, %d NLP structures (%d compiled now)", report["status"], len(report["structures"]),
         sum(s["compiled_now"] for s in report["structures"]))
