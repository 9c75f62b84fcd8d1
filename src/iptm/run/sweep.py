"""Expand a sweep (conf/sweep/) over the case catalogue (conf/case/) into runs.

A run is :class:`iptm.run.spec.RunSpec` (trip, drive, controller, preview, H_r, tag); a sweep's trips
are the ego vehicles of its bins (``bin7``, or ``bin7_q30`` with several egos per bin,
:func:`iptm.traffic.ego.ego_trips`), its tags the conditions of a conditions sweep (``warm_m20``,
:class:`iptm.run.sweep_config.ConditionVariant`; none for the conditions group itself). Its id is
readable and unique: ``bin7-normal-rule`` for the baseline (no preview, no horizon),
``bin7_q30-eco-mpc-estimated-hr5-cold_m7`` for an MPC run. The same run asked for twice (e.g. by
Cases A and I) is built once.

The functions take the sweep's typed config, :class:`SweepSetup`, built once by the caller's entry
(the Snakefile: ``SweepSetup.from_config(CFG)``; a script: of its params' config slice).
"""
from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral

from iptm.config.schema import ConfigError, Groups
from iptm.control.plugin_config import ControllerCatalogue
from iptm.run.config import catalogue_entry, tagged_conditions
from iptm.run.spec import RunSpec
from iptm.run.sweep_config import CaseConfig, SweepConfig
from iptm.sim.params import Conditions
from iptm.traffic.config import EgoConfig
from iptm.traffic.ego import EgoTrip, ego_label, ego_trips, label_bin

__all__ = ["SweepSetup", "trip_bin", "expand", "plugin_runs", "case_run", "sweep_trips", "condition_tags",
           "horizons", "SCENARIOS", "scenario_runs"]


@dataclass(frozen=True)
class SweepSetup(Groups):
    """A sweep's typed config: the case catalogue, the sweep, the ego trips' group; the conditions
    for a conditions sweep's tags (:func:`condition_tags`) and the controller catalogue for
    ``sweep.controllers`` (None: the project's entries, conf/controller/)."""
    case: CaseConfig
    sweep: SweepConfig
    ego: EgoConfig
    conditions: Conditions | None = None
    controllers: ControllerCatalogue | None = None


def trip_bin(spec: RunSpec) -> int | None:
    """The ego bin of a run on an ego trip (``bin7``, ``bin7_q30`` -> 7), None for other trips."""
    return label_bin(spec.trip)


def _run(case, trip: str, h_r: int, tag: str | None = None) -> RunSpec:
    """A case's run on a trip: a controller without preview (rule-based) takes no horizon."""
    if case.preview == "none":
        return RunSpec(trip, case.drive, case.controller, tag=tag)
    return RunSpec(trip, case.drive, case.controller, case.preview, h_r, tag)


def sweep_trips(s: SweepSetup) -> list[EgoTrip]:
    """The ego trips of the config (the ego group's bins are the sweep's, conf/ego/paper.yaml)."""
    return ego_trips(s.ego)


def horizons(s: SweepSetup) -> list[int]:
    """The sweep's short horizons H_r, ascending."""
    return s.sweep.horizons


def condition_tags(s: SweepSetup) -> list[str | None]:
    """The run tags of the sweep's conditions, in the sweep's order: None for the conditions group
    itself (no variants, or a variant equal to it: the paper runs are not run twice)."""
    variants = s.sweep.conditions
    if not variants:
        return [None]
    if s.conditions is None:
        raise ConfigError(f"sweep {s.sweep.name!r} has conditions {[v.tag for v in variants]}, but the "
                          "config slice has no conditions group; allowed: a slice with it")
    base = tagged_conditions(s.conditions, s.sweep, None)
    out: list[str | None] = []
    for v in variants:
        tag = None if tagged_conditions(s.conditions, s.sweep, v.tag) == base else v.tag
        if tag not in out:
            out.append(tag)
    return out


def expand(s: SweepSetup) -> list[RunSpec]:
    """All runs of the config's sweep, sorted by bin then id, without duplicates."""
    cases, sweep = s.case.cases, s.sweep
    trips = [t for t in sweep_trips(s) if t.bin in sweep.bins]
    tags = condition_tags(s)
    runs: set[RunSpec] = set()
    for block in sweep.runs:
        for name in block.cases:
            if name not in cases:
                raise ConfigError(f"sweep.runs case {name!r} is not in the case catalogue; "
                                  f"allowed: {', '.join(cases)}")
            runs.update(_run(cases[name], t.label, h, tag) for t in trips for h in block.h_r
                        for tag in tags)
    runs.update(plugin_runs(s, runs))
    return sorted(runs, key=lambda r: (trip_bin(r), r.run_id))


def plugin_runs(s: SweepSetup, case_runs: set[RunSpec]) -> set[RunSpec]:
    """The runs of ``sweep.controllers`` in every case of the sweep's runs ``case_runs``: a
    controller without a preview on each (trip, drive, tag), one with a preview on each run that
    has one (same preview and H_r)."""
    out: set[RunSpec] = set()
    for name in s.sweep.controllers:
        if name in ("rule", "mpc", "dp"):
            raise ConfigError(f"sweep.controllers lists {name!r}, which the cases run already; allowed: "
                              "other entries of the controller catalogue (controllers)")
        try:
            entry = catalogue_entry(s.controllers, name)
            if entry.preview:
                mine = {RunSpec(r.trip, r.drive, name, r.preview, r.h_r, r.tag) for r in case_runs if r.preview}
            else:
                mine = {RunSpec(r.trip, r.drive, name, tag=r.tag) for r in case_runs}
        except ValueError as err:   # a name run ids cannot carry (RunSpec) or not in the catalogue
            raise ConfigError(f"sweep.controllers: {err}") from None
        if not mine:
            raise ConfigError(f"sweep.controllers: {name!r} takes a preview, but the sweep has no case with one; "
                              "allowed: a sweep with an MPC case, or an entry with preview: false")
        out |= mine
    return out


def case_run(s: SweepSetup, case: str, trip: int | str, h_r: int,
             tag: str | None = None) -> RunSpec:
    """The run that realises a named case for an ego trip (a bin number: its single ego
    ``bin<b>``), horizon and condition tag."""
    label = ego_label(int(trip)) if isinstance(trip, Integral) else str(trip)
    return _run(s.case.cases[case], label, h_r, tag)


# the paper's two scenarios (Figs. 8-11): the cases each one compares, in the paper's order
SCENARIOS = {"I": ["A", "B", "C"], "II": ["I", "II", "III", "IV"]}


def scenario_runs(s: SweepSetup, scenario: str, b: int, h_r: int = 5) -> dict[str, str]:
    """label -> run_id of a scenario's cases for one bin (Case I = A is drawn once)."""
    out: dict[str, str] = {}
    for case in SCENARIOS[scenario]:
        rid = case_run(s, case, b, h_r).run_id
        if rid not in out.values():
            out[s.case.cases[case].label] = rid
    return out
