"""Expand a sweep (conf/sweep/) over the case catalogue (conf/case/) into run specs.

A run is (ego bin, drive, controller, preview, H_r). Its id is readable and unique:
``bin7-normal-rule`` for the baseline (no preview, no horizon), ``bin7-eco-mpc-estimated-hr5``
for the MPC. The same run asked for twice (e.g. by two cases) is built once.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping

from iptm.config.schema import ConfigError, validate_group

RUN_ID = re.compile(r"^bin(?P<bin>\d+)-(?P<drive>normal|eco)-(?P<controller>rule|mpc)"
                    r"(?:-(?P<preview>exact|estimated)-hr(?P<h_r>\d+))?$")


@dataclass(frozen=True, order=True)
class RunSpec:
    bin: int
    drive: str
    controller: str
    preview: str = "none"
    h_r: int = 0

    @property
    def run_id(self) -> str:
        base = f"bin{self.bin}-{self.drive}-{self.controller}"
        return base if self.controller == "rule" else f"{base}-{self.preview}-hr{self.h_r}"

    @classmethod
    def parse(cls, run_id: str) -> "RunSpec":
        mt = RUN_ID.match(run_id)
        if not mt:
            raise ValueError(f"run id {run_id!r} is not of the form bin<b>-<normal|eco>-rule or "
                             "bin<b>-<normal|eco>-mpc-<exact|estimated>-hr<H_r>")
        d = mt.groupdict()
        if d["controller"] == "rule":
            return cls(int(d["bin"]), d["drive"], "rule")
        return cls(int(d["bin"]), d["drive"], "mpc", d["preview"], int(d["h_r"]))


def expand(cfg: Mapping[str, Any]) -> list[RunSpec]:
    """All runs of the config's sweep, sorted, without duplicates."""
    cases = validate_group("case", cfg["case"]).cases
    sweep = validate_group("sweep", cfg["sweep"])
    runs: set[RunSpec] = set()
    for block in sweep.runs:
        for name in block.cases:
            if name not in cases:
                raise ConfigError(f"sweep.runs case {name!r} is not in the case catalogue; "
                                  f"allowed: {', '.join(cases)}")
            c = cases[name]
            for b in sweep.bins:
                if c.controller == "rule":
                    runs.add(RunSpec(b, c.drive, "rule"))
                else:
                    runs.update(RunSpec(b, c.drive, "mpc", c.preview, h) for h in block.h_r)
    return sorted(runs)


def case_run(cfg: Mapping[str, Any], case: str, bin_: int, h_r: int) -> RunSpec:
    """The run that realises a named case for a bin and horizon."""
    c = validate_group("case", cfg["case"]).cases[case]
    if c.controller == "rule":
        return RunSpec(bin_, c.drive, "rule")
    return RunSpec(bin_, c.drive, "mpc", c.preview, h_r)
