from pathlib import Path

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


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist's ``--dist loadgroup`` (tools/test.sh runs two workers) the tests of one
    folder run on one worker: a folder's session and module fixtures (a SUMO run, the pipeline
    tests' shared run) are then built once, not once per worker. The pipeline folder, the longest
    group, is collected first so that it starts at once while the other worker takes the rest."""
    root = Path(__file__).parent

    def folder(item) -> str:
        parts = Path(item.path).relative_to(root).parts
        return parts[0] if len(parts) > 1 else "tests"
    for item in items:
        item.add_marker(pytest.mark.xdist_group(folder(item)))
    items.sort(key=lambda item: folder(item) != "pipeline")   # stable: the order within a folder stays
