"""A run's identity: :class:`RunSpec` and its id string, written by :func:`run_id` and read back by
:func:`parse_run_id` (the only parser of run ids: rules, scripts and tables all use it).

Grammar: ``<trip>-<drive>-<controller>[-<preview>-hr<H_r>][-<tag>]``: an MPC run has a preview and a
short horizon (``bin7-eco-mpc-estimated-hr5``), the rule-based, DP and A-ECMS runs have neither
(``bin7-normal-rule``, ``-dp``, ``-ecms``). A plug-in controller (an entry of ``conf/controller/``,
:mod:`iptm.control.protocol`) is named by its entry, with a preview and H_r when its entry takes a
preview (``bin7-eco-soc_hold``, ``bin7-eco-mine-exact-hr5``); whether the catalogue has that entry
is the config's to say (:func:`iptm.run.config.run_config`), not the id's. The optional tag is a
condition of a conditions sweep (``cold_m7``, :attr:`iptm.run.sweep_config.ConditionVariant.tag`) or,
on an MPC run, a solver variant ``<solver><warm|cold>`` (``ipoptcold``, :func:`solver_tag`). Labels
use letters, digits, ``_``, ``.``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal, get_args

from iptm.control.mpc_config import MPCConfig

_LABEL = re.compile(r"^[A-Za-z0-9_.]+$")
DRIVES = ("normal", "eco")
CONTROLLERS = ("rule", "mpc", "dp", "ecms")   # the project's own; a plug-in adds its entry's name
PREVIEW_CONTROLLERS = ("mpc",)   # the project's controllers with a preview and a short horizon H_r in their id
PREVIEWS = ("exact", "estimated")
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")   # a controller's name (an entry of conf/controller/)
RESERVED = (*DRIVES, *PREVIEWS)   # not a controller's name: the id would read ambiguously


def check_controller_name(name: str) -> None:
    """A controller name that run ids can carry: letters, digits and ``_`` (a letter first), not a
    drive or preview word."""
    if not isinstance(name, str) or not _NAME.match(name) or name in RESERVED:
        raise ValueError(f"controller={name!r}; allowed: {', '.join(CONTROLLERS)} or a plug-in's entry name "
                         f"(letters, digits, '_', a letter first; not {', '.join(RESERVED)})")
SOLVERS: tuple[str, ...] = get_args(MPCConfig.model_fields["solver"].annotation)   # mpc.solver's values
_SOLVER_TAG = re.compile(rf"^({'|'.join(SOLVERS)})(warm|cold)$")


@dataclass(frozen=True)
class RunSpec:
    """What a run is. ``trip`` labels the ego trip (``bin7``, ``udds``); ``tag`` an optional
    variant (the condition of a conditions-sweep run, or an MPC run's solver variant)."""
    trip: str
    drive: Literal["normal", "eco"]
    controller: str   # rule, mpc, dp, ecms or a plug-in's entry name
    preview: Literal["exact", "estimated"] | None = None
    h_r: int | None = None
    tag: str | None = None

    def __post_init__(self):
        if not _LABEL.match(self.trip):
            raise ValueError(f"trip label {self.trip!r}: use letters, digits, '_' or '.'")
        if self.drive not in DRIVES:
            raise ValueError(f"drive={self.drive!r}; allowed: {', '.join(DRIVES)}")
        check_controller_name(self.controller)
        builtin = self.controller in CONTROLLERS
        if self.controller in PREVIEW_CONTROLLERS or (not builtin and (self.preview, self.h_r) != (None, None)):
            if self.preview not in PREVIEWS:
                raise ValueError(f"preview={self.preview!r} for a {self.controller} run; allowed: "
                                 f"{', '.join(PREVIEWS)}")
            if self.h_r is None or int(self.h_r) < 1:
                raise ValueError(f"h_r={self.h_r} for a {self.controller} run; must be an integer >= 1")
        elif self.preview is not None or self.h_r is not None:
            raise ValueError(f"a {self.controller} run takes no preview/h_r (got preview={self.preview!r}, "
                             f"h_r={self.h_r})")
        if self.tag is not None and not _LABEL.match(self.tag):
            raise ValueError(f"tag {self.tag!r}: use letters, digits, '_' or '.'")

    @property
    def run_id(self) -> str:
        return run_id(self.trip, self.drive, self.controller, self.preview, self.h_r, self.tag)

    @property
    def needs_forecast(self) -> bool:
        """The run reads the ego's speed forecast (an estimated preview's long range)."""
        return self.preview == "estimated"

    @property
    def needs_plans(self) -> bool:
        """The run reads the ego's eco-driving plans (an eco run's short-range preview)."""
        return self.drive == "eco" and self.preview is not None

    @property
    def solver_variant(self) -> tuple[str, bool] | None:
        """(solver, warm start) of an MPC run tagged ``<solver><warm|cold>``, else None."""
        m = _SOLVER_TAG.match(self.tag or "") if self.controller in PREVIEW_CONTROLLERS else None
        return (m.group(1), m.group(2) == "warm") if m else None

    @property
    def condition_tag(self) -> str | None:
        """The tag when it names a condition of a conditions sweep (any tag but a solver variant)."""
        return None if self.solver_variant else self.tag


def run_id(trip: str, drive: str, controller: str, preview: str | None = None,
           h_r: int | None = None, tag: str | None = None) -> str:
    """Readable run id: ``bin7-eco-mpc-estimated-hr5``, ``bin7-normal-rule`` (also ``-dp``,
    ``-ecms``), optional ``-<tag>``."""
    parts = [trip, drive, controller]
    if controller in PREVIEW_CONTROLLERS or (controller not in CONTROLLERS and preview is not None):
        parts += [str(preview), f"hr{int(h_r)}"]  # type: ignore[arg-type]
    if tag:
        parts.append(tag)
    return "-".join(parts)


def solver_tag(solver: str, warm_start: bool) -> str:
    """The tag of an MPC run with another solver or initialisation: ``ipoptcold``."""
    if solver not in SOLVERS:
        raise ValueError(f"solver {solver!r}; allowed: {', '.join(SOLVERS)}")
    return f"{solver}{'warm' if warm_start else 'cold'}"


def parse_run_id(rid: str) -> RunSpec:
    """Inverse of :func:`run_id` (for Snakemake wildcards): one clear error for any other string."""
    parts = rid.split("-")
    # a preview and a horizon follow the controller: the MPC's always, a plug-in's when its entry takes one
    n_fixed = 5 if len(parts) >= 3 and (parts[2] in PREVIEW_CONTROLLERS or (
        parts[2] not in CONTROLLERS and len(parts) >= 5 and parts[3] in PREVIEWS)) else 3
    if len(parts) in (n_fixed, n_fixed + 1) and (n_fixed == 3 or re.fullmatch(r"hr\d+", parts[4])):
        tag = parts[n_fixed] if len(parts) > n_fixed else None
        try:
            if n_fixed == 5:
                return RunSpec(parts[0], parts[1], parts[2], parts[3], int(parts[4][2:]), tag)  # type: ignore[arg-type]
            return RunSpec(parts[0], parts[1], parts[2], tag=tag)  # type: ignore[arg-type]
        except ValueError as err:
            raise ValueError(f"run id {rid!r}: {err}") from None
    raise ValueError(f"run id {rid!r} is not <trip>-<normal|eco>-<rule|dp|ecms|plug-in>[-tag] or "
                     f"<trip>-<normal|eco>-<mpc|plug-in>-<exact|estimated>-hr<N>[-tag]")
