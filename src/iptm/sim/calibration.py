"""Plant calibration against public test data: the plant, driven by a given controller (the
pipeline's and the fit's: the rule-based baseline, ``functools.partial(RuleBasedController,
baseline)``), runs the EPA procedures of the chosen vehicle's data set (``conf/calibration``), and
every target is tabulated
ours vs public with its residual. The parameters are fitted to these targets by
:mod:`iptm.control.calibrate`; this module only runs the procedures and scores them.

- FTP-75, hybrid form (SAE J1711, 40 CFR 600.114-08 4-bag): UDDS bags 1-2 from a cold soak at the
  test temperature, a 10-minute soak (engine and accessories off; the coolant and catalyst cool by
  the plant's own engine-off models, integrated with scipy's solve_ivp), then the whole UDDS again
  from the soak's end state as bags 3-4. Composite 1 / (0.43 (F1+F2)/(D1+D2) + 0.57 (F3+F4)/(D3+D4)),
  raw fuel as EPA's (a hybrid's test is valid when charge balanced: the whole test's J1711 net
  energy change is in the note). The 20 F test runs with heating on and the 20 F target road load.
- Bag ratio: fuel of bag 1 over bag 3 (the same 505 s, cold vs hot start), raw as EPA's bags.
- HWFET and US06: a prep run from a soak at the test temperature, then the test from its end.
- Warm-up: T_cl along the 20 F FTP's cold-start UDDS (bags 1-2, heating on) at the configured
  distances; the target is the coolant at ``warmup_miles``. Beside it, for the report, the same
  cold start with the engine held at fixed loads (the thermal model without the baseline).
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from iptm.sim.calibration_config import TARGETS, CalibrationConfig, CycleTest, PublicData, Target, TestRow
from iptm.sim.cycles import load_cycle
from iptm.sim.metrics import nec_fuel_energy_rel
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.sim.plant import Command, Controller, simulate
from iptm.vehicle import models as m
from iptm.vehicle.params import RoadLoad, VehicleParams

log = logging.getLogger(__name__)

# what drives the plant through a procedure: (vehicle, target SOC) -> a controller, built per drive
Driver = Callable[[VehicleParams, float], Controller]

M_PER_MILE = 1609.344
L_PER_GAL = 3.785411784


# --- EPA arithmetic ---------------------------------------------------------------------------

def gallons(fuel_g: float, density_kg_per_l: float) -> float:
    return fuel_g * 1e-3 / density_kg_per_l / L_PER_GAL


def mpg(fuel_g: float, dist_m: float, density_kg_per_l: float) -> float:
    """Miles per US gallon from fuel mass and distance."""
    return (dist_m / M_PER_MILE) / gallons(fuel_g, density_kg_per_l)


def ftp_weighted_mpg(fuel_g, dist_m, density: float, weight_cold: float) -> float:
    """40 CFR 600.114 / SAE J1711: 3 bags 1 / (w (F1+F2)/(D1+D2) + (1-w) (F3+F2)/(D3+D2)), 4 bags
    1 / (w (F1+F2)/(D1+D2) + (1-w) (F3+F4)/(D3+D4)), fuel per mile."""
    f, d = list(fuel_g), list(dist_m)
    if len(f) not in (3, 4) or len(d) != len(f):
        raise ValueError(f"FTP needs 3 or 4 bags of fuel and distance, got {len(f)} and {len(d)}")
    f4, d4 = (f[3], d[3]) if len(f) == 4 else (f[1], d[1])
    cold = gallons(f[0] + f[1], density) / ((d[0] + d[1]) / M_PER_MILE)
    hot = gallons(f[2] + f4, density) / ((d[2] + d4) / M_PER_MILE)
    return 1.0 / (weight_cold * cold + (1.0 - weight_cold) * hot)


def bag_ratio_of_row(row: TestRow) -> float:
    """Bag 1 over bag 3 fuel of an EPA row: the bags cover the same 505 s, so FE3 / FE1."""
    return row.bags_mpg[2] / row.bags_mpg[0]


def public_targets(pub: PublicData) -> dict[str, tuple[float, float, float, str]]:
    """Target -> (value, low, high, source): the mean over the data set's tests and their range."""
    def stat(xs, src):
        return float(np.mean(xs)), float(min(xs)), float(max(xs)), src

    def rows(rs):
        return ", ".join(f"{r.vehicle_id} {r.test_number}" for r in rs)
    src = pub.source
    return {
        "ftp_75f_mpg": stat([r.fe_mpg for r in pub.ftp_75f], f"{src}: FTP {rows(pub.ftp_75f)}"),
        "ftp_20f_mpg": stat([r.fe_mpg for r in pub.ftp_20f], f"{src}: Cold CO {rows(pub.ftp_20f)}"),
        "bag_ratio_75f": stat([bag_ratio_of_row(r) for r in pub.ftp_75f],
                              f"{src}: FE bag 3 / bag 1, {rows(pub.ftp_75f)}"),
        "bag_ratio_20f": stat([bag_ratio_of_row(r) for r in pub.ftp_20f],
                              f"{src}: FE bag 3 / bag 1, {rows(pub.ftp_20f)}"),
        "hwfet_mpg": stat([r.fe_mpg for r in pub.hwfet], f"{src}: HWFE {rows(pub.hwfet)}"),
        "us06_mpg": stat([r.fe_mpg for r in pub.us06], f"{src}: US06 {rows(pub.us06)}"),
        "warmup_t_cl_c": (pub.warmup_t_cl_c, pub.warmup_t_cl_c, pub.warmup_t_cl_c, pub.warmup_source),
    }


