"""Plant calibration: EPA arithmetic and the data set's targets by hand, the soak against closed
forms, the procedures, and the documented figures against a fresh run of the calibration."""
import math
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from iptm.config import validate_group
from iptm.control.rule_based import RuleBasedController
from iptm.sim import calibration as cal
from iptm.sim import calibration_config as calcfg

REPO = Path(__file__).resolve().parents[2]
RAW = yaml.safe_load((REPO / "conf" / "vehicle" / "prius_2016.yaml").read_text())
FIT_TABLE = REPO / "conf" / "calibration" / "fit_prius_2016.csv"


@pytest.fixture(scope="module")
def ccfg(cfg):
    return validate_group("calibration", cfg["calibration"])


@pytest.fixture(scope="module")
def calibrated(setup, baseline_params, ccfg):
    return cal.calibrate(setup.vehicle, partial(RuleBasedController, baseline_params), setup.constraints,
                         setup.plant, ccfg)


def test_ftp_weighting_by_hand():
    # 1 gallon = 3.785411784 L * 0.743 kg/L = 2812.56 g; bags of 3.59, 3.86, 3.59, 3.86 mi
    g = 3.785411784 * 743.0
    d = [x * 1609.344 for x in (3.59, 3.86, 3.59, 3.86)]
    f = [0.1 * g, 0.05 * g, 0.06 * g, 0.04 * g]
    four = 1 / (0.43 * 0.15 / 7.45 + 0.57 * 0.10 / 7.45)
    three = 1 / (0.43 * 0.15 / 7.45 + 0.57 * 0.11 / 7.45)       # bag 2 stands in for bag 4
    assert cal.ftp_weighted_mpg(f, d, 0.743, 0.43) == pytest.approx(four, rel=1e-12)
    assert cal.ftp_weighted_mpg(f[:3], d[:3], 0.743, 0.43) == pytest.approx(three, rel=1e-12)
    assert cal.mpg(g, 50 * 1609.344, 0.743) == pytest.approx(50.0)
    with pytest.raises(ValueError, match="3 or 4 bags"):
        cal.ftp_weighted_mpg(f[:2], d[:2], 0.743, 0.43)


def test_epa_rows_give_their_published_composite():
    """The 4-bag formula on the listed bags of the 75 F test reproduces its published composite
    (78.0 mpg, GTYX91002968); EPA's bags are those of a 4-bag hybrid test."""
    bags = [50.706949, 126.290781, 62.722496, 114.351591]
    d = [3.59, 3.86, 3.59, 3.86]
    gal = [di / fe for di, fe in zip(d, bags)]
    comp = 1 / (0.43 * (gal[0] + gal[1]) / 7.45 + 0.57 * (gal[2] + gal[3]) / 7.45)
    assert comp == pytest.approx(78.0, abs=0.1)


def test_public_targets_by_hand(ccfg):
    t = cal.public_targets(ccfg.public)
    assert t["ftp_75f_mpg"][:3] == pytest.approx((0.5 * (78.0 + 77.3), 77.3, 78.0))
    assert t["ftp_20f_mpg"][0] == pytest.approx(0.5 * (56.3 + 55.4))
    r75 = [62.722496 / 50.706949, 60.311089 / 52.598860]          # FE bag 3 / FE bag 1
    r20 = [49.008423 / 33.771077, 56.258024 / 35.941745]
    assert t["bag_ratio_75f"][:3] == pytest.approx((np.mean(r75), min(r75), max(r75)))
    assert t["bag_ratio_20f"][:3] == pytest.approx((np.mean(r20), min(r20), max(r20)))
    assert t["hwfet_mpg"][0] == pytest.approx(73.65) and t["us06_mpg"][0] == pytest.approx(48.6)
    assert t["warmup_t_cl_c"][0] == 40.0


def test_residual_kinds():
    rel = calcfg.Target(role="fit", kind="rel", tol=0.05)
    ab = calcfg.Target(role="fit", kind="abs", tol=0.08)
    lo = calcfg.Target(role="fit", kind="min", tol=5.0)
    assert cal.residual(rel, 82.0, 80.0) == pytest.approx(0.025)
    assert cal.residual(ab, 1.30, 1.45) == pytest.approx(-0.15)
    assert cal.residual(lo, 38.0, 40.0) == pytest.approx(-2.0) and cal.residual(lo, 45.0, 40.0) == 0.0


def test_soak_matches_closed_forms(vehicle):
    """Parked, engine and heater off: the coolant decays to ambient with time constant
    M C / 15 W/K, and the catalyst (above T_amb + 50 K) follows x' = b1 x + b2 exactly."""
    sk = cal.soak(vehicle, 80.0, 300.0, 24.0, 600.0)
    tau = RAW["thermal"]["m_c_j_per_k"] / 15.0
    assert sk.t_cl_c.iloc[-1] == pytest.approx(24.0 + 56.0 * math.exp(-600.0 / tau), abs=1e-4)
    x600 = (276.0 + 200.0) * math.exp(-0.6) - 200.0          # 61.2 K: still above the 50 K band
    assert x600 > 50
    assert sk.t_cat_c.iloc[-1] == pytest.approx(24.0 + x600, abs=1e-3)


