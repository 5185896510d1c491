"""Deterministic episodes and the start gate's measure (learn/rollout.py)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from planargait.learn.rollout import gait_gate_measures, thigh_at_60pct_deg, worst_pv3_percent, worst_waveform_rms_deg


def _report(left: dict | None, right: dict | None, pv3: tuple = (None, None)):
    return SimpleNamespace(legs={
        leg: SimpleNamespace(waveform_rms_deg=rms, pv=None if value is None else [80.0, 20.0 - value, value])
        for leg, rms, value in (("left", left, pv3[0]), ("right", right, pv3[1]))})


def test_the_worst_waveform_rms_is_the_largest_mean_over_reports():
    first = _report({"thigh": 10.0, "shank": 5.0, "foot": 8.0}, {"thigh": 9.0, "shank": 4.0, "foot": 30.0})
    second = _report({"thigh": 20.0, "shank": 5.0, "foot": 8.0}, {"thigh": 9.0, "shank": 4.0, "foot": 26.0})
    assert worst_waveform_rms_deg([first, second]) == pytest.approx(28.0)
    assert worst_waveform_rms_deg([first]) == pytest.approx(30.0)
    fell_early = _report(None, {"thigh": 1.0, "shank": 1.0, "foot": 1.0})
    assert worst_waveform_rms_deg([first, fell_early]) == pytest.approx(30.0 / 2 + 0.5)  # left out on the left
    assert worst_waveform_rms_deg([first, second, _report(None, None)]) == pytest.approx(28.0)
    assert worst_waveform_rms_deg([fell_early]) == math.inf
    assert worst_waveform_rms_deg([]) == math.inf


def test_the_worst_pv3_is_the_larger_leg_mean():
    reports = [_report(None, None, (2.0, 3.0)), _report(None, None, (4.0, 2.0)), _report(None, None, (None, 9.0))]
    assert worst_pv3_percent(reports) == pytest.approx(max(3.0, (3.0 + 2.0 + 9.0) / 3))
    assert worst_pv3_percent(reports[:2]) == pytest.approx(3.0)
    assert worst_pv3_percent([_report(None, None, (None, 1.0))]) == math.inf


def _thighs(left: float | None, right: float | None):
    def leg(value):
        return SimpleNamespace(waveform_deg=None if value is None else {"thigh": [0.0] * 60 + [value] + [0.0] * 40})
    return SimpleNamespace(legs={"left": leg(left), "right": leg(right)})


def test_the_thigh_at_60_percent_is_the_mean_over_legs_of_the_mean_over_reports():
    assert thigh_at_60pct_deg([_thighs(-10.0, 4.0), _thighs(-6.0, None)]) == pytest.approx((-8.0 + 4.0) / 2)
    assert thigh_at_60pct_deg([_thighs(None, 3.0)]) == pytest.approx(3.0)
    assert math.isnan(thigh_at_60pct_deg([_thighs(None, None)]))


def test_the_gate_measure_is_the_worst_of_what_the_evaluation_reports(tmp_path):
    import json

    from planargait.evaluate import evaluate_policy
    from planargait.learn import load_policy
    from planargait.learn.config import apply_overrides
    from planargait.learn.shipped import resolve_policy_source

    source = resolve_policy_source("humanlike-kinematic-ppo")
    policy = load_policy(source)
    config = apply_overrides(policy.config, ["env.max_episode_steps=300"])
    gate = gait_gate_measures(policy, config, seed=500, episodes=2)
    evaluate_policy(source, out=tmp_path / "e", episodes=2, seed=500, overrides=["env.max_episode_steps=300"])
    legs = json.loads((tmp_path / "e" / "gait.json").read_text())["legs"]
    worst = max(value for leg in legs.values() for value in leg["waveform_rms_deg"].values())
    assert math.isfinite(gate["waveform_rms_deg"]) and gate["waveform_rms_deg"] == pytest.approx(worst)
    assert gate["pv3_percent"] == pytest.approx(max(leg["pv"][2] for leg in legs.values()))
    assert gate["thigh_at_60pct_deg"] == pytest.approx(np.mean([leg["waveform_deg"]["thigh"][60] for leg in legs.values()]))
    assert gait_gate_measures(policy, config, seed=500, episodes=2) == gate
