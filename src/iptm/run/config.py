"""The config of a run: :func:`run_config` is the one place that says which config groups a run reads
(a controller's: the ``groups`` of its entry in the controller catalogue, ``controllers``,
conf/controller/, plus the entry itself as group ``controller``; the DP's: ``DP_GROUPS``) and writes
what its id sets into them (the condition of its tag, the H_r and solver variant). The rules pass it
as their ``params`` (a change elsewhere does not rerun a run), and a run's ``config.yaml`` records
it. :class:`iptm.run.setup.RunSetup` is that config typed, built once from it;
:func:`iptm.run.execute.execute_run` takes it.
"""
from __future__ import annotations

import functools
from typing import Any, Callable, Mapping

import yaml

from iptm.config.schema import ConfigError, validate_group
from iptm.control.plugin_config import ControllerCatalogue, ControllerEntry
from iptm.run.spec import RunSpec
from iptm.run.sweep_config import SweepConfig
from iptm.sim.params import Conditions

# The config groups of a DP run (the optimum, not a controller of the catalogue), in the order of
# the params Snakemake recorded for the results (it compares the params' repr).
DP_GROUPS = ("vehicle", "conditions", "constraints", "plant", "baseline", "dp")


# The project's controllers: entries conf/controller/<name>.yaml (the defaults of the config's
# catalogue, conf/config.yaml), and the catalogue of a config slice without ``controllers``.
PROJECT_CONTROLLERS = ("rule", "mpc", "ecms")


@functools.lru_cache(maxsize=None)
def _project_entries() -> dict[str, dict[str, Any]]:
    from iptm.config.compose import CONF_DIR

    return {n: yaml.safe_load((CONF_DIR / "controller" / f"{n}.yaml").read_text()) for n in PROJECT_CONTROLLERS}


def controller_entry(cfg: Mapping[str, Any], name: str) -> ControllerEntry:
    """Entry ``name`` of the config's controller catalogue (``controllers``; a config slice
    without one: the project's entries, conf/controller/), or one error naming the entries."""
    raw = cfg["controllers"] if "controllers" in cfg else _project_entries()
    return catalogue_entry(validate_group("controllers", raw), name)


def catalogue_entry(catalogue: ControllerCatalogue | None, name: str) -> ControllerEntry:
    """Entry ``name`` of a controller catalogue (None: the project's entries, conf/controller/),
    or one error naming the entries."""
    entries = (catalogue if catalogue is not None else _project_catalogue()).root
    if name not in entries:
        raise ConfigError(f"controller {name!r} is not in the controller catalogue (controllers, "
                          f"conf/controller/); allowed: {', '.join(sorted(entries)) or 'none'}")
    return entries[name]


@functools.lru_cache(maxsize=None)
def _project_catalogue() -> ControllerCatalogue:
    return validate_group("controllers", _project_entries())


def run_groups(spec: RunSpec, cfg: Mapping[str, Any]) -> tuple[str, ...]:
    """The config groups of run ``spec``: its controller entry's ``groups`` and ``controller``."""
    if spec.controller == "dp":
        return DP_GROUPS
    entry = controller_entry(cfg, spec.controller)
    if entry.preview != (spec.preview is not None):
        raise ConfigError(f"run {spec.run_id}: controller {spec.controller!r} "
                          f"{'takes' if entry.preview else 'takes no'} preview (controllers.{spec.controller}"
                          f".preview = {entry.preview}); allowed: <trip>-<drive>-{spec.controller}"
                          f"{'-<exact|estimated>-hr<N>' if entry.preview else ''}[-<tag>]")
    return (*entry.groups, "controller")


def conditions_for(cfg: Mapping[str, Any], tag: str | None) -> dict[str, Any]:
    """The conditions group of the runs tagged ``tag`` with a condition of the config's conditions
    sweep (None: the config's own conditions)."""
    sweep = validate_group("sweep", cfg["sweep"]) if tag is not None and "sweep" in cfg else None
    return tagged_conditions(validate_group("conditions", cfg["conditions"]), sweep, tag)


def tagged_conditions(conditions: Conditions, sweep: SweepConfig | None, tag: str | None) -> dict[str, Any]:
    """The conditions group (plain values) of the runs tagged ``tag`` with a condition of the
    sweep's conditions (None: ``conditions`` itself)."""
    base = conditions.model_dump()
    if tag is None:
        return base
    if sweep is None:
        raise ConfigError(f"run tag {tag!r} names a condition of a conditions sweep, but the config "
                          "has no sweep group; allowed: an untagged run, or a config with its sweep")
    for v in sweep.conditions:
        if v.tag == tag:
            out = dict(base, t_amb_c=v.t_amb_c)
            if v.start == "cold":
                out.update(t_cl0_c=v.t_amb_c, t_cat0_c=v.t_amb_c)
            if v.heating is not None:
                out["heating"] = v.heating
            validate_group("conditions", out)   # a variant's conditions are valid conditions
            return out
    raise ConfigError(f"run tag {tag!r} is not a condition of sweep {sweep.name!r}; allowed: "
                      + ", ".join(v.tag for v in sweep.conditions))


def _mpc(spec: RunSpec, cfg: Mapping[str, Any]) -> dict[str, Any]:
    out = {**cfg["mpc"], "h_r": spec.h_r} if spec.h_r is not None else dict(cfg["mpc"])
    if spec.solver_variant:
        solver, warm = spec.solver_variant
        out.update(solver=solver, warm_start=warm)
    return out


# the groups a run's id writes into; every other group is taken as the config has it
_SET_BY_ID: dict[str, Callable[[RunSpec, Mapping[str, Any]], dict[str, Any]]] = {
    "conditions": lambda spec, cfg: conditions_for(cfg, spec.condition_tag),
    "mpc": _mpc,
    "controller": lambda spec, cfg: controller_entry(cfg, spec.controller).dump(),
}


def run_config(spec: RunSpec, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The config of run ``spec`` from the composed config ``cfg``: the groups its controller reads
    (:func:`run_groups`), with the conditions of its condition tag, for an MPC run the id's H_r
    (and solver variant) written into the mpc group, and its controller's entry as ``controller``."""
    groups = run_groups(spec, cfg)
    missing = [g for g in groups if g not in cfg and g != "controller"]
    if missing:
        raise ConfigError(f"run {spec.run_id}: config lacks groups {missing}; a {spec.controller} run "
                          f"reads {list(groups)}")
    return {g: _SET_BY_ID[g](spec, cfg) if g in _SET_BY_ID else cfg[g] for g in groups}

