"""Rule optimum_convergence: the DP's grid convergence table (default vs refined grid, every trip)."""
from iptm.io import atomic_write_text
from iptm.optimum.convergence import convergence_table
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/optimum_convergence.py [--help]
    snakemake = mock_snakemake("optimum_convergence")

sm = snakemake
log = setup_logging(sm)
table = convergence_table(zip(sm.input.default, sm.input.refined))
atomic_write_text(table.to_csv(index=False, float_format="%.4f"), sm.output.csv)
for r in table[table.level == "refined"].itertuples():
    log.info("%s %s: refined grid %s moves the optimum %+.3f %% (raw), %+.3f %% (corrected)", r.trip, r.drive,
             r.grid, r.dfuel_pct, r.dfuel_corr_pct)