def test_calibration_procedures_and_table(calibrated, ccfg):
    table, runs = calibrated
    assert list(table.columns) == cal.TABLE_COLUMNS
    assert np.isfinite(table.ours.astype(float)).all()
    # every target is there once, with its public value, source and residual
    tg = table[table.target != ""]
    assert sorted(tg.target) == sorted(calcfg.TARGETS)
    assert tg.public.notna().all() and (tg.source.str.len() > 10).all() and tg.residual.notna().all()
    assert (tg.role == "held_out").sum() >= 1
    # 4 bags: 505 s, 867 s of the UDDS twice (3.59, 3.86 mi each)
    for key in ("ftp75", "ftp20"):
        d = [b.dist_m / 1609.344 for b in runs[key]["bags"]]
        assert d == pytest.approx([3.59, 3.86, 3.59, 3.86], abs=0.01)
    # the soak starts where bags 1-2 ended and bags 3-4 start where the soak ended
    w = runs["ftp75"]
    assert w["soak"].t_cl_c.iloc[0] == pytest.approx(w["trace12"].t_cl_c.iloc[-1])
    assert w["trace34"].t_cl_c.iloc[0] == pytest.approx(w["soak"].t_cl_c.iloc[-1])
    # the 20 F test runs on the 20 F target road load (1.111 x the 75 F coefficients)
    rl = ccfg.ftp.cold_road_load
    assert rl.f0_n / RAW["road_load"]["f0_n"] == pytest.approx(20.302 / 18.272, rel=1e-3)
    # the composite is the 4-bag formula of the runs' own bags
    b = w["bags"]
    assert w["mpg"] == pytest.approx(cal.ftp_weighted_mpg([s.fuel_g for s in b], [s.dist_m for s in b],
                                                          ccfg.fuel_density_kg_per_l, 0.43))
    # cold costs fuel: bag 1 over bag 3 above 1 at both temperatures, more so at 20 F
    q = tg.set_index("target")
    assert 1.0 < q.loc["bag_ratio_75f", "ours"] < q.loc["bag_ratio_20f", "ours"]
    # the warm-up of the 20 F cold start is monotone over its first mile
    tr = runs["warmup"]["trace"]
    first_mile = tr[tr.pos_m < 1609.344]
    assert np.all(np.diff(first_mile.t_cl_c.to_numpy()) > -0.05)


def test_issue_targets_are_met_or_known_misses(calibrated, ccfg):
    """Issue 19's targets, from the calibration's own table: composites within 5 %, bag ratios
    within 0.08, the coolant at or above 40 C 1.5 mi into the 20 F cold start. A target outside
    its tolerance must be listed in conf/calibration known_misses with its analysis, and a listed
    one must still be missed (a stale analysis fails too)."""
    table, _ = calibrated
    tg = table[table.target != ""].set_index("target")
    missed = tg[~tg.within.astype(bool)]
    assert set(missed.index) == set(ccfg.known_misses), missed[["ours", "public", "residual", "tolerance"]].to_string()
    # the verdict itself, recomputed from ours and public by each target's kind
    for k, r in tg.iterrows():
        t = ccfg.targets[k]
        ok = {"rel": abs(r.ours / r.public - 1) <= t.tol, "abs": abs(r.ours - r.public) <= t.tol,
              "min": r.ours >= r.public}[t.kind]
        assert bool(r.within) == ok, k


def test_known_misses_name_targets(ccfg):
    with pytest.raises(ValueError, match="known_misses.*not targets"):
        validate_group("calibration", {**ccfg.model_dump(), "known_misses": {"us07_mpg": "typo"}})


def test_fitted_model_reproduces_its_fit_table(calibrated):
    """conf/calibration/fit_prius_2016.csv (written by `python -m iptm.control.calibrate --write`) is
    what the committed vehicle and baseline give: every target's value and residual as reported,
    and the committed fitted parameters are the table's."""
    table, _ = calibrated
    ft = pd.read_csv(FIT_TABLE)
    tg = table[table.target != ""].set_index("target")
    rows = ft[ft.kind == "target"].set_index("name")
    assert sorted(rows.index) == sorted(calcfg.TARGETS)
    for k, r in rows.iterrows():
        assert tg.loc[k, "ours"] == pytest.approx(r.value, rel=1e-5), k
        assert tg.loc[k, "residual"] == pytest.approx(r.residual, rel=1e-4, abs=1e-6), k
        assert bool(tg.loc[k, "within"]) == bool(r.within), k
    for r in ft[ft.kind == "parameter"].itertuples():
        node = RAW
        for part in r.name.split("."):
            node = node[part]
        assert float(node) == pytest.approx(r.value, rel=1e-9), r.name