def residual(target: Target, ours: float, public: float) -> float:
    """Signed residual in the target's own measure: relative (ours/public - 1), absolute, or for a
    ``min`` target the shortfall below the bound (0 when met)."""
    if target.kind == "rel":
        return ours / public - 1.0
    if target.kind == "abs":
        return ours - public
    return min(ours - public, 0.0)


# --- runs ---------------------------------------------------------------------------------------

@dataclass
class Segment:
    """One simulated piece of a procedure (a bag or a whole cycle)."""
    name: str
    traj: pd.DataFrame        # rows of this segment incl. its end state row (fuel of that row = 0)
    fuel_g: float
    dist_m: float


def _segment(name: str, traj: pd.DataFrame, dt_s: float) -> Segment:
    t = traj.copy()
    t.iloc[-1, t.columns.get_loc("fuel_gps")] = 0.0          # the end row's fuel is the next step's
    return Segment(name, t, float(t["fuel_gps"].sum() * dt_s), float(t["pos_m"].iloc[-1] - t["pos_m"].iloc[0]))


def soak(p: VehicleParams, t_cl_c: float, t_cat_c: float, t_amb_c: float, duration_s: float,
         n_out: int = 61) -> pd.DataFrame:
    """Engine and accessories off, parked: Eq. 3 with no fuel, no heating, v = 0, and the Eq. 6
    engine-off branch, integrated with solve_ivp. Returns t_s, t_cl_c, t_cat_c."""
    def rhs(_, y):
        return [float(m.coolant_derivative(p, y[0], t_amb_c, 0.0, 0.0, 0.0, heating=False)),
                float(m.catalyst_derivative(p, y[1], t_amb_c, 0.0, 0.0, 0.0, 0.0))]
    if duration_s <= 0:
        return pd.DataFrame({"t_s": [0.0], "t_cl_c": [t_cl_c], "t_cat_c": [t_cat_c]})
    ts = np.linspace(0.0, duration_s, n_out)
    sol = solve_ivp(rhs, (0.0, duration_s), [t_cl_c, t_cat_c], t_eval=ts, rtol=1e-8, atol=1e-8)
    return pd.DataFrame({"t_s": ts, "t_cl_c": sol.y[0], "t_cat_c": sol.y[1]})


def _conditions(t_amb: float, soc0: float, t_cl0: float, t_cat0: float, heating: bool) -> Conditions:
    return Conditions(t_amb_c=t_amb, soc0=soc0, t_cl0_c=t_cl0, t_cat0_c=t_cat0, heating=heating)


