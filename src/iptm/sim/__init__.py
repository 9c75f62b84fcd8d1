"""Plant simulation and run metrics."""
from __future__ import annotations

from dataclasses import dataclass

from iptm.config.schema import Groups
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.vehicle.params import VehicleParams


@dataclass(frozen=True)
class PlantSetup(Groups):
    """The plant's typed config, the groups every plant run reads: built once at the entry
    (``PlantSetup.from_config(cfg)``, a run's conditions given as ``conditions=``) and passed down."""
    vehicle: VehicleParams
    conditions: Conditions
    constraints: Constraints
    plant: PlantSettings
