"""Gait events from foot contact in the simulator (SPEC 2.2)."""

from __future__ import annotations

import numpy as np
import pytest

from planargait.gait.events import detect_contact_events
from planargait.sim import robot


def _first_touchdowns(env, steps: int = 30, **pose):
    env.reset(options={"qpos": robot.pose_qpos(**pose)})
    touchdowns = {}
    for _ in range(steps):
        _, _, _, _, info = env.step(np.zeros(6))
        for event in info["events"]:
            if event.kind == "touchdown":
                touchdowns.setdefault(event.leg, event)
        if len(touchdowns) == 2:
            break
    return touchdowns


@pytest.mark.parametrize(
    "ankle_deg, strike", [(20.0, "heel"), (0.0, "flat"), (-30.0, "toe")], ids=["toes-up", "flat", "toes-down"]
)
@pytest.mark.parametrize("clearance_m", [0.01, 0.05])
def test_dropped_foot_lands_as(make_walker, ankle_deg, strike, clearance_m):
    touchdowns = _first_touchdowns(make_walker(), ankle_deg=ankle_deg, clearance_m=clearance_m)
    assert sorted(touchdowns) == [0, 1]
    for event in touchdowns.values():
        assert event.strike == strike
        assert event.heel_strike == (strike == "heel")


def test_one_leg_toes_up_the_other_toes_down(make_walker):
    touchdowns = _first_touchdowns(make_walker(), ankle_deg=(20.0, -30.0), clearance_m=0.02)
    assert touchdowns[0].strike == "heel" and touchdowns[1].strike == "toe"


def test_contact_locations_are_on_the_foot(make_walker):
    env = make_walker()
    env.reset(options={"qpos": robot.pose_qpos(ankle_deg=20.0, clearance_m=0.01)})
    seen = False
    for _ in range(10):
        _, _, _, _, info = env.step(np.zeros(6))
        contact, lo, hi = info["contact"], info["contact_s_min"], info["contact_s_max"]
        assert np.all(lo[~contact] == -1.0) and np.all(hi[~contact] == -1.0)
        assert np.all((0 <= lo[contact]) & (lo[contact] <= hi[contact]) & (hi[contact] <= 1))
        seen |= contact.any()
    assert seen


def test_streaming_events_equal_the_offline_detector(make_walker):
    """Events in info, dated back by their delay, are those of the gait core's offline function."""
    env = make_walker(min_hold_steps=3)
    env.reset(seed=4)
    rng = np.random.default_rng(3)
    contact, lo, hi = [], [], []
    streamed = set()
    _, info = env.reset(seed=4)
    def add(info):
        contact.append(info["contact"])
        lo.append(np.where(info["contact"], info["contact_s_min"], np.nan))
        hi.append(np.where(info["contact"], info["contact_s_max"], np.nan))

    add(info)
    for step in range(1, 200):
        _, _, terminated, _, info = env.step(0.3 * rng.uniform(-1, 1, 6))
        add(info)
        for event in info["events"]:
            streamed.add((step - event.delay_steps, event.leg, event.kind, event.strike))
        if terminated:
            break
    offline = detect_contact_events(np.array(contact), np.array(lo), np.array(hi), 3)
    expected = set()
    for name, kind in (("touchdown", "touchdown"), ("liftoff", "liftoff")):
        for step, leg in zip(*np.nonzero(getattr(offline, name))):
            expected.add((int(step), int(leg), kind))
    assert {(s, l, k) for s, l, k, _ in streamed} == expected
    assert len(expected) > 0
    heel = {(int(s), int(l)) for s, l in zip(*np.nonzero(offline.heel_strike))}
    assert {(s, l) for s, l, k, strike in streamed if k == "touchdown" and strike == "heel"} == heel
