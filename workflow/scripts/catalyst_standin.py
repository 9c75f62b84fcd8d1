"""Snakemake: one SIMULATED stand-in drive (rule catalyst_standin_drive)."""
from iptm.catalyst_id.run import generate_standin_drive
from iptm.config import validate_group
from iptm.sim import PlantSetup
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/catalyst_standin.py [--help]
    snakemake = mock_snakemake("catalyst_standin_drive", drive="a_udds_cold")

sm = snakemake
setup_logging(sm)
generate_standin_drive(sm.params.model, sm.params.drive, sm.params.index, sm.params.seed,
                       PlantSetup.from_config(sm.params.slices),
                       validate_group("baseline", sm.params.slices["baseline"]),
                       sm.output.drive, sm.input.get("trip"))
