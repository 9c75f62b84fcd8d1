"""Schema of the stats config group (``conf/stats/*.yaml``): the savings to score over the ego
trips, their paper values and the confidence interval's settings. A light module (pydantic only),
so that validating the config (every Snakemake start) does not import scipy; the statistics are
:mod:`iptm.pipeline.stats`."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from iptm.config.schema import Strict


class PaperValue(Strict):
    bin: int = Field(ge=1, le=10)
    pct: float


class Saving(Strict):
    name: str = Field(min_length=1)
    case: str
    ref: str
    paper: list[PaperValue] = Field(default_factory=list)
    paper_mean_pct: float | None = None


class Bootstrap(Strict):
    n_resamples: int = Field(ge=100)
    seed: int = Field(ge=0)


class StatsConfig(Strict):
    level: float = Field(gt=0, lt=1)
    method: Literal["t", "bootstrap"]
    bootstrap: Bootstrap
    savings: list[Saving] = Field(min_length=1)

    @model_validator(mode="after")
    def _names(self):
        names = [s.name for s in self.savings]
        if len(set(names)) != len(names):
            raise ValueError(f"savings names {names} must be unique")
        return self
