"""Rules between config groups, checked once after every group passed its own schema.

Each group's schema (``GROUP_SCHEMAS``) checks its own keys; what one group allows depends on
another here: the bins the traffic stage produces (``forecast.n_bins``, the egos of ``ego.bins``),
the SOC window of ``constraints``, the MPC's terminal window. Every message names the key, the
value and what is allowed. A new cross-group rule is one more function in ``CROSS_CHECKS``.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from iptm.config.schema import ConfigError, validate_group


def _bins(cfg: Mapping[str, Any]) -> list[str]:
    errs = []
    fc, ego, sweep, report = cfg["forecast"], cfg["ego"], cfg["sweep"], cfg["report"]
    n = fc["n_bins"]
    cycle = cfg["traffic"]["cycle_s"]
    if abs(n * fc["bin_width_s"] - cycle) > 1e-6:
        errs.append(f"forecast.n_bins = {n} x forecast.bin_width_s = {fc['bin_width_s']} must equal the "
                    f"signal cycle traffic.cycle_s = {cycle} (the bins split one cycle)")
    allowed = f"1..{n} (forecast.n_bins = {n})"
    for key, values in (("ego.bins", ego["bins"]), ("sweep.bins", sweep["bins"]),
                        ("sweep.convergence_bins", sweep.get("convergence_bins") or []),
                        ("ego.per_bin[].bin", [r["bin"] for r in ego.get("per_bin", [])])):
        bad = [b for b in values if not 1 <= b <= n]
        if bad:
            errs.append(f"{key} = {list(values)}: bins {bad} do not exist; allowed: {allowed}")
    egos = list(ego["bins"])
    missing = [b for b in sweep["bins"] if b not in egos]
    if missing:
        errs.append(f"sweep.bins = {list(sweep['bins'])}: bins {missing} have no ego vehicle; allowed: the "
                    f"ego bins ego.bins = {egos} (by default ego.bins follows sweep.bins)")
    if report["preview_bin"] not in egos:
        errs.append(f"report.preview_bin = {report['preview_bin']}: no ego vehicle in that bin; allowed: "
                    f"one of ego.bins = {egos}")
    return errs


def _soc(cfg: Mapping[str, Any]) -> list[str]:
    lo, hi = cfg["constraints"]["soc_min"], cfg["constraints"]["soc_max"]
    soc0 = cfg["conditions"]["soc0"]
    if not lo <= soc0 <= hi:
        return [f"conditions.soc0 = {soc0}: outside the SOC limits; allowed: {lo} <= soc0 <= {hi} "
                f"(constraints.soc_min, constraints.soc_max)"]
    return []


def _terminal(cfg: Mapping[str, Any]) -> list[str]:
    """The MPC aims inside the common terminal window: its back-off must leave a window."""
    tol = cfg["constraints"]["soc_end_rel_tol"]
    bo = cfg["mpc"]["backoff"]["soc_end_rel"]
    if not bo < tol:
        return [f"mpc.backoff.soc_end_rel = {bo}: leaves no terminal window; allowed: below "
                f"constraints.soc_end_rel_tol = {tol} (the MPC aims at +-(tol - back-off) of SOC_init)"]
    return []


CROSS_CHECKS: list[Callable[[Mapping[str, Any]], list[str]]] = [_bins, _soc, _terminal]


def check_cross(cfg: Mapping[str, Any]) -> None:
    """Raise one ConfigError listing every cross-group rule the composed config breaks."""
    errs = [e for check in CROSS_CHECKS for e in check(cfg)]
    if errs:
        raise ConfigError("invalid config: " + "; ".join(errs))


def check_ignored_overrides(overrides: Sequence[str], sweep_raw: Mapping[str, Any], cfg: Mapping[str, Any]) -> None:
    """An override of ``mpc.h_r`` changes nothing when the sweep fixes its horizons (the runs take
    H_r from the sweep; only a sweep writing ``${mpc.h_r}`` follows it): say so instead."""
    keys = {o.split("=", 1)[0].lstrip("+~") for o in overrides if "=" in o}
    if "mpc.h_r" in keys and "${mpc.h_r}" not in repr(sweep_raw):
        horizons = validate_group("sweep", cfg["sweep"]).horizons
        raise ConfigError(
            f"mpc.h_r = {cfg['mpc']['h_r']}: ignored by sweep {cfg['sweep']['name']!r}, whose runs fix "
            f"H_r = {horizons}; allowed: a sweep whose runs take h_r: ${{mpc.h_r}}, or "
            f"sweep.runs with the horizons you want")
