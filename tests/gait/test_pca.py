import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from planargait.errors import DegenerateDataError
from planargait.gait.pca import pca
from planargait.gait.synthetic import PLANE_A, PLANE_B, planar_angles_deg

finite = st.floats(-90, 90, allow_nan=False, allow_infinity=False)


def test_exact_plane_has_pv3_zero_and_the_plane_normal():
    result = pca(planar_angles_deg(np.linspace(0, 2 * np.pi, 200, endpoint=False)))
    assert result.pv[2] < 1e-6
    normal = np.array([-PLANE_A, -PLANE_B, 1.0])
    np.testing.assert_allclose(result.u3, normal / np.linalg.norm(normal), atol=1e-6)
    assert result.u3[2] > 0
    assert result.u3t == pytest.approx(result.u3[0])


def test_known_variances_along_axes():
    rng = np.random.default_rng(3)
    data = rng.normal(size=(200_000, 3)) * np.array([4.0, 2.0, 1.0])
    result = pca(data)
    np.testing.assert_allclose(result.pv, np.array([16, 4, 1]) / 21 * 100, rtol=0.02)
    assert abs(result.u3[2]) == pytest.approx(1.0, abs=1e-2)


def test_off_plane_noise_raises_pv3():
    rng = np.random.default_rng(0)
    phase = np.linspace(0, 20 * np.pi, 5000)
    clean = pca(planar_angles_deg(phase)).pv[2]
    noisy = pca(planar_angles_deg(phase, off_plane_deg=3.0, rng=rng)).pv[2]
    assert clean < 1e-6 < 0.3 < noisy


def test_nan_rows_are_dropped():
    data = planar_angles_deg(np.linspace(0, 2 * np.pi, 100))
    with_gaps = data.copy()
    with_gaps[::7, 1] = np.nan
    result = pca(with_gaps)
    assert result.n == 100 - len(range(0, 100, 7))
    assert result.pv[2] < 1e-6


def test_degenerate_inputs():
    with pytest.raises(DegenerateDataError, match="zero variance"):
        pca(np.tile([1.0, 2.0, 3.0], (50, 1)))
    with pytest.raises(DegenerateDataError, match="at least 3"):
        pca(np.full((10, 3), np.nan))


@settings(max_examples=60, deadline=None)
@given(arrays(float, (30, 3), elements=finite), st.tuples(finite, finite, finite))
def test_pv_sums_to_100_and_constants_do_not_matter(data, offset):
    try:
        base = pca(data)
    except DegenerateDataError:
        return
    assert base.pv.sum() == pytest.approx(100.0)
    assert np.all(base.pv >= 0) and np.all(np.diff(base.pv) <= 1e-9)
    shifted = pca(data + np.array(offset))
    np.testing.assert_allclose(shifted.pv, base.pv, atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 199))
def test_time_shift_of_a_periodic_signal_changes_nothing(shift):
    phase = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    rng = np.random.default_rng(7)
    data = planar_angles_deg(phase, off_plane_deg=1.0, rng=rng)
    np.testing.assert_allclose(pca(np.roll(data, shift, axis=0)).pv, pca(data).pv, atol=1e-9)
