"""Snakemake: identify Eq. 6 on the stand-in identification drives (rule catalyst_identify)."""
from iptm.catalyst_id.config import FitConfig
from iptm.catalyst_id.run import STANDIN_LABEL, run_identify
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/catalyst_identify.py [--help]
    snakemake = mock_snakemake("catalyst_identify")

sm = snakemake
setup_logging(sm)
run_identify(list(sm.input.drives), FitConfig.model_validate(dict(sm.params.fit)), sm.output.params,
             sm.output.report, STANDIN_LABEL, names=list(sm.params.names))
