"""Snakemake: Table 1 of the identified model on every stand-in drive (rule catalyst_validate)."""
from iptm.catalyst_id.config import DriveChecks, MetricsConfig
from iptm.catalyst_id.run import STANDIN_LABEL, run_validate
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/catalyst_validate.py [--help]
    snakemake = mock_snakemake("catalyst_validate")

sm = snakemake
setup_logging(sm)
run_validate(sm.input.params, list(sm.input.drives), list(sm.params.roles),
             MetricsConfig.model_validate(dict(sm.params.metrics)), sm.output.table,
             sm.output.predictions, STANDIN_LABEL, names=list(sm.params.names),
             paper_reference=True, checks=DriveChecks.model_validate(dict(sm.params.checks)))
