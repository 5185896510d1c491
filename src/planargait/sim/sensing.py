"""What the walker senses, assembled from an engine's raw frames and contacts.

Both physics engines give the same raw data: joint angles and speeds, the torso's
frame and velocity, the world frames of the hip, knee and ankle joints with the
foot's orientation, and the world points where each foot touches the ground.
:func:`assemble_sense` turns them into the one record the environment reads:
segment end points, elevation angles (SPEC 2.1), the body position of Gymperium,
and per foot whether it touches and where along it (s = 0 heel, 1 toe).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planargait.sim import robot

NO_CONTACT_S = -1.0  # info's contact location of a foot without contact (NaN in trajectory.npz)


@dataclass(slots=True)
class Sensing:
    """What the walker senses at one instant (leg order: left, right).

    Attributes:
        q, qd: the six joint angles (rad) and speeds.
        qpos, qvel: x (m), torso z (m), pitch (rad) and the six joints; their rates.
        torso_xyz, rpy, vel: the torso's centre (m), roll/pitch/yaw (rad) and linear velocity (m/s).
        body_xy: Gymperium's body position, the mean x, y of the 16 links' centres of mass.
        points: (2, 5, 3) hip, knee, ankle, heel, toe world positions (m).
        elevation: (2, 3) thigh, shank, foot elevation angles (deg, SPEC 2.1).
        contact: (2,) raw foot-ground contact.
        s_min, s_max: (2,) contact span along each foot, 0 = heel, 1 = toe (NaN without contact);
            info_s_min, info_s_max the same with NO_CONTACT_S instead of NaN.
        torques: (6,) the torques of the step that led here (N m), set by the environment.
    """

    q: list[float]
    qd: list[float]
    qpos: list[float]
    qvel: list[float]
    torso_xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    vel: Sequence[float]
    body_xy: tuple[float, float]
    points: np.ndarray
    elevation: np.ndarray
    contact: np.ndarray
    s_min: np.ndarray
    s_max: np.ndarray
    info_s_min: np.ndarray
    info_s_max: np.ndarray
    torques: np.ndarray | None = None


def assemble_sense(
    q: list[float],
    qd: list[float],
    root: list[float],
    root_rates: list[float],
    torso_xyz: Sequence[float],
    rpy: Sequence[float],
    torso_velocity: Sequence[float],
    pivot: Sequence[float],
    frames: list[tuple[Sequence[float], Sequence[float], Sequence[float], Sequence[float]]],
    foot_contacts: tuple[list, list],
    foot_contact_tolerance_m: float,
) -> Sensing:
    """The sensing record of one instant.

    Args:
        q, qd: the six joint angles (rad) and speeds, leg order.
        root, root_rates: (x m, torso z m, pitch rad) and their rates.
        torso_xyz, rpy, torso_velocity: the torso's centre, orientation and linear velocity.
        pivot: world position of the pitch hinge (where the root links sit).
        frames: per leg (hip, knee, ankle) world positions and the unit vector along
            the foot from heel to toe.
        foot_contacts: per leg, the world points where that foot touches the ground.
        foot_contact_tolerance_m: while a foot is in contact, each end of it within
            this height (plus the foot radius) of the ground counts as touching.
    """
    tx, ty, tz = torso_xyz
    sum_x = 3.0 * pivot[0] + tx
    sum_y = 3.0 * pivot[1] + ty
    length = robot.FOOT_LENGTH_M
    points = []
    axes = []
    angles = []
    atan2 = math.atan2
    for leg in (0, 1):
        hip, knee, (ax, ay, az), (ux, uy, uz) = frames[leg]
        toe = (ax + length * ux, ay + length * uy, az + length * uz)
        axes.append((ax, ay, az, ux, uy, uz))
        points += (hip, knee, (ax, ay, az), (ax, ay, az), toe)
        # SPEC 2.1 elevation angles (= gait.angles.elevation_angles_deg of the points).
        angles += (
            atan2(knee[0] - hip[0], hip[2] - knee[2]),
            atan2(ax - knee[0], knee[2] - az),
            atan2(ux, -uz),
        )
        # hip + knee + ankle frames, thigh, shank and foot centres of mass.
        sum_x += 1.5 * hip[0] + 2.0 * knee[0] + 2.0 * ax + 0.5 * toe[0]
        sum_y += 1.5 * hip[1] + 2.0 * knee[1] + 2.0 * ay + 0.5 * toe[1]

    contact = [False, False]
    s_min = [math.nan, math.nan]
    s_max = [math.nan, math.nan]
    inv_length = 1.0 / length
    for leg in (0, 1):
        ax, ay, az, ux, uy, uz = axes[leg]
        for px, py, pz in foot_contacts[leg]:
            s = ((px - ax) * ux + (py - ay) * uy + (pz - az) * uz) * inv_length
            s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
            if contact[leg]:
                if s < s_min[leg]:
                    s_min[leg] = s
                if s > s_max[leg]:
                    s_max[leg] = s
            else:
                contact[leg] = True
                s_min[leg] = s_max[leg] = s
    # Bullet adds about one point per collision pass to a capsule's contact
    # manifold, so a foot landing flat often shows only one end at first.
    # A foot in contact also touches at each end whose lowest point lies
    # within the tolerance of the ground (the plane z = 0).
    tolerance = foot_contact_tolerance_m + robot.FOOT_RADIUS_M
    for leg in (0, 1):
        if contact[leg]:
            ax, ay, az, ux, uy, uz = axes[leg]
            if az <= tolerance:
                s_min[leg] = 0.0
            if az + length * uz <= tolerance:
                s_max[leg] = 1.0

    return Sensing(
        q=q,
        qd=qd,
        qpos=root + q,
        qvel=list(root_rates) + qd,
        torso_xyz=(tx, ty, tz),
        rpy=tuple(rpy),
        vel=torso_velocity,
        body_xy=(sum_x / robot.N_LINKS, sum_y / robot.N_LINKS),
        points=np.array(points).reshape(2, 5, 3),
        elevation=np.degrees(np.array(angles)).reshape(2, 3),
        contact=np.array(contact),
        s_min=np.array(s_min),
        s_max=np.array(s_max),
        info_s_min=np.array([s_min[0] if contact[0] else NO_CONTACT_S, s_min[1] if contact[1] else NO_CONTACT_S]),
        info_s_max=np.array([s_max[0] if contact[0] else NO_CONTACT_S, s_max[1] if contact[1] else NO_CONTACT_S]),
    )


def foot_axis_from_quaternion(quaternion: Sequence[float]) -> tuple[float, float, float]:
    """The x axis of a frame given as a quaternion (x, y, z, w): PyBullet's foot frame runs heel -> toe along it."""
    qx, qy, qz, qw = quaternion
    return (1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy + qw * qz), 2.0 * (qx * qz - qw * qy))
