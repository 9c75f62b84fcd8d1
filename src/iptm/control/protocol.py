"""The controller plug-in: what a power-split controller is to the project.

A controller is an entry of ``conf/controller/`` (or of the config's ``controllers`` catalogue, e.g.
from a ``--configfile``): :class:`ControllerEntry` names a class, ``package.module:Class``, its
``params``, the config groups its runs read and whether it takes a preview. The class implements
:class:`Controller`:

- ``Class(**params)``: built once per run from the entry's ``params``;
- ``reset(run: RunContext) -> None``: before the trip; ``run`` holds the validated vehicle,
  conditions, constraints and plant settings, the run's config groups, the driven trip and, for a
  controller that takes a preview, the preview builder of the run;
- ``step(state: PlantState, preview: Preview | None) -> Command``: every second, the power split:
  ``Command(p_bat_w=...)`` (battery terminal power, + discharging) or ``Command(p_eng_w=...,
  engine_on=...)``; the plant applies the true switching and every limit
  (:mod:`iptm.sim.plant`). ``preview`` is None unless the entry takes one: then the multi-range
  preview of this second (:class:`iptm.forecast.preview.Preview`: H_r stages of 1 s, then
  stages of ``preview_dt2_s`` to the predicted trip end);
- ``stats() -> dict``: after the trip, values for the run's ``summary.json`` (JSON-serialisable).

The rule-based (``rule``), A-ECMS (``ecms``) and MPC (``mpc``) controllers are such entries.
``sweep.controllers`` lists further entries to run in every case of a sweep; their runs are named
by the entry (``bin7-eco-<name>``) and appear in the summary and gap-to-DP tables and figures.
``docs/controller_plugin.md`` has a 30-line example.
"""
from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, runtime_checkable

import pandas as pd

from iptm.config.schema import ConfigError
from iptm.control.plugin_config import PLANT_GROUPS, ControllerEntry
from iptm.forecast.preview import Preview, PreviewBuilder
from iptm.sim.params import Conditions, Constraints, PlantSettings
from iptm.sim.plant import Command, PlantState
from iptm.vehicle import models as m
from iptm.vehicle.params import VehicleParams

__all__ = ["PLANT_GROUPS", "ControllerEntry", "RunContext", "Controller", "load_class", "make_controller",
           "PlantLoop"]
PROTOCOL = ("reset", "step", "stats")


@dataclass(frozen=True)
class RunContext:
    """What a controller knows of its run before the trip (``reset``)."""
    run_id: str
    vehicle: VehicleParams
    conditions: Conditions
    constraints: Constraints
    plant: PlantSettings
    config: Mapping[str, Any]         # the run's config groups (plain dicts), ``groups`` of its entry
    trace: pd.DataFrame               # the driven 1 Hz trip (t_s, pos_m, v_mps); a causal controller
    # uses only its length (the destination a navigation system knows) or nothing of it
    drive: str                        # normal | eco
    preview_mode: str | None = None   # exact | estimated (a controller with a preview)
    h_r: int | None = None            # its short horizon (s)
    preview: PreviewBuilder | None = None   # the previews ``step`` receives, for sizing ahead
    # the same groups as their schemas' models, validated once for the run (a typed group:
    # ``run.models["ecms"]`` is an ECMSParams); ``config`` keeps the plain dicts
    models: Mapping[str, Any] = field(default_factory=dict)

    @property
    def p_aux_w(self) -> float:
        """The electrical auxiliary load of the run (W)."""
        return float(m.aux_power_w(self.vehicle, self.conditions.heating))


@runtime_checkable
class Controller(Protocol):
    def reset(self, run: RunContext) -> None: ...
    def step(self, state: PlantState, preview: Preview | None) -> Command: ...
    def stats(self) -> dict[str, Any]: ...


def load_class(name: str, entry: ControllerEntry) -> type:
    """The class of entry ``name``; one clear error if it cannot be imported or lacks the protocol."""
    module, _, attr = entry.cls.partition(":")
    where = f"controllers.{name}.class = {entry.cls!r}"
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as err:
        raise ConfigError(f"{where}: no module {err.name!r}; allowed: 'package.module:Class' of an importable "
                          "module (is its package installed, or its folder on PYTHONPATH?)") from None
    cls = getattr(mod, attr, None)
    if not inspect.isclass(cls):
        names = sorted(n for n, v in vars(mod).items() if inspect.isclass(v) and v.__module__ == mod.__name__)
        raise ConfigError(f"{where}: module {module!r} has no class {attr!r}; its classes: "
                          f"{', '.join(names) or 'none'}")
    missing = [p for p in PROTOCOL if not callable(getattr(cls, p, None))]
    if missing:
        raise ConfigError(f"{where}: class {attr} lacks {', '.join(missing)} of the controller protocol "
                          "(reset(run), step(state, preview) -> Command, stats() -> dict; "
                          "iptm.control.protocol)")
    return cls


def make_controller(name: str, entry: ControllerEntry) -> Controller:
    """``Class(**params)`` of entry ``name``."""
    cls = load_class(name, entry)
    try:
        return cls(**entry.params)
    except TypeError as err:
        raise ConfigError(f"controllers.{name}.params = {entry.params!r}: {cls.__name__}(**params) failed: "
                          f"{err}") from None


class PlantLoop:
    """The plant's face of a protocol controller (``command(k, state)``, iptm.sim.plant): each
    second, the preview of the run if the controller takes one, then ``step``."""

    def __init__(self, controller: Controller, preview: PreviewBuilder | None = None):
        self.controller, self.preview = controller, preview

    def command(self, k: int, state: PlantState) -> Command:
        pv = self.preview.at(k, state.p_trac_w) if self.preview is not None else None
        cmd = self.controller.step(state, pv)
        if not isinstance(cmd, Command):
            raise TypeError(f"{type(self.controller).__name__}.step returned {type(cmd).__name__}; allowed: "
                            "iptm.sim.plant.Command (p_bat_w, or p_eng_w with engine_on)")
        return cmd