def run_ftp75(p: VehicleParams, driver: Driver, cons: Constraints, plant: PlantSettings,
              c: CalibrationConfig, t_amb_c: float, heating: bool) -> dict[str, Any]:
    """Four-bag FTP-75 from a cold soak at t_amb_c. Returns bags, soak curve, composite and traces."""
    f = c.ftp
    udds = load_cycle("udds").v_mps.to_numpy(float)
    cond = _conditions(t_amb_c, f.soc0, t_amb_c, t_amb_c, heating)
    r12 = simulate(p, udds, cond, cons, driver(p, f.soc0), plant).trajectory
    end = r12.iloc[-1]
    sk = soak(p, float(end.t_cl_c), float(end.t_cat_c), t_amb_c, f.soak_s)
    cond3 = _conditions(t_amb_c, float(end.soc), float(sk.t_cl_c.iloc[-1]), float(sk.t_cat_c.iloc[-1]), heating)
    # the hot start keeps the target SOC of the test's start
    r34 = simulate(p, udds, cond3, cons, driver(p, f.soc0), plant).trajectory
    r34 = r34.assign(t_s=r34.t_s + r12.t_s.iloc[-1] + f.soak_s)
    b = f.bag1_s
    bags = [_segment("bag1", r12.iloc[: b + 1], plant.dt_s), _segment("bag2", r12.iloc[b:], plant.dt_s),
            _segment("bag3", r34.iloc[: b + 1], plant.dt_s), _segment("bag4", r34.iloc[b:], plant.dt_s)]
    fuel = sum(s.fuel_g for s in bags)
    soc_end = float(r34.soc.iloc[-1])
    out = {
        "bags": bags, "soak": sk, "trace12": r12, "trace34": r34,
        "mpg": ftp_weighted_mpg([s.fuel_g for s in bags], [s.dist_m for s in bags],
                                c.fuel_density_kg_per_l, f.weight_cold),
        "bag_ratio": bags[0].fuel_g / bags[2].fuel_g,
        "soc_end": soc_end,
        "nec_rel": nec_fuel_energy_rel(p, f.soc0, soc_end, fuel),
        "engine_on_ratio": float(np.concatenate([r12.engine_on.to_numpy()[:-1],
                                                 r34.engine_on.to_numpy()[:-1]]).mean()),
    }
    log.info("FTP-75 at %.1f C (heating %s): %.1f mpg, bags %s g, bag 1/3 %.3f, SOC end %.3f",
             t_amb_c, heating, out["mpg"], "/".join(f"{s.fuel_g:.1f}" for s in bags), out["bag_ratio"], soc_end)
    return out


def with_road_load(p: VehicleParams, rl: RoadLoad) -> VehicleParams:
    return p.model_copy(update={"road_load": rl})


def run_cycle_test(p: VehicleParams, driver: Driver, cons: Constraints, plant: PlantSettings,
                   c: CalibrationConfig, cycle: str, test: CycleTest) -> dict[str, Any]:
    """A hot test (HWFET, US06): from a soak at the test temperature, a prep run of the same cycle
    if ``test.prep``, then the test from the prep's end state."""
    v = load_cycle(cycle).v_mps.to_numpy(float)
    soc0 = c.ftp.soc0
    cond = _conditions(test.t_c, soc0, test.t_c, test.t_c, False)
    if test.prep:
        prep = simulate(p, v, cond, cons, driver(p, soc0), plant).trajectory
        e = prep.iloc[-1]
        cond = _conditions(test.t_c, float(e.soc), float(e.t_cl_c), float(e.t_cat_c), False)
    res = simulate(p, v, cond, cons, driver(p, soc0), plant)
    seg = _segment(cycle, res.trajectory, plant.dt_s)
    return {"segment": seg, "trace": res.trajectory, "mpg": mpg(seg.fuel_g, seg.dist_m, c.fuel_density_kg_per_l),
            "soc_start": float(cond.soc0), "soc_end": float(res.trajectory.soc.iloc[-1]),
            "shortfall_s": sum(v["duration_s"] for v in res.summary["violations"]
                               if v["constraint"] == "traction_shortfall_w"),
            "engine_on_ratio": float(res.trajectory.engine_on.to_numpy()[:-1].mean())}


