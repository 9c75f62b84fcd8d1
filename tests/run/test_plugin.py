"""The controller plug-in (iptm.control.protocol): the project's controllers are entries of the
catalogue like a user's; a user's class from outside the package runs through the same run floor;
bad entries stop with one message naming the value and what is allowed."""
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from iptm.config import ConfigError, load_config
from iptm.control.plugin_config import ControllerEntry
from iptm.control.protocol import load_class
from iptm.run.config import run_config
from iptm.run.setup import run_setup
from iptm.run.execute import BUILTIN_CONTROLLERS, execute_run
from iptm.run.spec import RunSpec, parse_run_id
from iptm.run.sweep import SweepSetup

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "docs" / "examples"


@pytest.fixture(scope="module")
def example_cfg():
    """The config with the docs example's entry (docs/examples/soc_hold.yaml) merged in."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        values = yaml.safe_load((EXAMPLES / "soc_hold.yaml").read_text())
        yield load_config(["traffic=small"], values=values, for_sweep=True)
    finally:
        sys.path.remove(str(EXAMPLES))


def test_the_projects_controllers_are_catalogue_entries():
    cfg = load_config()
    assert {n: e["class"] for n, e in cfg["controllers"].items()} == BUILTIN_CONTROLLERS
    for name, entry in cfg["controllers"].items():
        cls = load_class(name, ControllerEntry.model_validate(entry))
        assert all(callable(getattr(cls, p)) for p in ("reset", "step", "stats"))
    assert cfg["controllers"]["mpc"]["preview"] and not cfg["controllers"]["rule"]["preview"]


def test_plug_in_run_ids_round_trip_and_need_their_entry(example_cfg):
    for rid in ("bin7-eco-soc_hold", "bin7-normal-soc_hold-warm_m20", "bin7-eco-mine-exact-hr5"):
        assert parse_run_id(rid).run_id == rid
    rc = run_config(parse_run_id("bin7-eco-soc_hold"), example_cfg)
    assert list(rc) == ["vehicle", "conditions", "constraints", "plant", "controller"]
    assert rc["controller"]["class"] == "soc_hold:SocHold"
    with pytest.raises(ConfigError, match="controller 'mine' is not in the controller catalogue .*; allowed: "
                                          "ecms, mpc, rule, soc_hold"):
        run_config(parse_run_id("bin7-eco-mine-exact-hr5"), example_cfg)
    with pytest.raises(ConfigError, match="run bin7-eco-soc_hold-exact-hr5: controller 'soc_hold' takes no preview"):
        run_config(parse_run_id("bin7-eco-soc_hold-exact-hr5"), example_cfg)


def test_sweep_controllers_run_in_every_case(example_cfg):
    from iptm.run.sweep import expand
    runs = expand(SweepSetup.from_config(example_cfg))
    mine = sorted(r.run_id for r in runs if r.controller == "soc_hold")
    assert mine == ["bin7-eco-soc_hold", "bin7-normal-soc_hold", "bin8-eco-soc_hold", "bin8-normal-soc_hold"]
    assert len(runs) == 16 + 4
    with pytest.raises(ConfigError, match="sweep.controllers: controller 'nope' is not in the controller catalogue"):
        expand(SweepSetup.from_config({**example_cfg, "sweep": {**example_cfg["sweep"], "controllers": ["nope"]}}))


@pytest.mark.parametrize("cls, says", [
    ("no_such_pkg.mod:Ctl", "controllers.x.class = 'no_such_pkg.mod:Ctl': no module 'no_such_pkg'; allowed: "
                            "'package.module:Class' of an importable module"),
    ("iptm.control.rule_based:Nope", "module 'iptm.control.rule_based' has no class 'Nope'; its classes: "),
    ("iptm.control.rule_based:RuleBasedController", "class RuleBasedController lacks reset, step, stats of the "
                                                    "controller protocol"),
])
def test_bad_entries_name_the_value_and_what_is_allowed(cls, says):
    with pytest.raises(ConfigError) as err:
        load_class("x", ControllerEntry.model_validate({"class": cls}))
    assert says in str(err.value)


def test_entry_schema_errors():
    from iptm.config import validate_group
    with pytest.raises(ConfigError, match=r"controllers.x.class = 'not a path': string should match pattern"):
        validate_group("controllers", {"x": {"class": "not a path"}})
    with pytest.raises(ConfigError, match=r"controllers.x: groups=\['vehicle'\] lacks \['conditions', "
                                          r"'constraints', 'plant'\]"):
        validate_group("controllers", {"x": {"class": "a:B", "groups": ["vehicle"]}})
    with pytest.raises(ConfigError, match=r"controllers.x.speed = 3: unknown key"):
        validate_group("controllers", {"x": {"class": "a:B", "speed": 3}})


def test_the_docs_example_runs_through_the_run_floor(example_cfg):
    """The 30-line example on a stop-and-go trace: a complete run, its stats in the summary."""
    t = np.arange(0, 301, 1.0)
    v = np.clip(12 * np.sin(np.pi * t / 60.0) ** 2, 0, None)
    trace = pd.DataFrame({"t_s": t, "pos_m": np.concatenate([[0], np.cumsum(v[:-1])]), "v_mps": v})
    spec = RunSpec("udds", "normal", "soc_hold")
    sys.path.insert(0, str(EXAMPLES))
    try:
        out = execute_run(run_setup(spec, example_cfg), trace)
    finally:
        sys.path.remove(str(EXAMPLES))
    s = out.summary
    assert s["fuel_g"] > 0 and 0 < s["soc_hold_engine_on_share"] < 1
    assert s["fallbacks"] == 0 and s["solve_ms_median"] is None   # the columns of a controller without solves
    assert out.config["controller"]["params"]["p_on_w"] == 6000.0
    assert set(out.trajectory["mode"].iloc[:-1]) == {"soc_hold_on", "ev"}   # the last row: the end state
