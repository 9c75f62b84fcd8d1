"""Issue 11: demand per hour equals the configured profile; the generated signal plan gives both
corridor directions a non-zero bandwidth (read back from the SUMO programs, brute force); Webster
splits and the flow bookkeeping checked against hand values."""
import xml.etree.ElementTree as ET
from collections import Counter

import numpy as np
import pytest

from conftest import small_cfg
from iptm.traffic.timing import _split_greens, movement_flows, signal_plan


def test_demand_totals_per_slot_equal_the_profile(tmp_path):
    from iptm.traffic.demand import build_demand

    cfg = small_cfg("traffic.demand_duration_s=1500", "traffic.demand_slot_s=600",
                    "traffic.demand_profile=[0.5,1.0,1.5]")
    build_demand(cfg, tmp_path)
    root = ET.parse(tmp_path / "demand.rou.xml").getroot()
    got = Counter()
    for v in root.iter("vehicle"):
        vid, t = v.get("id"), float(v.get("depart"))
        origin = "ego" if vid.startswith(("thr", "ego_")) else vid.split("_")[0]
        got[(origin, min(int(t // 600), 2))] += 1
    vols = {"ego": cfg.ego_entry_vph, "opp": cfg.opposite_entry_vph}
    for k, inter in enumerate(cfg.intersections, start=1):
        for side, leg in (("L", inter.side_left), ("R", inter.side_right)):
            if leg is not None:
                vols[f"J{k}{side}"] = leg.vph
    # slots: 0-600 s (x0.5), 600-1200 s (x1), 1200-1500 s (x1.5, a 300 s slot)
    for origin, vph in vols.items():
        for slot, (f, dur) in enumerate(((0.5, 600), (1.0, 600), (1.5, 300))):
            assert got[(origin, slot)] == round(vph * f * dur / 3600), (origin, slot)


def test_demand_profile_too_short_is_an_error():
    from iptm.config import ConfigError
    with pytest.raises(ConfigError, match="demand_profile has 1 slots"):
        small_cfg("traffic.demand_duration_s=4000", "traffic.demand_profile=[1.0]")


def test_flow_conservation_and_entry_movements():
    cfg = small_cfg()
    fl = movement_flows(cfg)
    # westbound arrivals at signal 1 are the entry volume, split by its turning fractions
    t1 = cfg.intersections[0].ego_turns
    assert fl[0]["ego"]["left"] == pytest.approx(cfg.ego_entry_vph * t1.left)
    assert fl[0]["ego"]["through"] == pytest.approx(cfg.ego_entry_vph * t1.through)
    # westbound at signal 2 = through at 1 + the side legs' turns into westbound at 1
    i1 = cfg.intersections[0]
    into_wb = (i1.side_left.vph * i1.side_left.turns.left + i1.side_right.vph * i1.side_right.turns.right)
    assert sum(fl[1]["ego"].values()) == pytest.approx(cfg.ego_entry_vph * t1.through + into_wb)
    # everything that enters leaves: origin total = flows onto side legs + corridor exits
    total_in = cfg.ego_entry_vph + cfg.opposite_entry_vph + sum(
        leg.vph for i in cfg.intersections for leg in (i.side_left, i.side_right) if leg is not None)
    off_side = sum(fl[k]["ego"]["left"] + fl[k]["ego"]["right"] + fl[k]["opp"]["left"] + fl[k]["opp"]["right"]
                   + fl[k]["L"]["through"] + fl[k]["R"]["through"] for k in range(6))
    exits = (fl[5]["ego"]["through"] + fl[5]["L"]["left"] + fl[5]["R"]["right"]      # west end
             + fl[0]["opp"]["through"] + fl[0]["L"]["right"] + fl[0]["R"]["left"])   # east end
    assert off_side + exits == pytest.approx(total_in)


def test_split_greens_hand_values():
    # 88 s shared 0.2 : 0.4 : 0.2 -> 22, 44, 22; with a 30 s floor on a tiny phase
    assert _split_greens(88.0, [0.2, 0.4, 0.2], 10.0) == [22.0, 44.0, 22.0]
    assert _split_greens(88.0, [0.01, 0.4, 0.4], 20.0) == [20.0, 34.0, 34.0]
    # the floor of a phase can push another below it: 0.01 -> 28, then 60 s for 0.05 : 0.5
    assert _split_greens(88.0, [0.01, 0.05, 0.5], 28.0) == [28.0, 28.0, 32.0]
    with pytest.raises(ValueError, match="min_green_s=30.0 x 3 phases"):
        _split_greens(88.0, [0.2, 0.4, 0.2], 30.0)


def test_plan_phases_sum_to_cycle_and_protect_heavy_lefts():
    cfg = small_cfg()
    plan = signal_plan(cfg)
    fl = movement_flows(cfg, plan.design_factor)
    for k, p in enumerate(plan.intersections):
        tot = p.lead_s + p.main_green_s + sum(p.side_greens_s) + p.n_change * (cfg.yellow_s + cfg.all_red_s)
        assert tot == pytest.approx(cfg.cycle_s)
        assert p.main_green_s >= cfg.timing.min_green_s and min(p.side_greens_s) >= cfg.timing.min_green_s
        opp_left = fl[k]["opp"]["left"] / plan.design_factor
        if opp_left >= cfg.timing.protect_left_vph:
            assert p.lead in ("opposite_lead", "dual_lead"), p


def _through_link(net, tls_id, in_prefix, out_edge):
    for in_lane, out_lane, idx in net.getTLS(tls_id).getConnections():
        if in_lane.getEdge().getID().startswith(in_prefix) and out_lane.getEdge().getID() == out_edge:
            return idx
    raise AssertionError((tls_id, in_prefix, out_edge))


def test_two_way_progression_both_bandwidths_nonzero(tcfg, built):
    """Brute force on the SUMO programs: a vehicle leaving signal 1 (westbound) or signal 6
    (eastbound) at second tau, at the progression speed, sees green at every signal for a
    contiguous run of departure seconds in each direction."""
    import sumolib

    d, signals = built
    net = sumolib.net.readNet(str(d / "network" / "corridor.net.xml"), withPrograms=True)
    c = int(tcfg.cycle_s)
    pos = [i.pos_m for i in tcfg.intersections]
    v = tcfg.progression_speed_mps

    def state_fn(tls_id, idx):
        prog = net.getTLSSecure(tls_id).getPrograms()["0"]
        off = float(signals["intersections"][int(tls_id[1:]) - 1]["offset_s"])
        seq = []
        for ph in prog.getPhases():
            seq += [ph.state[idx]] * int(round(ph.duration))
        assert len(seq) == c
        return lambda t: seq[int(np.floor(t - off)) % c]

    bands = {}
    for name in ("ego", "opp"):
        fns, times = [], []
        for k in range(6):
            j = k + 1
            if name == "ego":
                idx = _through_link(net, f"J{j}", f"ego_{j - 1}", f"ego_{j}")
                dt = (pos[k] - pos[0]) / v
            else:
                idx = _through_link(net, f"J{j}", f"opp_{j}", f"opp_{j - 1}")
                dt = (pos[5] - pos[k]) / v
            fns.append(state_fn(f"J{j}", idx))
            times.append(dt)
        ok = [all(f(tau + 0.5 + dt) in "Gg" for f, dt in zip(fns, times)) for tau in range(c)]
        best = run = 0
        for x in ok + ok:
            run = run + 1 if x else 0
            best = max(best, min(run, c))
        bands[name] = best
    assert bands["ego"] > 0 and bands["opp"] > 0, bands
    # and the generator's own bandwidths agree within the 1 s sampling of this check
    assert abs(bands["ego"] - signals["bandwidth_ego_s"]) <= 2.0
    assert abs(bands["opp"] - signals["bandwidth_opposite_s"]) <= 2.0


def test_lane_flow_ratio_hand_values():
    """Lane by lane (HCM de facto turn lanes): the worst set of lanes over the flow that can use
    only it, right turns in through-car equivalents (E_R = 1.18), s = 1800 veh/h/lane."""
    from iptm.traffic.timing import lane_flow_ratio

    fl = {"left": 102.0, "through": 115.0, "right": 549.0}
    # right turns may use both lanes: (549 x 1.18 + 115) / 3600
    assert lane_flow_ratio(["r", "rs", "l"], fl, 1800.0, 1.18) == pytest.approx((549 * 1.18 + 115) / 3600)
    # right turns only in the shared lane 0: that lane alone is critical, 549 x 1.18 / 1800 (the
    # lane-group average (549 x 1.18 + 115) / 3600 hid it)
    assert lane_flow_ratio(["rs", "s", "l"], fl, 1800.0, 1.18) == pytest.approx(549 * 1.18 / 1800)
    # a through-heavy approach: the through vehicles spread over both lanes
    fl2 = {"left": 0.0, "through": 1000.0, "right": 60.0}
    assert lane_flow_ratio(["rs", "s"], fl2, 1800.0, 1.18) == pytest.approx((60 * 1.18 + 1000) / 3600)


def test_side_streets_are_timed_on_their_own_demand():
    """Issue 18: Green's side streets ran at v/c 1.9 (11 s of green each against the arterial's
    priority) and 2,640 of 24,588 vehicles were never inserted. With Webster's equal v/c for
    every phase, the worst side-street lane group of each intersection is no more saturated than
    its corridor lane groups, at the 4-5 PM flow of the paper config."""
    from iptm.config import load_config, validate_group
    from iptm.traffic.realism import lane_groups

    cfg = validate_group("traffic", load_config([])["traffic"])
    lg = lane_groups(cfg)
    for name, g in lg.groupby("signal"):
        side = g[g["app"].isin(["L", "R"])]["vc_4_5pm"].max()
        corridor = g[g["app"].isin(["ego", "opp"])]["vc_4_5pm"].max()
        assert side <= max(corridor, 0.9) + 0.05, (name, side, corridor)
    green = lg[lg["signal"] == "Green"]
    assert green[green["app"].isin(["L", "R"])]["vc_4_5pm"].max() < 1.05