def warmup_of(p: VehicleParams, cons: Constraints, plant: PlantSettings, c: CalibrationConfig,
              ftp20: dict[str, Any], reference: bool = True) -> dict[str, Any]:
    """The warm-up of the 20 F FTP's cold start (bags 1-2, heating on, the cold road load): T_cl at
    the configured distances, the baseline's warm-up mode and where it ends; with ``reference``
    also the same cold start with the engine held at fixed loads."""
    w = c.warmup
    tr = ftp20["trace12"]
    miles = tr.pos_m.to_numpy() / M_PER_MILE
    dists = sorted(set(w.miles) | {c.public.warmup_miles})
    at = {d: float(np.interp(d, miles, tr.t_cl_c.to_numpy())) for d in dists}
    mode = tr["mode"].to_numpy()[:-1]
    warm = np.isin(mode, ("warmup", "cat_heating"))
    exit_k = int(np.argmin(warm)) if not warm.all() else None
    first_mile = tr.pos_m.to_numpy()[:-1] < M_PER_MILE
    refs = {}
    if reference:
        v = load_cycle("udds").v_mps.to_numpy(float)
        t_amb = c.ftp.t_cold_c
        cond = _conditions(t_amb, c.ftp.soc0, t_amb, t_amb, True)
        pc = with_road_load(p, c.ftp.cold_road_load)
        for pk in w.reference_loads_kw:
            rt = simulate(pc, v, cond, cons, _HoldEngine(pk * 1e3), plant).trajectory
            refs[pk] = {"trace": rt, "t_cl_at_miles": {
                d: float(np.interp(d, rt.pos_m.to_numpy() / M_PER_MILE, rt.t_cl_c.to_numpy())) for d in dists}}
    return {"trace": tr, "t_cl_at_miles": at, "reference": refs,
            "exit_s": None if exit_k is None else float(tr.t_s.iloc[exit_k]),
            "exit_miles": None if exit_k is None else float(miles[exit_k]),
            "cat_heating_s": float((mode == "cat_heating").sum() * plant.dt_s),
            "p_eng_first_mile_kw": float(tr.p_eng_w.to_numpy()[:-1][first_mile].mean() / 1e3)}


class _HoldEngine:
    """Engine held on at a fixed load; the plant's limits (battery charge limit) still apply."""
    def __init__(self, p_eng_w: float):
        self.p_eng_w = p_eng_w

    def command(self, k, state) -> Command:
        return Command(p_eng_w=self.p_eng_w, engine_on=True, info={"mode": "hold"})


def ool_bsfc_g_per_kwh(p: VehicleParams, p_kw) -> np.ndarray:
    pk = np.asarray(p_kw, float)
    return np.asarray(m.fuel_rate_warm_gps(p, pk * 1e3), float) * 3600.0 / pk


def fastsim_bsfc_g_per_kwh(c: CalibrationConfig, lhv_j_per_kg: float, p_kw) -> np.ndarray:
    cur = c.public.fastsim_prius_eff
    eff = np.interp(np.asarray(p_kw, float) / cur.p_max_kw, cur.frac, cur.eff)
    return 3.6e9 / (eff * lhv_j_per_kg)


# --- the procedures and the table ---------------------------------------------------------------

def procedures_for(c: CalibrationConfig, roles: set[str]) -> set[str]:
    """The procedures the targets of these roles need (``ftp75``, ``ftp20``, ``hwfet``, ``us06``,
    the 20 F FTP also gives the warm-up)."""
    need = {"ftp_75f_mpg": "ftp75", "bag_ratio_75f": "ftp75", "ftp_20f_mpg": "ftp20", "bag_ratio_20f": "ftp20",
            "hwfet_mpg": "hwfet", "us06_mpg": "us06", "warmup_t_cl_c": "ftp20"}
    return {need[k] for k, t in c.targets.items() if t.role in roles}


