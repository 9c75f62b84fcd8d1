"""Fixtures of the traffic tests: the small corridor config, built once per session."""
import json

import pytest

from iptm.config import load_config, validate_group


def small_cfg(*overrides: str):
    cfg = load_config(["traffic=small", *overrides])
    return validate_group("traffic", cfg["traffic"])


@pytest.fixture(scope="session")
def tcfg():
    # 10 min of demand: enough through vehicles for the determinism and hook tests
    return small_cfg("traffic.demand_duration_s=600", "traffic.n_eco=3")


@pytest.fixture(scope="session")
def built(tcfg, tmp_path_factory):
    from iptm.traffic.stage import build

    d = tmp_path_factory.mktemp("corridor")
    signals = build(tcfg, d / "network", d / "signals.json")
    return d, signals


@pytest.fixture(scope="session")
def sim_run(tcfg, built):
    from iptm.traffic.simulate import run_simulation

    d, signals = built
    return run_simulation(tcfg, d / "network", signals)


def read_json(p):
    return json.loads(p.read_text())
