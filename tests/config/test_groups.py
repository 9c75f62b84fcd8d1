"""The typed bundles of config groups (iptm.config.Groups): each group validated once at the
entry, optional groups None, and one clear error for a missing or a bad group."""
from __future__ import annotations

from dataclasses import dataclass

import pytest

from iptm.config import ConfigError, Groups, load_config
from iptm.run.sweep import SweepSetup
from iptm.sim import PlantSetup
from iptm.sim.params import Conditions
from iptm.vehicle.params import VehicleParams


def test_plant_setup_holds_the_validated_groups():
    cfg = load_config()
    s = PlantSetup.from_config(cfg)
    assert isinstance(s.vehicle, VehicleParams) and isinstance(s.conditions, Conditions)
    assert s.conditions.t_amb_c == cfg["conditions"]["t_amb_c"]      # the config's value, typed
    assert s.constraints.soc_min == cfg["constraints"]["soc_min"]


def test_a_model_given_is_taken_as_is_and_unknown_ones_are_an_error():
    cfg = load_config()
    cold = Conditions.model_validate({**cfg["conditions"], "t_amb_c": -7.0})
    s = PlantSetup.from_config(cfg, conditions=cold)
    assert s.conditions is cold
    with pytest.raises(TypeError, match="'mpc'.* not its groups"):
        PlantSetup.from_config(cfg, mpc=None)


def test_missing_and_bad_groups_name_what_is_wrong():
    cfg = load_config()
    with pytest.raises(ConfigError, match="config lacks group 'plant'.*PlantSetup reads"):
        PlantSetup.from_config({k: cfg[k] for k in ("vehicle", "conditions", "constraints")})
    with pytest.raises(ConfigError, match=r"conditions\.soc0 = 1\.5"):
        PlantSetup.from_config({**cfg, "conditions": {**cfg["conditions"], "soc0": 1.5}})


def test_optional_groups_are_none_when_the_slice_lacks_them():
    cfg = load_config()
    s = SweepSetup.from_config({k: cfg[k] for k in ("case", "sweep", "ego")})
    assert s.conditions is None and s.controllers is None
    assert SweepSetup.from_config(cfg).controllers is not None


def test_a_snakemake_params_object_is_a_config_too():
    from snakemake.iocontainers import Params

    cfg = load_config()
    p = Params(fromdict={"vehicle": cfg["vehicle"], "conditions": cfg["conditions"],
                         "constraints": cfg["constraints"], "plant": cfg["plant"], "bins": [7]})
    assert PlantSetup.from_config(p) == PlantSetup.from_config(cfg)


def test_a_bundle_is_a_frozen_dataclass_of_groups():
    @dataclass(frozen=True)
    class Mine(Groups):
        conditions: Conditions

    m = Mine.from_config(load_config())
    with pytest.raises(AttributeError):
        m.conditions = None  # type: ignore[misc]
