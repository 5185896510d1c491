"""Sagittal-plane elevation angles of the thigh, shank and foot (SPEC 2.1).

Coordinates: x forward, y lateral, z up. The elevation angle of a segment from
its proximal point P to its distal point D is ``atan2(D_x - P_x, P_z - D_z)``: the
angle from the downward vertical, positive when D is ahead of P. A flat foot
(heel -> toe pointing forward) is +90 deg; a thigh hanging straight down is 0 deg.
"""

from __future__ import annotations

import numpy as np

POINT_NAMES = ("hip", "knee", "ankle", "heel", "toe")
SEGMENT_NAMES = ("thigh", "shank", "foot")
LEG_NAMES = ("left", "right")

# (proximal, distal) point indices of each segment, in SEGMENT_NAMES order.
_PROXIMAL = np.array([0, 1, 3])
_DISTAL = np.array([1, 2, 4])


def elevation_angles_deg(points_m: np.ndarray) -> np.ndarray:
    """Elevation angles in degrees from segment end points.

    Args:
        points_m: array ``(..., 5, 3)`` of hip, knee, ankle, heel, toe positions
            (x forward, y lateral, z up), for example ``(T, 2, 5, 3)`` for T time
            steps and two legs. Units cancel; metres by convention.

    Returns:
        Array ``(..., 3)`` of thigh, shank and foot elevation angles in degrees,
        in ``(-180, 180]``. NaN where an end point is NaN.
    """
    points = np.asarray(points_m, dtype=float)
    if points.ndim < 2 or points.shape[-2:] != (5, 3):
        raise ValueError(f"points must have shape (..., 5, 3), got {points.shape}")
    proximal = points[..., _PROXIMAL, :]
    distal = points[..., _DISTAL, :]
    forward = distal[..., 0] - proximal[..., 0]
    down = proximal[..., 2] - distal[..., 2]
    return np.degrees(np.arctan2(forward, down))


def segment_angle_deg(proximal: np.ndarray, distal: np.ndarray) -> np.ndarray:
    """Elevation angle in degrees of segments given by ``(..., 3)`` end points."""
    p = np.asarray(proximal, dtype=float)
    d = np.asarray(distal, dtype=float)
    return np.degrees(np.arctan2(d[..., 0] - p[..., 0], p[..., 2] - d[..., 2]))
