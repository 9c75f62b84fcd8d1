"""Rule spread_table: every paper MPC case's closed-loop fuel over solvers and initialisations."""
from iptm.io import atomic_write_text
from iptm.run.gap import spread_table
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/optimum_spread.py [--help]
    snakemake = mock_snakemake("spread_table")

log = setup_logging(snakemake)
inp = snakemake.input
df = spread_table(inp.base, inp.variants, snakemake.params.base_variant)
atomic_write_text(df.to_csv(index=False, float_format="%.4f"), snakemake.output.csv)
log.info("MPC spread over %d variants: corrected fuel max-min %.2f-%.2f g (%.2f-%.2f %%)",
         int(df.n_variants.max()), df.fuel_corr_g_spread_g.min(), df.fuel_corr_g_spread_g.max(),
         df.fuel_corr_g_spread_pct.min(), df.fuel_corr_g_spread_pct.max())
