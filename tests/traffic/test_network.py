"""The built corridor: six signals with the configured cycle, splits and offsets, the red onset
that SUMO actually shows, stop-line positions, and the seeded demand."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import small_cfg
from iptm.traffic.timing import signal_plan


def test_six_signals_cycle_offsets(tcfg, built):
    import sumolib

    d, signals = built
    net = sumolib.net.readNet(str(d / "network" / "corridor.net.xml"), withPrograms=True)
    tls = {t.getID(): t for t in net.getTrafficLights()}
    assert sorted(tls) == [f"J{k}" for k in range(1, 7)]
    assert [s["name"] for s in signals["intersections"]] == ["Green", "Huron Pkwy", "Nixon",
                                                              "Traverwood", "Murfin", "Barton"]
    for k, s in enumerate(signals["intersections"]):
        prog = tls[s["tls_id"]].getPrograms()["0"]
        durs = [p.duration for p in prog.getPhases()]
        assert sum(durs) == pytest.approx(tcfg.cycle_s) == pytest.approx(100.0)
        p = signal_plan(tcfg).intersections[k]
        lead = p.lead_s if p.lead != "none" else 0.0
        assert durs[1 if lead > 0 else 0] == p.main_green_s == s["main_green_s"]
        assert (durs[0] == lead) if lead > 0 else True
        # the ego through green: main green, plus its own lead
        assert s["green_s"] == p.main_green_s + (lead if p.lead == "ego_lead" else 0.0)
        assert float(prog.getOffset() if hasattr(prog, "getOffset") else prog._offset) == pytest.approx(s["offset_s"]) == pytest.approx(p.offset_s)
        ego_start = 0.0 if p.lead in ("none", "ego_lead") else lead
        assert s["ego_green_start_s"] == pytest.approx((s["offset_s"] + ego_start) % 100.0)
        assert s["red_s"] == pytest.approx(100.0 - s["green_s"] - s["yellow_s"])
        # stop line just upstream of the junction centre
        assert tcfg.intersections[k].pos_m - 20 < s["pos_m"] < tcfg.intersections[k].pos_m
    assert signals["route_length_m"] == pytest.approx(tcfg.corridor_length_m, abs=5.0)


def test_sumo_turns_ego_direction_red_at_red_onset(built):
    """Run SUMO on the network alone and read the ego through signal: the yellow -> red switch
    happens at red_onset_s + m cycle (checks SUMO's offset convention too)."""
    import libsumo as sim

    d, signals = built
    if sim.isLoaded():
        sim.close()
    sim.start(["sumo", "-n", str(d / "network" / "corridor.net.xml"), "--no-step-log", "true",
               "--end", "400"])
    try:
        links = {}
        for s in signals["intersections"]:
            tid = s["tls_id"]
            k = s["index"]
            nxt = f"ego_{k}"
            for i, group in enumerate(sim.trafficlight.getControlledLinks(tid)):
                if any(lk[1].startswith(nxt + "_") and lk[0].startswith(f"ego_{k - 1}") for lk in group):
                    links[tid] = i
                    break
        assert len(links) == 6
        prev = {t: sim.trafficlight.getRedYellowGreenState(t)[i] for t, i in links.items()}
        onsets = {t: [] for t in links}
        for _ in range(300):
            sim.simulationStep()
            now = sim.simulation.getTime()
            for t, i in links.items():
                st = sim.trafficlight.getRedYellowGreenState(t)[i]
                if prev[t] == "y" and st == "r":
                    # SUMO switches signals at the start of a step: the state read after the
                    # step that ends at `now` is the one in force during [now - 1 s, now)
                    onsets[t].append(now - 1.0)
                prev[t] = st
    finally:
        sim.close()
    for s in signals["intersections"]:
        got = onsets[s["tls_id"]]
        assert len(got) >= 2
        for x in got:
            assert x % 100.0 == pytest.approx(s["red_onset_s"] % 100.0)


def test_demand_routes_and_eco(tcfg, built):
    from iptm.traffic.demand import origins, through_probability

    d, _ = built
    for name, vph, paths in origins(tcfg):
        assert sum(p.prob for p in paths) == pytest.approx(1.0), name
    p = through_probability(tcfg)
    assert p == pytest.approx(math.prod(i.ego_turns.through for i in tcfg.intersections))
    root = ET.parse(d / "network" / "demand.rou.xml").getroot()
    vehicles = root.findall("vehicle")
    thr = [v for v in vehicles if v.get("id").startswith("thr")]
    import json
    info = json.loads((d / "network" / "demand.json").read_text())
    assert info["n_through"] == len(thr)
    assert len(info["eco_ids"]) == tcfg.n_eco
    assert set(info["eco_ids"]) <= {v.get("id") for v in thr}
    assert {v.get("id") for v in thr if v.find("param") is not None} == set(info["eco_ids"])
    # through vehicles drive the whole ego route
    route = " ".join(signals_route for signals_route in [" ".join(
        f"ego_{k}" + (f" ego_{k}_bay" if k < 6 else "") for k in range(7))])
    assert all(v.find("route").get("edges") == route for v in thr)
    departs = np.array([float(v.get("depart")) for v in vehicles])
    assert np.all(np.diff(departs) >= 0) and departs.max() < tcfg.demand_duration_s
    # through vehicles: binomial share of the fixed entry count, within 4 sigma of its mean
    n_entry = round(tcfg.ego_entry_vph * tcfg.demand_profile[0] * tcfg.demand_duration_s / 3600)
    mean = p * n_entry
    assert abs(len(thr) - mean) < 4 * math.sqrt(mean * (1 - p))


def test_demand_seeded(tmp_path):
    from iptm.traffic.demand import build_demand

    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    for p in (a, b, c):
        p.mkdir()
    cfg0 = small_cfg("traffic.demand_duration_s=300")
    cfg1 = small_cfg("traffic.demand_duration_s=300", "seed=1")
    build_demand(cfg0, a)
    build_demand(cfg0, b)
    build_demand(cfg1, c)
    assert (a / "demand.rou.xml").read_bytes() == (b / "demand.rou.xml").read_bytes()
    assert (a / "demand.rou.xml").read_bytes() != (c / "demand.rou.xml").read_bytes()


def test_network_lanes_are_the_lane_use_the_timing_assumes(tcfg, built):
    """Every signal approach is built with exactly the lane use the timing rates
    (iptm.traffic.movements.lane_use): the movements of each stop-line lane in the network."""
    import sumolib

    from iptm.traffic.movements import APPROACHES, lane_use
    from iptm.traffic.network import approach_in_edge

    d, _ = built
    net = sumolib.net.readNet(str(d / "network" / "corridor.net.xml"))
    for k, inter in enumerate(tcfg.intersections):
        for app in APPROACHES:
            if app in ("L", "R") and (inter.side_left if app == "L" else inter.side_right) is None:
                continue
            edge = net.getEdge(approach_in_edge(tcfg, k, app))
            built_use = ["".join(sorted({c.getDirection().lower() for c in ln.getOutgoing()} & set("lsr")))
                         for ln in edge.getLanes()]
            assert built_use == ["".join(sorted(u)) for u in lane_use(tcfg, k, app)], (inter.name, app)
