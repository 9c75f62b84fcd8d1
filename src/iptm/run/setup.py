"""A run's typed config: :class:`RunSetup`, built once from the run's config
(:func:`iptm.run.config.run_config`, a run rule's ``params.cfg``) and passed down to
:func:`iptm.run.execute.execute_run`, the controller (``RunContext.models``) and the plant.

Apart from iptm.run.config: the rules that only read a sweep's runs (tables, statistics) import
that module, and the group names written here count as their code (iptm.pipeline.workflow)."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping

from iptm.config.schema import validate_group
from iptm.control.plugin_config import ControllerEntry
from iptm.run.config import DP_GROUPS, run_config
from iptm.run.spec import RunSpec
from iptm.sim import PlantSetup


@dataclass(frozen=True)
class RunSetup:
    """A run's typed config, built once from its run config (:meth:`of`) and passed down: the
    plant's groups, its controller's entry (None: the DP) and every group's model."""
    spec: RunSpec
    config: Mapping[str, Any]     # the run config as run_config made it (plain dicts): the run records
    # it, and a plug-in's ``RunContext.config`` holds its groups
    entry: ControllerEntry | None
    models: Mapping[str, Any]     # group -> its schema's model (validate_group), each group once
    plant: PlantSetup

    @classmethod
    def of(cls, spec: RunSpec, run_cfg: Mapping[str, Any]) -> "RunSetup":
        """The typed config of run ``spec`` from its run config ``run_cfg`` (``run_config(spec, cfg)``,
        a run rule's ``params.cfg``): exactly the groups its controller reads, or an error."""
        if spec.controller != "dp" and not isinstance(run_cfg.get("controller"), Mapping):
            raise ValueError(f"run {spec.run_id}: config has no controller entry (groups {sorted(run_cfg)}): pass "
                             "iptm.run.config.run_config(spec, cfg)")
        entry = None if spec.controller == "dp" else ControllerEntry.model_validate(dict(run_cfg["controller"]))
        groups = DP_GROUPS if entry is None else (*entry.groups, "controller")
        if sorted(run_cfg) != sorted(groups):
            raise ValueError(f"run {spec.run_id}: config has groups {sorted(run_cfg)}; a {spec.controller} run "
                             f"takes exactly {list(groups)}: pass iptm.run.config.run_config(spec, cfg)")
        models = {g: validate_group(g, run_cfg[g]) for g in groups if g != "controller"}
        plant = PlantSetup.from_config(run_cfg, **{f.name: models[f.name] for f in dataclasses.fields(PlantSetup)})
        return cls(spec, run_cfg, entry, models, plant)


def run_setup(spec: RunSpec, cfg: Mapping[str, Any]) -> RunSetup:
    """The typed config of run ``spec`` from the composed config ``cfg``: ``RunSetup.of(spec,
    run_config(spec, cfg))``."""
    return RunSetup.of(spec, run_config(spec, cfg))
