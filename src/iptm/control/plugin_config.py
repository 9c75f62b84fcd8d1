"""Schema of the controller catalogue (``conf/controller/``, the config's ``controllers``): what an
entry says. The protocol its class implements is :mod:`iptm.control.protocol`; this module imports
only the config schema, so that validating a config does not import the controllers."""
from __future__ import annotations

from typing import Any

from pydantic import ConfigDict, Field, RootModel, model_validator

from iptm.config.schema import Strict

PLANT_GROUPS = ("vehicle", "conditions", "constraints", "plant")   # every run reads these
_CLASS_PATH = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$"


class ControllerEntry(Strict):
    """One controller of the catalogue (``conf/controller/<name>.yaml``)."""
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, populate_by_name=True)

    cls: str = Field(alias="class", pattern=_CLASS_PATH)   # package.module:Class
    preview: bool = False           # takes the multi-range preview: its run ids carry preview and H_r
    preview_dt2_s: int | None = Field(default=None, ge=1)   # long-range stage of that preview (s);
    # None: the class's own ``preview_dt2_s(models)`` says, given the run's typed groups (the MPC's
    # follows its long grid)
    groups: list[str] = Field(default_factory=lambda: list(PLANT_GROUPS))   # config groups its runs read
    params: dict[str, Any] = Field(default_factory=dict)   # keyword arguments of Class(...)

    @model_validator(mode="after")
    def _groups(self):
        missing = [g for g in PLANT_GROUPS if g not in self.groups]
        if missing:
            raise ValueError(f"groups={self.groups} lacks {missing}: every run reads {list(PLANT_GROUPS)}")
        if len(set(self.groups)) != len(self.groups) or "controller" in self.groups:
            raise ValueError(f"groups={self.groups}: each group once, and not 'controller' (the entry itself)")
        return self

    def dump(self) -> dict[str, Any]:
        """The entry as its run's config records it (``class`` spelled as in conf/)."""
        return self.model_dump(by_alias=True)


class ControllerCatalogue(RootModel[dict[str, ControllerEntry]]):
    """The config's ``controllers``: entry name -> :class:`ControllerEntry`."""
    model_config = ConfigDict(frozen=True)


