"""Config validation: unknown keys and out-of-range values fail naming key, value and the rule."""
import pytest

from iptm.config import ConfigError, load_config


def test_default_config_composes_and_validates():
    cfg = load_config()
    # the default vehicle is the 2016 Prius at its EPA equivalent test weight, 3375 lb
    assert cfg["vehicle"]["mass_kg"] == pytest.approx(3375 * 0.45359237, abs=0.05)
    assert cfg["conditions"]["t_amb_c"] == -7.0


@pytest.mark.parametrize("override,fragment", [
    ("vehicle.mass_kg=-5", "vehicle.mass_kg = -5: input should be greater than 0"),
    ("constraints.soc_min=-0.1", "constraints.soc_min = -0.1: input should be greater than or equal to 0"),
    ("constraints.soc_max=1.2", "constraints.soc_max = 1.2: input should be less than or equal to 1"),
    ("conditions.soc0=1.5", "conditions.soc0 = 1.5"),
    ("+vehicle.wheelbase_m=2.7", "vehicle.wheelbase_m = 2.7: unknown key"),
    ("plant.substeps=0", "plant.substeps = 0"),
    ("baseline.p_off_w=20000", "p_off_w=20000.0 must not exceed p_on_w="),
])
def test_bad_values_fail_with_a_clear_message(override, fragment):
    with pytest.raises(ConfigError) as err:
        load_config([override])
    assert fragment in str(err.value)


def test_unknown_group_option_is_reported():
    with pytest.raises(ConfigError, match="vehicle=tesla"):
        load_config(["vehicle=tesla"])


def test_the_mpcs_terminal_back_off_must_leave_a_window():
    """The MPC aims at SOC_init x (1 +- (soc_end_rel_tol - back-off)): a back-off at or above the
    common window leaves none, and the error names both values."""
    with pytest.raises(ConfigError, match="mpc.backoff.soc_end_rel = 0.003: leaves no terminal window"):
        load_config(["mpc.backoff.soc_end_rel=0.003", "constraints.soc_end_rel_tol=0.003"])
    load_config(["mpc.backoff.soc_end_rel=0.002", "constraints.soc_end_rel_tol=0.003"])
