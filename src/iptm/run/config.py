"""The config of a run: :func:`run_config` is the one place that says which config groups a run
reads and writes what its id sets into them (the condition of its tag, the MPC's H_r and solver
variant). The rules pass it as their ``params`` (a change elsewhere does not rerun a run) and
:func:`iptm.run.execute.execute_run` takes it; a run's ``config.yaml`` records it.
"""
from __future__ import annotations

from typing import Any, Callable, Mapping

from iptm.config.schema import ConfigError, validate_group
from iptm.run.spec import RunSpec

# The config groups each controller's runs read, in the order of the params Snakemake recorded for
# the results (it compares the params' repr, so another order would rerun every run).
GROUPS: dict[str, tuple[str, ...]] = {
    "rule": ("vehicle", "constraints", "plant", "baseline", "conditions"),
    "mpc": ("vehicle", "constraints", "plant", "baseline", "conditions", "mpc"),
    "dp": ("vehicle", "conditions", "constraints", "plant", "baseline", "dp"),
    "ecms": ("vehicle", "conditions", "constraints", "plant", "baseline", "ecms"),
}


def conditions_for(cfg: Mapping[str, Any], tag: str | None) -> dict[str, Any]:
    """The conditions group of the runs tagged ``tag`` with a condition of the config's conditions
    sweep (None: the config's own conditions)."""
    base = validate_group("conditions", cfg["conditions"]).model_dump()
    if tag is None:
        return base
    if "sweep" not in cfg:
        raise ConfigError(f"run tag {tag!r} names a condition of a conditions sweep, but the config "
                          "has no sweep group; allowed: an untagged run, or a config with its sweep")
    variants = validate_group("sweep", cfg["sweep"]).conditions
    for v in variants:
        if v.tag == tag:
            out = dict(base, t_amb_c=v.t_amb_c)
            if v.start == "cold":
                out.update(t_cl0_c=v.t_amb_c, t_cat0_c=v.t_amb_c)
            if v.heating is not None:
                out["heating"] = v.heating
            validate_group("conditions", out)
            return out
    raise ConfigError(f"run tag {tag!r} is not a condition of sweep {cfg['sweep']['name']!r}; allowed: "
                      + ", ".join(v.tag for v in variants))


def _mpc(spec: RunSpec, cfg: Mapping[str, Any]) -> dict[str, Any]:
    out = {**cfg["mpc"], "h_r": spec.h_r}
    if spec.solver_variant:
        solver, warm = spec.solver_variant
        out.update(solver=solver, warm_start=warm)
    return out


# the groups a run's id writes into; every other group is taken as the config has it
_SET_BY_ID: dict[str, Callable[[RunSpec, Mapping[str, Any]], dict[str, Any]]] = {
    "conditions": lambda spec, cfg: conditions_for(cfg, spec.condition_tag),
    "mpc": _mpc,
}


def run_config(spec: RunSpec, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The config of run ``spec`` from the composed config ``cfg``: the groups its controller reads
    (``GROUPS``), with the conditions of its condition tag and, for an MPC run, the id's H_r (and
    solver variant) written into the mpc group."""
    groups = GROUPS[spec.controller]
    missing = [g for g in groups if g not in cfg]
    if missing:
        raise ConfigError(f"run {spec.run_id}: config lacks groups {missing}; a {spec.controller} run "
                          f"reads {list(groups)}")
    return {g: _SET_BY_ID[g](spec, cfg) if g in _SET_BY_ID else cfg[g] for g in groups}
