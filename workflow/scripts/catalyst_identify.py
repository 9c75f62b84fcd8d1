"""Snakemake: identify Eq. 6 on the stand-in identification drives (rule catalyst_identify)."""
import logging

from iptm.catalyst_id.config import FitConfig
from iptm.catalyst_id.run import STANDIN_LABEL, run_identify

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO,  # noqa: F821
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
sm = snakemake  # noqa: F821
run_identify(list(sm.input.drives), FitConfig.model_validate(dict(sm.params.fit)), sm.output.params,
             sm.output.report, STANDIN_LABEL, names=list(sm.params.names))
