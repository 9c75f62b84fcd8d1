"""Snakemake: Table 1 of the identified model on every stand-in drive (rule catalyst_validate)."""
import logging

from iptm.catalyst_id.config import DriveChecks, MetricsConfig
from iptm.catalyst_id.run import STANDIN_LABEL, run_validate

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO,  # noqa: F821
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
sm = snakemake  # noqa: F821
run_validate(sm.input.params, list(sm.input.drives), list(sm.params.roles),
             MetricsConfig.model_validate(dict(sm.params.metrics)), sm.output.table,
             sm.output.predictions, STANDIN_LABEL, names=list(sm.params.names),
             paper_reference=True, checks=DriveChecks.model_validate(dict(sm.params.checks)))
