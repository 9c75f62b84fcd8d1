"""The run floor: a run's id is parsed by one function, its config written by one (run_config),
and execute_run takes exactly that config."""
import pandas as pd
import pytest

from iptm.config import ConfigError, load_config
from iptm.run.config import run_config, run_groups
from iptm.run.setup import RunSetup
from iptm.run.execute import execute_run
from iptm.run.spec import RunSpec, parse_run_id, run_id, solver_tag
from iptm.run.sweep import SweepSetup


@pytest.fixture(scope="module")
def conditions_cfg():
    return load_config(["sweep=conditions"], for_sweep=True)


@pytest.mark.parametrize("rid", ["bin7-normal-rule", "bin7_q30-eco-dp", "bin8-eco-ecms",
                                 "bin7-eco-mpc-estimated-hr5", "bin7-normal-mpc-exact-hr20-cold_m7",
                                 "bin7-normal-mpc-exact-hr5-ipoptcold", "bin7-normal-rule-warm_p25"])
def test_run_ids_round_trip(rid):
    spec = parse_run_id(rid)
    assert spec.run_id == rid == run_id(spec.trip, spec.drive, spec.controller, spec.preview, spec.h_r, spec.tag)


@pytest.mark.parametrize("rid, says", [
    ("bin7-normal-rule-cold_m7-extra", "is not <trip>"),        # more parts than the grammar has
    ("bin7-normal-mpc-exact-hr5-a-b", "is not <trip>"),
    ("bin7-normal-mpc-exact-h5", "is not <trip>"),
    ("bin7-normal-mpc-exact", "is not <trip>"),
    ("bin7-normal-fu-zzy-x-y-z", "is not <trip>"),
    ("bin7-normal-eco", "controller='eco'; allowed: rule, mpc, dp, ecms or a plug-in's entry name"),
    ("bin7-normal-9lives", "controller='9lives'"),
    ("bin7-normal-mpc-psychic-hr5", "preview='psychic'"),
    ("bin7-normal-mpc-exact-hr0", "h_r=0"),
])
def test_bad_run_ids_name_the_id_and_the_grammar(rid, says):
    with pytest.raises(ValueError, match=f"run id '{rid}'") as err:
        parse_run_id(rid)
    assert says in str(err.value)


def test_tags_are_a_condition_or_an_mpc_solver_variant():
    assert parse_run_id("bin7-normal-mpc-exact-hr5-ipoptcold").solver_variant == ("ipopt", False)
    assert parse_run_id("bin7-normal-mpc-exact-hr5-ipoptcold").condition_tag is None
    assert parse_run_id("bin7-normal-mpc-exact-hr5-cold_m7").condition_tag == "cold_m7"
    assert parse_run_id("bin7-normal-rule-fatropwarm").solver_variant is None   # only an MPC has a solver
    assert solver_tag("fatrop", True) == "fatropwarm"
    with pytest.raises(ValueError, match="solver 'osqp'; allowed: "):
        solver_tag("osqp", True)


def test_run_config_takes_the_controllers_groups_and_writes_what_the_id_sets(conditions_cfg):
    cfg = conditions_cfg
    assert cfg["mpc"]["h_r"] == 5
    for rid in ("bin7-normal-rule", "bin7-normal-dp", "bin7-eco-ecms", "bin7-eco-mpc-estimated-hr20"):
        spec = parse_run_id(rid)
        rc = run_config(spec, cfg)
        assert list(rc) == list(run_groups(spec, cfg))
        assert list(rc)[-1] == ("dp" if spec.controller == "dp" else "controller")
        assert all(rc[g] == cfg[g] for g in rc if g not in ("conditions", "mpc", "controller"))
        assert rc["conditions"] == cfg["conditions"]                # untagged: the config's own
    mpc = run_config(parse_run_id("bin7-eco-mpc-estimated-hr20"), cfg)["mpc"]
    assert mpc == {**cfg["mpc"], "h_r": 20}
    cold = run_config(parse_run_id("bin7-normal-mpc-exact-hr5-cold_m20"), cfg)["conditions"]
    assert cold == {**cfg["conditions"], "t_amb_c": -20.0, "t_cl0_c": -20.0, "t_cat0_c": -20.0}
    warm = run_config(parse_run_id("bin7-normal-rule-warm_p25"), cfg)["conditions"]
    assert (warm["t_amb_c"], warm["t_cl0_c"]) == (25.0, cfg["conditions"]["t_cl0_c"])
    # a solver variant (the spread target): the MPC's solver and start, at the config's conditions
    spread = run_config(parse_run_id("bin7-normal-mpc-exact-hr5-ipoptcold"), cfg)
    assert spread["mpc"] == {**cfg["mpc"], "h_r": 5, "solver": "ipopt", "warm_start": False}
    assert spread["conditions"] == cfg["conditions"]


def test_run_config_errors_name_the_run_and_what_is_allowed(conditions_cfg):
    with pytest.raises(ConfigError, match="run tag 'cold_m99' is not a condition of sweep 'conditions'; "
                                          "allowed: warm_m20"):
        run_config(parse_run_id("bin7-normal-rule-cold_m99"), conditions_cfg)
    no_dp = {k: v for k, v in conditions_cfg.items() if k != "dp"}
    with pytest.raises(ConfigError, match=r"run bin7-normal-dp: config lacks groups \['dp'\]"):
        run_config(parse_run_id("bin7-normal-dp"), no_dp)
    no_sweep = {k: v for k, v in conditions_cfg.items() if k != "sweep"}
    with pytest.raises(ConfigError, match="run tag 'cold_m20' names a condition of a conditions sweep, but "
                                          "the config has no sweep group"):
        run_config(parse_run_id("bin7-normal-rule-cold_m20"), no_sweep)


def test_execute_run_takes_exactly_the_runs_config(conditions_cfg):
    trace = pd.DataFrame({"t_s": [0.0, 1.0], "pos_m": [0.0, 1.0], "v_mps": [0.0, 1.0]})
    spec = RunSpec("udds", "normal", "mpc", "exact", 5)
    with pytest.raises(ValueError, match="pass iptm.run.config.run_config"):
        RunSetup.of(spec, conditions_cfg)                            # the whole config
    rc = run_config(spec, conditions_cfg)
    with pytest.raises(ValueError, match="mpc.h_r = 7 differs from the run's H_r = 5"):
        execute_run(RunSetup.of(spec, {**rc, "mpc": {**rc["mpc"], "h_r": 7}}), trace)


def test_sweep_horizons_are_the_mpcs():
    cfg = load_config()
    assert [b["h_r"] for b in cfg["sweep"]["runs"]] == [[5], [20]]
    from iptm.run.sweep import horizons
    assert horizons(SweepSetup.from_config(cfg)) == [5, 20]
    with pytest.raises(ConfigError, match=r"sweep.runs\[1\].h_r = \[20, 121\]: horizons \[121\] outside the "
                                          r"MPC's limits; allowed: 1 <= h_r <= 120 \(as mpc.h_r\)"):
        load_config(["sweep.runs=[{cases:[A],h_r:[5]},{cases:[B],h_r:[20,121]}]"])