def run_procedures(p: VehicleParams, driver: Driver, cons: Constraints, plant: PlantSettings,
                   c: CalibrationConfig, which: set[str] | None = None, reference: bool = True) -> dict[str, Any]:
    """Run the named procedures (all by default); the warm-up comes with the 20 F FTP."""
    which = {"ftp75", "ftp20", "hwfet", "us06"} if which is None else which
    runs: dict[str, Any] = {}
    if "ftp75" in which:
        runs["ftp75"] = run_ftp75(p, driver, cons, plant, c, c.ftp.t_warm_c, heating=False)
    if "ftp20" in which:
        runs["ftp20"] = run_ftp75(with_road_load(p, c.ftp.cold_road_load), driver, cons, plant, c,
                                  c.ftp.t_cold_c, heating=True)
    if "hwfet" in which:
        runs["hwfet"] = run_cycle_test(p, driver, cons, plant, c, "hwfet", c.hwfet)
    if "us06" in which:
        runs["us06"] = run_cycle_test(p, driver, cons, plant, c, "us06", c.us06)
    if "ftp20" in runs:
        runs["warmup"] = warmup_of(p, cons, plant, c, runs["ftp20"], reference)
    return runs


def target_values(runs: dict[str, Any], c: CalibrationConfig) -> dict[str, float]:
    """Our value of every target the runs cover."""
    out: dict[str, float] = {}
    for key, proc, field in (("ftp_75f_mpg", "ftp75", "mpg"), ("bag_ratio_75f", "ftp75", "bag_ratio"),
                             ("ftp_20f_mpg", "ftp20", "mpg"), ("bag_ratio_20f", "ftp20", "bag_ratio"),
                             ("hwfet_mpg", "hwfet", "mpg"), ("us06_mpg", "us06", "mpg")):
        if proc in runs:
            out[key] = float(runs[proc][field])
    if "warmup" in runs:
        out["warmup_t_cl_c"] = runs["warmup"]["t_cl_at_miles"][c.public.warmup_miles]
    return out


TABLE_COLUMNS = ["quantity", "target", "role", "unit", "ours", "public", "public_low", "public_high",
                 "residual", "tolerance", "within", "source", "note"]

_LABELS = {
    "ftp_75f_mpg": ("FTP-75 composite, 75 F (4 bags)", "mpg"),
    "ftp_20f_mpg": ("FTP-75 composite, 20 F, heater on (4 bags)", "mpg"),
    "bag_ratio_75f": ("bag 1 / bag 3 fuel, 75 F", "-"),
    "bag_ratio_20f": ("bag 1 / bag 3 fuel, 20 F", "-"),
    "hwfet_mpg": ("HWFET, 75 F (after a prep run)", "mpg"),
    "us06_mpg": ("US06, 75 F (after a prep run)", "mpg"),
}


def target_label(key: str, c: CalibrationConfig) -> tuple[str, str]:
    if key == "warmup_t_cl_c":
        return (f"T_cl {c.public.warmup_miles:g} mi into the 20 F cold start (UDDS, heating on), "
                "baseline", "C")
    return _LABELS[key]


def _tolerance_text(t: Target) -> str:
    return {"rel": f"+-{100 * t.tol:g} %", "abs": f"+-{t.tol:g}", "min": ">= public"}[t.kind]


