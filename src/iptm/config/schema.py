"""Schemas of the config groups and the one validation mechanism that checks them.

Each config group (``conf/<group>/*.yaml``) has a pydantic model in the module of the stage that
uses it; ``GROUP_SCHEMAS`` maps the group name to ``"module:Class"`` so this module imports a stage
only when its group is validated. Models derive from :class:`Strict`: unknown keys are errors, and
range constraints are declared on the fields (``Field(gt=0)``), so the error names the key path,
the value and the allowed range.

Library functions take the models, not the config's plain dicts: an entry point (a workflow
script, a CLI, the Snakefile, :func:`iptm.run.config.run_config`'s reader) builds them once, as a
stage's :class:`Groups` bundle (``PlantSetup.from_config(cfg)``) or one model
(``validate_group("sweep", cfg["sweep"])``), and passes them down.
"""
from __future__ import annotations

import dataclasses
import importlib
from typing import Any, Mapping, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError

# group name -> "module:Class". A stage adds its group here when it adds the schema.
GROUP_SCHEMAS: dict[str, str] = {
    "vehicle": "iptm.vehicle.params:VehicleParams",
    "conditions": "iptm.sim.params:Conditions",
    "constraints": "iptm.sim.params:Constraints",
    "plant": "iptm.sim.params:PlantSettings",
    "baseline": "iptm.control.rule_based:RuleBasedParams",
    "cycle": "iptm.sim.cycles:CycleConfig",
    "calibration": "iptm.sim.calibration_config:CalibrationConfig",
    "traffic": "iptm.traffic.config:TrafficConfig",
    "ego": "iptm.traffic.config:EgoConfig",
    "forecast": "iptm.forecast.config:ForecastConfig",
    "eco": "iptm.eco.config:EcoConfig",
    "mpc": "iptm.control.mpc_config:MPCConfig",
    "case": "iptm.run.sweep_config:CaseConfig",
    "sweep": "iptm.run.sweep_config:SweepConfig",
    "catalyst_id": "iptm.catalyst_id.config:CatalystIdConfig",
    "report": "iptm.report.config:ReportConfig",
    "dp": "iptm.optimum.config:DPConfig",
    "ecms": "iptm.control.ecms:ECMSParams",
    "controllers": "iptm.control.plugin_config:ControllerCatalogue",
    "stats": "iptm.pipeline.stats_config:StatsConfig",
}


class ConfigError(ValueError):
    """A config value is not allowed. The message names the key, the value and what is allowed."""


class Strict(BaseModel):
    """Base of every config schema: unknown keys are errors; values are immutable once validated."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)


def _schema(group: str) -> type[BaseModel]:
    try:
        target = GROUP_SCHEMAS[group]
    except KeyError:
        raise ConfigError(
            f"unknown config group {group!r}; allowed groups: {', '.join(sorted(GROUP_SCHEMAS))}"
        ) from None
    module, cls = target.split(":")
    return getattr(importlib.import_module(module), cls)


def _format(group: str, err: ValidationError) -> str:
    lines = []
    for e in err.errors():
        key = ".".join([group, *(str(p) for p in e["loc"])])
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            lines.append(f"{key} = {e['input']!r}: unknown key (not in the {group} schema)")
        elif e["type"] == "missing":
            lines.append(f"{key}: required key is missing")
        elif e["type"] == "value_error" or isinstance(e.get("input"), dict):
            # a cross-field check (model validator): its message names the values itself
            lines.append(f"{key}: {msg.removeprefix('Value error, ')}")
        else:
            lines.append(f"{key} = {e.get('input')!r}: {msg[0].lower() + msg[1:]}")
    return "invalid config: " + "; ".join(lines)


def validate_group(group: str, values: Mapping[str, Any]) -> Any:  # the group's model (typed Any: callers know it)
    """Validate one group's plain-dict values against its schema and return the model."""
    schema = _schema(group)
    try:
        return schema.model_validate(dict(values))
    except ValidationError as err:
        raise ConfigError(_format(group, err)) from None


def validate_config(cfg: Mapping[str, Any]) -> dict[str, BaseModel]:
    """Validate every group present in a composed config; top-level keys must be known groups
    (or ``seed``/``overrides``/``run``, which are plain values)."""
    out: dict[str, BaseModel] = {}
    for key, value in cfg.items():
        if key in ("seed", "overrides", "run"):
            continue
        if key not in GROUP_SCHEMAS:
            raise ConfigError(
                f"unknown top-level config key {key!r}; allowed: "
                f"{', '.join(sorted([*GROUP_SCHEMAS, 'seed', 'overrides', 'run']))}"
            )
        out[key] = validate_group(key, value)
    return out


B = TypeVar("B", bound="Groups")


@dataclasses.dataclass(frozen=True)
class Groups:
    """Base of a stage's typed bundle of config groups: a frozen dataclass whose fields are named as
    the groups and typed as their schemas (``vehicle: VehicleParams``). :meth:`from_config` is the
    one place that builds it: each group validated once (:func:`validate_group`); a field that
    defaults to None is a group the stage can do without (None when the config lacks it)."""

    @classmethod
    def from_config(cls: type[B], cfg: Mapping[str, Any], **models: Any) -> B:
        """The bundle of config ``cfg`` (a composed config or a slice of it); ``models``: groups
        given as models already (validated elsewhere, or derived, as a run's conditions)."""
        fields = dataclasses.fields(cls)
        unknown = sorted(set(models) - {f.name for f in fields})
        if unknown:
            raise TypeError(f"{cls.__name__}.from_config: {unknown} are not its groups "
                            f"({[f.name for f in fields]})")
        out: dict[str, Any] = {}
        for f in fields:
            if f.name in models:
                out[f.name] = models[f.name]
            elif f.name in cfg.keys():   # a Snakemake job's params too (keys, [name])
                out[f.name] = validate_group(f.name, cfg[f.name])
            elif f.default is None:
                out[f.name] = None
            else:
                raise ConfigError(f"config lacks group {f.name!r} (has {sorted(cfg.keys())}); "
                                  f"{cls.__name__} reads {[f.name for f in fields]}")
        return cls(**out)
