import numpy as np
import pytest

from planargait.errors import InputError
from planargait.gait.accumulator import PlanarAccumulator
from planargait.gait.plane import DEG2_TO_RAD2, fit_plane, planar_reward
from planargait.gait.synthetic import planar_angles_deg


def _fill(acc, left, right):
    for a, b in zip(left, right):
        acc.append(np.stack([a, b]))


def test_pays_the_paper_reward_and_clears_only_that_leg():
    rng = np.random.default_rng(0)
    left = planar_angles_deg(np.linspace(0, 2 * np.pi, 60), off_plane_deg=10.0, rng=rng)
    right = planar_angles_deg(np.linspace(1, 7, 60))
    acc = PlanarAccumulator(unit="deg", k_planar=3.0)
    _fill(acc, left, right)
    eps = fit_plane(left).eps
    score = acc.close_cycle(0)
    assert score.n == 60
    assert score.eps == pytest.approx(eps)
    assert score.reward == pytest.approx(planar_reward(eps, 3.0))
    assert acc.count(0) == 0 and acc.count(1) == 60
    np.testing.assert_allclose(acc.samples(1), right)


def test_radians_scale_eps():
    rng = np.random.default_rng(1)
    left = planar_angles_deg(np.linspace(0, 2 * np.pi, 60), off_plane_deg=6.0, rng=rng)
    acc = PlanarAccumulator(unit="rad")
    _fill(acc, left, left)
    score = acc.close_cycle(0)
    assert score.eps == pytest.approx(fit_plane(left).eps * DEG2_TO_RAD2)
    assert score.reward == pytest.approx(planar_reward(score.eps))


def test_short_buffers_pay_nothing_but_are_cleared():
    acc = PlanarAccumulator(min_samples=10)
    _fill(acc, planar_angles_deg(np.arange(9.0)), planar_angles_deg(np.arange(9.0)))
    score = acc.close_cycle(1)
    assert score.reward == 0.0 and score.n == 9 and acc.count(1) == 0


def test_keep_last_carries_samples_into_the_next_cycle():
    angles = planar_angles_deg(np.linspace(0, 6, 40))
    acc = PlanarAccumulator()
    _fill(acc, angles, angles)
    score = acc.close_cycle(0, keep_last=2)
    assert score.n == 38
    np.testing.assert_allclose(acc.samples(0), angles[-2:])


def test_buffers_grow_past_their_capacity():
    angles = planar_angles_deg(np.linspace(0, 30, 500))
    acc = PlanarAccumulator(capacity=16)
    _fill(acc, angles, angles)
    np.testing.assert_allclose(acc.samples(0), angles)


def test_pv3_measure():
    rng = np.random.default_rng(2)
    angles = planar_angles_deg(np.linspace(0, 2 * np.pi, 100), off_plane_deg=3.0, rng=rng)
    acc = PlanarAccumulator(measure="pv3", k_planar=3.0)
    _fill(acc, angles, angles)
    score = acc.close_cycle(0)
    assert 0 < score.pv3 < 5
    assert score.reward == pytest.approx(3.0 * (1 - score.pv3 / 100))


def test_standing_still_pays_nothing_in_pv3_mode():
    acc = PlanarAccumulator(measure="pv3")
    _fill(acc, np.tile([0, 0, 90.0], (20, 1)), np.tile([0, 0, 90.0], (20, 1)))
    assert acc.close_cycle(0).reward == 0.0


def test_reset_and_bad_options():
    acc = PlanarAccumulator()
    acc.append(np.zeros((2, 3)))
    acc.reset()
    assert len(acc) == 0
    with pytest.raises(InputError, match="valid: eps, pv3"):
        PlanarAccumulator(measure="area")
    with pytest.raises(InputError, match="valid: rad, deg"):
        PlanarAccumulator(unit="turns")


def test_legs_closed_at_different_times_keep_their_own_samples_across_compaction():
    rng = np.random.default_rng(9)
    acc = PlanarAccumulator(capacity=16)
    history = []
    for step in range(300):
        angles = rng.normal(size=(2, 3))
        acc.append(angles)
        history.append(angles)
        if step % 23 == 5:
            acc.close_cycle(0)
            left_start = step + 1
        if step % 37 == 11:
            acc.close_cycle(1, keep_last=2)
            right_start = step - 1
    history = np.array(history)
    np.testing.assert_allclose(acc.samples(0), history[left_start:, 0])
    np.testing.assert_allclose(acc.samples(1), history[right_start:, 1])