def calibration_table(p: VehicleParams, runs: dict[str, Any], c: CalibrationConfig) -> pd.DataFrame:
    """Ours vs public for every target (with its residual and whether it is within tolerance),
    then cross-checks without a tolerance (warm-up curve, OOL BSFC, peak efficiency, engine use)."""
    ours = target_values(runs, c)
    pub = public_targets(c.public)
    rows: list[dict[str, Any]] = []

    def row(q, unit, val, public=None, lo=None, hi=None, source="", note="", target="", role="info",
            res=None, tol="", within=None):
        rows.append({"quantity": q, "target": target, "role": role, "unit": unit, "ours": val, "public": public,
                     "public_low": lo, "public_high": hi, "residual": res, "tolerance": tol, "within": within,
                     "source": source, "note": note})

    notes = {}
    for name, key in (("ftp75", "ftp_75f_mpg"), ("ftp20", "ftp_20f_mpg")):
        if name in runs:
            r = runs[name]
            notes[key] = (f"raw fuel; bags {'/'.join(f'{s.fuel_g:.1f}' for s in r['bags'])} g; SOC end "
                          f"{r['soc_end']:.3f}; J1711 NEC/fuel energy {100 * r['nec_rel']:+.2f} %")
    for name, key in (("hwfet", "hwfet_mpg"), ("us06", "us06_mpg")):
        if name in runs:
            r = runs[name]
            notes[key] = (f"raw fuel; SOC {r['soc_start']:.3f} -> {r['soc_end']:.3f}; traction short of "
                          f"the trace {r['shortfall_s']:.0f} s")
    if "warmup" in runs:
        wu = runs["warmup"]
        ex = "not reached" if wu["exit_s"] is None else f"at {wu['exit_s']:.0f} s ({wu['exit_miles']:.2f} mi)"
        notes["warmup_t_cl_c"] = (f"warm-up exit {ex}; catalyst heating {wu['cat_heating_s']:.0f} s; engine "
                                  f"{wu['p_eng_first_mile_kw']:.1f} kW mean over the first mile")
    for key in TARGETS:
        if key not in ours:
            continue
        t = c.targets[key]
        val, lo, hi, src = pub[key]
        res = residual(t, ours[key], val)
        ok = res >= 0 if t.kind == "min" else abs(res) <= t.tol
        label, unit = target_label(key, c)
        row(label, unit, ours[key], val, lo, hi, src, notes.get(key, ""), key, t.role, res, _tolerance_text(t), ok)
    if "warmup" in runs:
        wu = runs["warmup"]
        for d, tcl in wu["t_cl_at_miles"].items():
            ref = ", ".join(f"engine held at {pk:g} kW: {r['t_cl_at_miles'][d]:.1f} C"
                            for pk, r in wu["reference"].items())
            row(f"T_cl after {d:g} mi of the 20 F cold start", "C", tcl, note=ref)
    pts = c.public.bsfc_points_kw
    for pk, ob, fb in zip(pts, ool_bsfc_g_per_kwh(p, pts), fastsim_bsfc_g_per_kwh(c, p.engine.lhv_j_per_kg, pts)):
        row(f"OOL BSFC at {pk:g} kW", "g/kWh", float(ob), float(fb),
            source="NREL FASTSim 2016_TOYOTA_Prius_Two.yaml efficiency curve (71 kW)",
            note="no measured 2ZR-FXE map obtained: FASTSim's curve of this vehicle for scale",
            res=float(ob / fb - 1.0))
    grid = np.linspace(1.0, p.engine.p_max_w / 1e3, 500)
    bte = float((3.6e9 / (ool_bsfc_g_per_kwh(p, grid) * p.engine.lhv_j_per_kg)).max())
    row("peak brake thermal efficiency on the OOL", "-", bte, c.public.peak_bte,
        source="Toyota 2016 Prius release: 40 % maximum thermal efficiency of the 2ZR-FXE",
        res=bte - c.public.peak_bte)
    for name, run in runs.items():
        if "engine_on_ratio" in run:
            row(f"engine-on ratio, {name}", "-", run["engine_on_ratio"], note="rule-based baseline")
    return pd.DataFrame(rows, columns=TABLE_COLUMNS)


def calibrate(p: VehicleParams, driver: Driver, cons: Constraints, plant: PlantSettings,
              c: CalibrationConfig) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Run every procedure and return (table, runs), the table as in TABLE_COLUMNS."""
    runs = run_procedures(p, driver, cons, plant, c)
    return calibration_table(p, runs, c), runs


def markdown_table(table: pd.DataFrame) -> str:
    """The targets of the calibration table as a markdown table (what the README quotes)."""
    lines = ["| target | role | ours | public (range) | residual | tolerance | within |",
             "|---|---|---|---|---|---|---|"]
    for r in table[table.target != ""].itertuples():
        d = _dec(r.unit)
        rng = "" if r.public_low == r.public_high else f" ({r.public_low:.{d}f}-{r.public_high:.{d}f})"
        res = f"{100 * r.residual:+.1f} %" if r.tolerance.endswith("%") else f"{r.residual:+.{d}f}"
        lines.append(f"| {r.quantity} | {r.role} | {r.ours:.{d}f} | {r.public:.{d}f}{rng} | "
                     f"{res} | {r.tolerance} | {'yes' if r.within else 'no'} |")
    return "\n".join(lines)


def _dec(unit: str) -> int:
    return {"mpg": 1, "C": 1, "-": 3}.get(unit, 2)
