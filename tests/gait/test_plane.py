import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planargait.errors import DegenerateDataError, InputError
from planargait.gait.plane import DEG2_TO_RAD2, eps_in_unit, fit_plane, planar_reward
from planargait.gait.synthetic import PLANE_A, PLANE_B, PLANE_C, planar_angles_deg


def test_exact_plane_is_recovered_with_zero_eps():
    angles = planar_angles_deg(np.linspace(0, 2 * np.pi, 80))
    fit = fit_plane(angles)
    assert (fit.a, fit.b, fit.c) == pytest.approx((PLANE_A, PLANE_B, PLANE_C))
    assert fit.eps == pytest.approx(0.0, abs=1e-18)
    assert fit.n == 80


def test_known_off_plane_noise_gives_its_variance():
    rng = np.random.default_rng(0)
    angles = planar_angles_deg(np.linspace(0, 40 * np.pi, 20000), off_plane_deg=2.0, rng=rng)
    # 3 fitted parameters absorb a tiny part of the noise: eps ~ sigma^2 (n - 3) / n.
    assert fit_plane(angles).eps == pytest.approx(4.0, rel=0.03)


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 60))
def test_lu_solution_equals_lstsq(seed, n):
    rng = np.random.default_rng(seed)
    angles = rng.normal(0, 30, size=(n, 3))
    fit = fit_plane(angles)
    design = np.column_stack([angles[:, 0], angles[:, 1], np.ones(n)])
    coef, *_ = np.linalg.lstsq(design, angles[:, 2], rcond=None)
    np.testing.assert_allclose([fit.a, fit.b, fit.c], coef, rtol=1e-6, atol=1e-8)
    residual = angles[:, 2] - design @ coef
    assert fit.eps == pytest.approx(residual @ residual / n, rel=1e-6, abs=1e-12)


def test_singular_normal_equations_fall_back_to_least_squares():
    # Thigh and shank collinear: the 3x3 system is singular, eps is still the residual.
    thigh = np.linspace(-20, 20, 30)
    angles = np.column_stack([thigh, 2 * thigh, 90 + 0.5 * thigh])
    assert fit_plane(angles).eps == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("eps, expected", [(0.0, 3.0), (0.5, 2.25), (1.0, 1.5), (4.0, 0.375)])
def test_planar_reward_known_values(eps, expected):
    assert planar_reward(eps, 3.0) == pytest.approx(expected)


@pytest.mark.parametrize("eps_deg2, unit, expected", [
    (0.0, "deg", 3.0), (0.5, "deg", 2.25), (1.0, "deg", 1.5), (4.0, "deg", 0.375),
    (0.5 / DEG2_TO_RAD2, "rad", 2.25), (1.0 / DEG2_TO_RAD2, "rad", 1.5), (4.0 / DEG2_TO_RAD2, "rad", 0.375),
])
def test_planar_reward_in_both_units(eps_deg2, unit, expected):
    assert planar_reward(eps_in_unit(eps_deg2, unit)) == pytest.approx(expected)


def test_planar_reward_is_continuous_and_decreasing():
    eps = np.linspace(0, 10, 2001)
    reward = planar_reward(eps)
    assert np.all(np.diff(reward) <= 1e-12)
    assert planar_reward(1 - 1e-9) == pytest.approx(planar_reward(1.0))


def test_human_cycle_in_radians_pays_nearly_the_maximum():
    # SPEC 1.3: a human cycle (about 35-42 deg^2) in radians is close to k_planar.
    assert planar_reward(eps_in_unit(38.0, "rad")) > 2.98
    assert planar_reward(eps_in_unit(38.0, "deg")) < 0.05


def test_bad_inputs():
    with pytest.raises(DegenerateDataError, match="at least 3"):
        fit_plane(np.zeros((2, 3)))
    with pytest.raises(DegenerateDataError, match="NaN"):
        fit_plane(np.array([[0, 0, 0], [1, np.nan, 0], [2, 1, 1.0]]))
    with pytest.raises(ValueError):
        planar_reward(-1.0)
    with pytest.raises(InputError, match="valid: rad, deg"):
        eps_in_unit(1.0, "grad")
