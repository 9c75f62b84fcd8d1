"""Snakemake: identification/validation figure (rule catalyst_figure)."""
import logging

import pandas as pd

from iptm.catalyst_id.standin import STANDIN_LABEL
from iptm.io import read_parquet
from iptm.report.catalyst_figures import save_identification_validation_figure

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO,  # noqa: F821
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
sm = snakemake  # noqa: F821
save_identification_validation_figure(read_parquet(sm.input.predictions), pd.read_csv(sm.input.table),
                                      STANDIN_LABEL, [sm.output.png, sm.output.pdf])
