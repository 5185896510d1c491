import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planargait.gait.angles import elevation_angles_deg, segment_angle_deg
from planargait.gait.synthetic import points_from_angles


def _leg(hip, knee, ankle, heel, toe):
    return np.array([hip, knee, ankle, heel, toe], dtype=float)


def test_standing_leg_is_zero_and_flat_foot_is_90():
    points = _leg([0, 0, 1.0], [0, 0, 0.55], [0, 0, 0.1], [0, 0, 0.1], [0.2, 0, 0.1])
    assert elevation_angles_deg(points) == pytest.approx([0.0, 0.0, 90.0])


@pytest.mark.parametrize(
    "dx, dz, expected",
    [
        (1.0, -1.0, 45.0),  # distal forward-down: positive
        (-1.0, -1.0, -45.0),  # distal backward-down: negative
        (1.0, 1.0, 135.0),  # distal forward-up (toes up beyond horizontal)
        (-1.0, 1.0, -135.0),  # distal backward-up
        (0.0, 1.0, 180.0),  # straight up
        (1.0, 0.0, 90.0),
        (-1.0, 0.0, -90.0),
    ],
)
def test_every_quadrant(dx, dz, expected):
    proximal = np.array([0.3, 0.1, 0.5])
    distal = proximal + np.array([dx, 0.4, dz])
    assert segment_angle_deg(proximal, distal) == pytest.approx(expected)


def test_toes_up_foot_is_above_90_and_toes_down_below():
    heel = np.array([0, 0, 0.1])
    assert segment_angle_deg(heel, heel + [0.19, 0, 0.06]) > 90
    assert segment_angle_deg(heel, heel + [0.19, 0, -0.06]) < 90


def test_vectorised_shape_and_lateral_axis_ignored(rng):
    points = rng.normal(size=(7, 2, 5, 3))
    angles = elevation_angles_deg(points)
    assert angles.shape == (7, 2, 3)
    shifted = points.copy()
    shifted[..., 1] += 5.0
    np.testing.assert_allclose(elevation_angles_deg(shifted), angles)
    assert angles[3, 1, 2] == pytest.approx(segment_angle_deg(points[3, 1, 3], points[3, 1, 4]))


def test_wrong_shape_is_rejected():
    with pytest.raises(ValueError, match=r"\(\.\.\., 5, 3\)"):
        elevation_angles_deg(np.zeros((10, 4, 3)))


@given(st.lists(st.floats(-170, 170), min_size=3, max_size=3))
def test_forward_kinematics_round_trip(angles):
    points = points_from_angles(np.array(angles), np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(elevation_angles_deg(points), angles, atol=1e-9)
