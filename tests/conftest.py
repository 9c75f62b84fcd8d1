import pytest

from iptm.config import load_config, validate_group
from iptm.sim import PlantSetup


@pytest.fixture(scope="session")
def cfg():
    return load_config()


@pytest.fixture(scope="session")
def setup(cfg) -> PlantSetup:
    return PlantSetup.from_config(cfg)


@pytest.fixture(scope="session")
def vehicle(setup):
    return setup.vehicle


@pytest.fixture(scope="session")
def baseline_params(cfg):
    return validate_group("baseline", cfg["baseline"])
