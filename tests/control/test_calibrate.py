"""The calibration fit: its least-squares machinery on a problem with a closed-form optimum, the
key paths, and the write-back into a copy of the vehicle file."""
import io

import numpy as np
import pytest
import yaml

from iptm.config import validate_group
from iptm.control.tune_baseline import write_values
from iptm.control import calibrate as cb
from iptm.sim.calibration import public_targets


def test_key_paths_and_rounding():
    tree = {"engine": {"alpha": {"viscosity_exponent": 0.24}}, "mass_kg": 1.0}
    out = cb.set_paths(tree, {"engine.alpha.viscosity_exponent": 0.3})
    assert cb.get_path(out, "engine.alpha.viscosity_exponent") == 0.3 and tree["engine"]["alpha"]["viscosity_exponent"] == 0.24
    with pytest.raises(KeyError, match="engine.alpha.nope"):
        cb.set_paths(tree, {"engine.alpha.nope": 1.0})
    assert cb.round_sig(0.0123456, 3) == 0.0123 and cb.round_sig(71234.0, 3) == 71200.0 and cb.round_sig(0.0, 3) == 0.0


def test_vehicle_choice():
    assert cb.vehicle_choice(["vehicle=other", "x.y=1"]) == "other"
    assert cb.vehicle_choice([]) == "prius_2016"


def test_fit_finds_the_closed_form_optimum_of_a_linear_gaussian_problem(cfg, monkeypatch):
    """With targets linear in the parameters (in prior sigmas z: scaled residual r = A z + b) the
    maximum a posteriori is z* = -(A'A + I)^-1 A'b: the fit must land there (to its rounding)."""
    cal = validate_group("calibration", cfg["calibration"])
    prm = cal.fit.parameters
    keys = list(prm)
    fitted = [k for k, t in cal.targets.items() if t.role == "fit" and t.kind != "min"]
    rng = np.random.default_rng(3)
    a = rng.normal(0.0, 1.5, (len(fitted), len(keys)))
    b = rng.normal(0.0, 1.0, len(fitted))
    z_star = -np.linalg.solve(a.T @ a + np.eye(len(keys)), a.T @ b)
    # keep the optimum inside the bounds (in z, each parameter's [lo, hi])
    lo = np.array([(p.lo - p.prior) / p.sigma for p in prm.values()])
    b = b + a @ (z_star - np.clip(z_star, lo + 0.3, None))
    z_star = -np.linalg.solve(a.T @ a + np.eye(len(keys)), a.T @ b)
    assert np.all(z_star > lo)
    pub = public_targets(cal.public)

    def fake_runs(vp, driver, cons, plant, c, which=None, reference=True):
        z = np.array([(float(cb.get_path(vp.model_dump(), k)) - p.prior) / p.sigma for k, p in prm.items()])
        r = a @ z + b
        val = {}
        for k, ri in zip(fitted, r):
            t = c.targets[k]
            val[k] = pub[k][0] * (1 + t.tol * ri) if t.kind == "rel" else pub[k][0] + t.tol * ri
        return {"ftp75": {"mpg": val["ftp_75f_mpg"], "bag_ratio": val["bag_ratio_75f"]},
                "ftp20": {"mpg": 55.0, "bag_ratio": val["bag_ratio_20f"]},
                "warmup": {"t_cl_at_miles": {c.public.warmup_miles: pub["warmup_t_cl_c"][0] + 10.0}}}

    monkeypatch.setattr(cb, "run_procedures", fake_runs)
    fitter = cb.Fitter({**cfg, "calibration": {**cfg["calibration"], "fit": {**cfg["calibration"]["fit"],
                                                                              "max_evaluations": 200}}},
                       out=io.StringIO())
    values = cb.run_fit(fitter)
    z_fit = np.array([(values[k] - p.prior) / p.sigma for k, p in prm.items()])
    assert np.max(np.abs(z_fit - z_star)) < 0.02
    best = min(fitter.evaluations, key=lambda e: e.objective)
    r_star = np.concatenate([a @ z_star + b, z_star])
    assert best.objective == pytest.approx(float(r_star @ r_star), rel=1e-3)


def test_write_values_into_a_copy_of_the_vehicle_file(tmp_path):
    src = (cb.CONF / "vehicle" / "prius_2016.yaml").read_text()
    f = tmp_path / "v.yaml"
    f.write_text(src)
    vals = {"engine.alpha.viscosity_exponent": 0.333, "thermal.m_c_j_per_k": 41000.0}
    write_values(f, vals, ["first"], "vehicle", cb.FIT_BLOCK)
    write_values(f, {"thermal.k_coolant": 0.55}, ["second"], "vehicle", cb.FIT_BLOCK)
    text = f.read_text()
    data = yaml.safe_load(text)
    assert data["engine"]["alpha"]["viscosity_exponent"] == 0.333 and data["thermal"]["m_c_j_per_k"] == 41000.0
    assert data["thermal"]["k_coolant"] == 0.55
    assert text.count(cb.FIT_BLOCK[0]) == 1 and "# second" in text and "# first" not in text
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("m_c_j_per_k:"))
    assert "#" in line           # the source comment survived
    with pytest.raises(ValueError, match="need exactly one"):
        write_values(f, {"engine.alpha.t_warm_c_typo": 1.0}, [], "vehicle", cb.FIT_BLOCK)
