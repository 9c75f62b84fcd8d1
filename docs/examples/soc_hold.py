"""A power-split controller from outside the project (docs/controller_plugin.md): load levelling
that holds the battery at its initial SOC and keeps the catalyst lit, in 30 lines of code."""
from iptm.sim.plant import Command


class SocHold:
    """Engine on above ``p_on_w`` of bus demand, below ``soc_band`` under SOC_0, or while the
    catalyst is below ``t_cat_on_c``; when on it delivers the demand plus ``k_soc_w`` per unit of
    SOC short of SOC_0, at least ``p_eng_min_w``. No preview."""

    def __init__(self, p_on_w: float, soc_band: float, k_soc_w: float, p_eng_min_w: float, t_cat_on_c: float):
        self.p_on_w, self.soc_band, self.k_soc_w = p_on_w, soc_band, k_soc_w
        self.p_eng_min_w, self.t_cat_on_c = p_eng_min_w, t_cat_on_c

    def reset(self, run):
        """Before the trip: ``run`` is an iptm.control.protocol.RunContext."""
        self.soc0, self.p_max_w = run.conditions.soc0, run.vehicle.engine.p_max_w
        self.steps, self.on_steps = 0, 0

    def step(self, state, preview):
        """Every second: the engine request (the plant applies the limits)."""
        p_req = state.p_trac_w + state.p_aux_w + self.k_soc_w * (self.soc0 - state.soc)
        on = (p_req > self.p_on_w or state.soc < self.soc0 - self.soc_band
              or state.t_cat_c < self.t_cat_on_c)
        self.steps, self.on_steps = self.steps + 1, self.on_steps + on
        p_eng = min(max(p_req, self.p_eng_min_w), self.p_max_w) if on else 0.0
        return Command(p_eng_w=p_eng, engine_on=on, info={"mode": "soc_hold_on" if on else "ev"})

    def stats(self):
        """After the trip: extra values for the run's summary.json."""
        return {"soc_hold_engine_on_share": self.on_steps / max(self.steps, 1)}
