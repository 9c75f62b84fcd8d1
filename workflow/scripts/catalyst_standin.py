"""Snakemake: one SIMULATED stand-in drive (rule catalyst_standin_drive)."""
import logging

from iptm.catalyst_id.run import generate_standin_drive

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO,  # noqa: F821
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
sm = snakemake  # noqa: F821
generate_standin_drive(sm.params.model, sm.params.drive, sm.params.index, sm.params.seed,
                       sm.params.slices, sm.output.drive, sm.input.get("trip"))
