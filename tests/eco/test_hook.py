"""The eco hook's decisions on a stand-in of SUMO's API: overtaking only into lanes that continue
the route, replanning when the leader leaves its forecast in either direction (issue 18)."""
from types import SimpleNamespace

import numpy as np

from iptm.config import load_config, validate_group
from iptm.eco.planner import LeadForecast
from iptm.eco.sumo_hook import EcoDrivingHook, desired_speed_estimate, idm_desired_speed

ECO = validate_group("eco", load_config([])["eco"])


class FakeVehicle:
    """What _maybe_overtake asks of libsumo's vehicle domain, for a vehicle in lane 1 of
    Barton's upstream edge: lane 0 leads only into the right-turn lane (SUMO's best lanes: offset
    +1, the route continues from lane 1 only), lane 2 does not exist."""

    def __init__(self, lane: int, best):
        self.lane, self.best, self.requests = lane, best, []

    def getLaneIndex(self, vid):
        return self.lane

    def getBestLanes(self, vid):
        return self.best

    def getLeftLeaders(self, vid):
        return []

    def getRightLeaders(self, vid):
        return []

    def getSpeed(self, vid):
        return 17.0

    def changeLane(self, vid, lane, duration):
        self.requests.append(lane)


def hook_with(vehicle):
    h = EcoDrivingHook(ECO)
    sim = SimpleNamespace(vehicle=vehicle, edge=SimpleNamespace(getLaneNumber=lambda e: 2))
    return h, sim


def test_overtaking_goes_only_to_a_lane_that_continues_the_route():
    slow = LeadForecast.constant_speed(20.0, 10.0)          # a leader 7 m/s below the allowed speed
    # (laneID, length, occupation, offset, allowsContinuation, nextLanes)
    best = [("ego_5_0", 90.0, 0.0, 1, True, ()), ("ego_5_1", 900.0, 0.0, 0, True, ())]
    v = FakeVehicle(1, best)
    h, sim = hook_with(v)
    h._maybe_overtake(sim, "e", slow, 17.0, "ego_5", 100.0)
    assert v.requests == []                  # the old rule asked for lane 0 (right, into the right-turners)
    # on an edge where both lanes continue, from lane 0 the request goes to lane 1
    best2 = [("ego_1_0", 800.0, 0.0, 0, True, ()), ("ego_1_1", 800.0, 0.0, 0, True, ())]
    v2 = FakeVehicle(0, best2)
    h2, sim2 = hook_with(v2)
    h2._maybe_overtake(sim2, "e", slow, 17.0, "ego_1", 100.0)
    assert v2.requests == [1]
    # a leader that is only a little slower, or standing in a queue, is no reason to change lanes
    v3 = FakeVehicle(0, best2)
    h3, sim3 = hook_with(v3)
    h3._maybe_overtake(sim3, "e", LeadForecast.constant_speed(20.0, 16.0), 17.0, "ego_1", 100.0)
    h3._maybe_overtake(sim3, "e", LeadForecast.constant_speed(20.0, 0.0), 17.0, "ego_1", 200.0)
    assert v3.requests == []


def test_plan_is_replanned_when_the_leader_outruns_its_forecast():
    """Issue 18: a kept plan was re-solved only when the leader fell behind its forecast (the
    gap check), never when it drove away faster (72 % of ticks kept a plan, for up to 10 s)."""
    h = EcoDrivingHook(ECO)
    old = LeadForecast.constant_speed(50.0, 10.0)
    # 2 s later, the same leader as forecast: consistent
    same = LeadForecast.constant_speed(70.0, 10.0)
    assert h._lead_consistent(old, same, 102.0, 100.0)
    # it drove off 3 m/s faster than forecast: 6 m ahead of the forecast now and pulling away
    faster = LeadForecast.constant_speed(76.0, 13.0)
    assert not h._lead_consistent(old, faster, 102.0, 100.0)
    slower = LeadForecast.constant_speed(64.0, 7.0)
    assert not h._lead_consistent(old, slower, 102.0, 100.0)
    # a leader appearing or leaving is a change too
    assert not h._lead_consistent(None, same, 102.0, 100.0) and h._lead_consistent(None, None, 1.0, 0.0)


def test_desired_speed_from_idm_free_road_inversion():
    # a = a_max (1 - (v / v0)^4) at v = 15, v0 = 18: inverting gives 18 back
    a = 2.6 * (1 - (15.0 / 18.0) ** 4)
    assert abs(float(idm_desired_speed(np.array([15.0]), np.array([a]), 2.6, 4.0)[0]) - 18.0) < 1e-9
    # cruising (a = 0): the desired speed is the speed itself; no evidence: the speed-factor mean x limit
    assert float(idm_desired_speed(np.array([16.2]), np.array([0.0]), 2.6, 4.0)[0]) == 16.2
    assert desired_speed_estimate(None, 17.88, 1.0) == 17.88
