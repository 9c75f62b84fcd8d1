"""The MPC as a controller of the catalogue (conf/controller/mpc.yaml, :mod:`iptm.control.protocol`):
a thin wrapper of :class:`iptm.control.mpc.MPCController`, as the rule-based and A-ECMS entries
wrap theirs, and the solve statistics a run's ``summary.json`` records."""
from __future__ import annotations

from typing import Any

import numpy as np

from iptm.control.mpc import MPCController
from iptm.control.mpc_config import MPCConfig
from iptm.forecast.preview import Preview
from iptm.sim.metrics import solve_stats
from iptm.sim.plant import Command, PlantState


class MPCPlugin:
    """The MPC as a controller of the catalogue (conf/controller/mpc.yaml, iptm.control.protocol):
    its settings are the run's mpc group (with the run id's H_r), its fallback the baseline group's
    rule-based controller; ``step`` solves on the preview the run floor passes."""

    def __init__(self) -> None:
        self.ctl: MPCController | None = None

    @staticmethod
    def preview_dt2_s(models) -> int:
        """The preview's long stage: the one the MPC's long grid needs (the run's mpc.long_grid)."""
        return int(round(models["mpc"].preview_dt2_s))

    def reset(self, run) -> None:   # an iptm.control.protocol.RunContext
        mcfg: MPCConfig = run.models["mpc"]
        if mcfg.h_r != run.h_r:
            raise ValueError(f"run {run.run_id}: mpc.h_r = {mcfg.h_r} differs from the run's H_r = {run.h_r} "
                             "(run_config writes it): pass iptm.run.config.run_config(spec, cfg)")
        self.ctl = MPCController(run.vehicle, run.conditions, run.constraints, run.plant, mcfg, run.preview,
                                 run.models["baseline"])

    def step(self, state: PlantState, preview: Preview | None) -> Command:
        assert self.ctl is not None, "reset(run) first"
        return self.ctl.command(state.k, state, preview)

    def stats(self) -> dict:
        """The solves of the run: times, iterations, fallbacks, retries, NLPs, machine load."""
        ctl = self.ctl
        assert ctl is not None, "reset(run) first"
        st = ctl.stats
        it = np.asarray(st.iterations, float)
        out: dict[str, Any] = dict(solve_stats(st.solve_ms))
        out.update({k.replace("solve_ms", "solve_cpu_ms"): v for k, v in solve_stats(st.solve_cpu_ms).items()})
        out.update({"fallbacks": int(st.fallbacks),
                    "fallback_kinds": dict(sorted(st.fallback_kinds.items())),
                    "infeasible_solves": int(st.infeasible),
                    "retries": int(st.retries),
                    "retry_kinds": dict(sorted(st.retry_kinds.items())),
                    "solver": ctl.cfg.solver,
                    "solver_iterations_median": float(np.median(it)) if len(it) else None,
                    "solver_iterations_max": float(it.max()) if len(it) else None,
                    "nlp_build_s": float(ctl.build_s),
                    "nlp_compiled": f"{sum(n.compiled for n in ctl.nlps.values())}/{len(ctl.nlps)}",
                    "mpc_departure_ms": st.departure_ms,
                    "mpc_departure_cpu_ms": st.departure_cpu_ms,
                    "mpc_departure_iters": st.departure_iters,
                    "mpc_departure_retries": int(st.departure_retries),
                    "load1_mean": float(np.mean(st.load1)) if st.load1 else None,
                    "load1_max": float(np.max(st.load1)) if st.load1 else None})
        return out
