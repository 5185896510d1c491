"""Synthetic gait data with known answers, for tests, benchmarks and examples.

:func:`synthetic_trajectory` builds a SPEC 4 trajectory of a two-legged gait
whose elevation angles lie exactly on a known plane (plus optional Gaussian
off-plane noise on the foot angle), with segment end points obtained by forward
kinematics from those angles, and foot contact whose location along the foot
gives the chosen kind of landing.
"""

from __future__ import annotations

import numpy as np

from planargait.gait.angles import elevation_angles_deg

THIGH_M, SHANK_M, FOOT_M = 0.45, 0.5, 0.2
# Foot angle = PLANE_A * thigh + PLANE_B * shank + PLANE_C (degrees).
PLANE_A, PLANE_B, PLANE_C = 0.6, -0.8, 95.0

_STRIKE_SPAN = {"heel": (0.0, 0.2), "flat": (0.0, 1.0), "toe": (0.8, 1.0), "mid": (0.4, 0.6)}


def planar_angles_deg(phase_rad: np.ndarray, off_plane_deg: float = 0.0, rng: np.random.Generator | None = None) -> np.ndarray:
    """(N, 3) thigh, shank, foot angles on the plane ``foot = A thigh + B shank + C``."""
    # Phase 0 = heel strike: thigh forward, swinging back through stance; the
    # shank reaches its most backward angle at about 70 % of the cycle.
    thigh = 20.0 * np.cos(phase_rad) + 3.0 * np.sin(2 * phase_rad)
    shank = -15.0 + 33.0 * np.cos(phase_rad - 1.2) + 5.0 * np.cos(2 * phase_rad)
    foot = PLANE_A * thigh + PLANE_B * shank + PLANE_C
    if off_plane_deg:
        rng = rng or np.random.default_rng(0)
        foot = foot + rng.normal(0.0, off_plane_deg, size=foot.shape)
    return np.stack([thigh, shank, foot], axis=-1)


def points_from_angles(angles_deg: np.ndarray, hip_xyz_m: np.ndarray) -> np.ndarray:
    """Hip, knee, ankle, heel, toe ``(..., 5, 3)`` from elevation angles and the hip position.

    The heel is at the ankle (as on the walker, whose foot capsule starts there).
    """
    rad = np.radians(angles_deg)
    down = np.stack([np.sin(rad), np.zeros_like(rad), -np.cos(rad)], axis=-1)  # (..., 3 segs, 3)
    hip = np.broadcast_to(np.asarray(hip_xyz_m, float), down[..., 0, :].shape)
    knee = hip + THIGH_M * down[..., 0, :]
    ankle = knee + SHANK_M * down[..., 1, :]
    toe = ankle + FOOT_M * down[..., 2, :]
    return np.stack([hip, knee, ankle, ankle, toe], axis=-2)


def synthetic_trajectory(
    steps: int = 1000,
    dt_s: float = 0.0165,
    cycle_s: float = 1.1,
    duty: float = 0.6,
    speed_mps: float = 1.2,
    off_plane_deg: float = 0.0,
    strike: str = "heel",
    chatter: bool = False,
    seed: int = 0,
) -> dict[str, np.ndarray]:
    """A SPEC 4 trajectory of a regular gait with known events.

    Args:
        steps, dt_s: length and control step.
        cycle_s: stride time; the right leg lags the left by half a cycle.
        duty: share of each cycle in stance.
        speed_mps: forward speed of the hip.
        off_plane_deg: standard deviation of Gaussian noise added to the foot angle.
        strike: landing kind for every touchdown: ``heel``, ``flat``, ``toe``, ``mid``.
        chatter: add one-step contact flickers just after each touchdown (which
            the default 3-step debounce must ignore).
        seed: noise seed.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * dt_s
    phase = 2 * np.pi * t[:, None] / cycle_s - np.array([0.0, np.pi])[None, :]  # (T, 2)
    angles = planar_angles_deg(phase, off_plane_deg, rng)  # (T, 2, 3)
    hip = np.stack([speed_mps * t, np.zeros(steps), np.full(steps, 1.05)], axis=-1)
    points = points_from_angles(angles, hip[:, None, :])
    cycle_phase = np.mod(phase, 2 * np.pi) / (2 * np.pi)
    contact = cycle_phase < duty
    s_min = np.full((steps, 2), np.nan)
    s_max = np.full((steps, 2), np.nan)
    s_min[contact], s_max[contact] = 0.0, 1.0
    first = contact & ~np.vstack([contact[:1], contact[:-1]])
    first[0] = False
    last = contact & ~np.vstack([contact[1:], contact[-1:]])
    span = _STRIKE_SPAN[strike]
    for offset in range(3):
        rows, cols = np.nonzero(np.roll(first, offset, axis=0) & contact)
        s_min[rows, cols], s_max[rows, cols] = span
    for offset in range(2):
        rows, cols = np.nonzero(np.roll(last, -offset, axis=0) & contact)
        s_min[rows, cols], s_max[rows, cols] = 0.8, 1.0
    if chatter:
        rows, cols = np.nonzero(np.roll(first, 1, axis=0))
        contact[rows, cols] = False
        s_min[rows, cols] = s_max[rows, cols] = np.nan
    joint_speeds = rng.normal(0.0, 2.0, size=(steps, 6))
    torques = rng.normal(0.0, 10.0, size=(steps, 6))
    return {
        "t": t,
        "elevation": elevation_angles_deg(points),
        "points": points,
        "contact": contact,
        "contact_s_min": s_min,
        "contact_s_max": s_max,
        "torso_xyz": hip + np.array([0.0, 0.0, 0.2]),
        "torso_pitch": np.zeros(steps),
        "joint_angles": np.zeros((steps, 6)),
        "joint_speeds": joint_speeds,
        "torques": torques,
        "actions": np.clip(torques / 40.0, -1, 1),
        "dt": np.array(dt_s),
        "mass_kg": np.array(30.0),
        "terminated": np.array(False),
    }
