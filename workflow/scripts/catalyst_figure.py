"""Snakemake: identification/validation figure (rule catalyst_figure)."""
import pandas as pd

from iptm.catalyst_id.standin import STANDIN_LABEL
from iptm.io import read_parquet
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.catalyst_figures import save_identification_validation_figure

if "snakemake" not in globals():  # run on its own: python workflow/scripts/catalyst_figure.py [--help]
    snakemake = mock_snakemake("catalyst_figure")

sm = snakemake
setup_logging(sm)
save_identification_validation_figure(read_parquet(sm.input.predictions), pd.read_csv(sm.input.table),
                                      STANDIN_LABEL, [sm.output.png, sm.output.pdf])
