"""The gait clock's phase locking (planargait.sim.gait_clock): known answers, and in the env."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from planargait.sim.gait_clock import phase_after_touchdowns, wrapped


def _touchdown(leg, delay_steps=0):
    return SimpleNamespace(leg=leg, kind="touchdown", delay_steps=delay_steps)


@pytest.mark.parametrize("phase, events, coupling, expected", [
    (0.85, [_touchdown(0)], 1.0, 0.0),      # the left foot 0.15 of a cycle early: a full reset puts it on time
    (0.85, [_touchdown(0)], 0.5, 0.925),    # half of it
    (0.10, [_touchdown(0)], 1.0, 0.0),      # 0.10 late
    (0.60, [_touchdown(1)], 1.0, 0.5),      # the right leg is due at left phase 0.5
    (0.85, [_touchdown(0)], 0.0, 0.85),     # a fixed clock
    (0.12, [_touchdown(0, delay_steps=2)], 1.0, 0.10),  # confirmed 2 steps (0.05 cycle each) after it was due at 0.02
])
def test_a_touchdown_moves_the_clock_by_the_coupling_times_its_error(phase, events, coupling, expected):
    moved = phase_after_touchdowns(phase, events, cycles_per_step=0.05, coupling=coupling)
    assert abs(wrapped(moved - expected)) < 1e-12


def test_wrapped_folds_into_half_a_cycle_either_side():
    assert [round(wrapped(p), 12) for p in (0.0, 0.25, 0.5, 0.75, 1.0, -0.3)] == [0.0, 0.25, -0.5, -0.25, 0.0, -0.3]


def test_a_coupled_clock_moves_only_at_touchdowns_and_puts_a_reset_touchdown_on_its_schedule(make_walker):
    def run(coupling):
        env = make_walker(reward="humanlike", gait_clock_spm=110.0, clock_coupling=coupling)
        obs, _ = env.reset(seed=5)
        phase, rng = env._clock_phase, np.random.default_rng(0)
        drift, after_touchdown = [], []
        for _ in range(300):
            obs, _, terminated, truncated, info = env.step(rng.uniform(-1, 1, 6))
            touchdowns = [e for e in info["events"] if e.kind == "touchdown"]
            if not touchdowns:
                drift.append(abs(wrapped(env._clock_phase - phase - env.clock_cycles_per_step)))
            elif len(touchdowns) == 1:  # where that touchdown now sits on its leg's cycle
                e = touchdowns[0]
                after_touchdown.append(abs(wrapped(env._clock_phase - 0.5 * e.leg - e.delay_steps * env.clock_cycles_per_step)))
            phase = env._clock_phase
            assert math.isclose(obs[22], math.sin(2 * math.pi * phase), abs_tol=1e-6)  # the observation shows it
            if terminated or truncated:
                obs, _ = env.reset(seed=6)
                phase = env._clock_phase
        return max(drift), after_touchdown

    for coupling in (0.0, 1.0):
        drift, after_touchdown = run(coupling)
        assert drift < 1e-9  # between touchdowns the clock turns at its rate
        assert len(after_touchdown) >= 5
    assert max(run(1.0)[1]) < 1e-9  # reset by it: each touchdown is on time
    assert max(run(0.0)[1]) > 0.1  # a fixed clock leaves them where they fall
