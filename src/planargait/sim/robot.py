"""The walker2d robot of SPEC 1.1: model file, joint ranges, link indices, loading.

The shipped MJCF (``planargait/data/mjcf/walker2d.xml``) is PyBullet's stock
``walker2d.xml``, the model of Gymperium's ``Walker2DPyBulletEnv-v0``. Joint
ranges are patched in when the model is loaded, so the file stays the stock one.

Joint coordinates (hinge axis -y): positive = the distal segment rotates
forward/up. Hip ``thigh_joint`` flexion +, knee ``leg_joint`` flexion -, ankle
``foot_joint`` dorsiflexion + (toe up). Leg order everywhere: 0 = left, 1 = right;
in the MJCF the unsuffixed chain is the right leg.

PyBullet link indices of the loaded model (one multibody, fixed world base; the
torso moves on the slide joints ``ignorex``, ``ignorez`` and the hinge ``ignorey``):

=====  ===================  ===========================================
link   joint                child
=====  ===================  ===========================================
0-2    ignorex/z/y          massless root links (x slide, z slide, pitch)
3      (fixed)              torso
4/10   thigh(_left)_joint   hip frame (right/left)
5/11   (fixed)              thigh geometry
6/12   leg(_left)_joint     knee frame
7/13   (fixed)              shank geometry
8/14   foot(_left)_joint    ankle frame (x axis along the foot)
9/15   (fixed)              foot capsule, 0.2 m forward of the ankle, r 0.06 m
=====  ===================  ===========================================
"""

from __future__ import annotations

import math
import os
import tempfile
import xml.etree.ElementTree as ElementTree
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

from planargait.errors import InputError, unknown_name

JOINT_KINDS = ("hip", "knee", "ankle")
# MJCF joint names in leg order: left hip, knee, ankle, right hip, knee, ankle.
JOINT_NAMES = (
    "thigh_left_joint",
    "leg_left_joint",
    "foot_left_joint",
    "thigh_joint",
    "leg_joint",
    "foot_joint",
)
# Joint ranges in degrees, in the walker's joint coordinates.
TABLE2_RANGES_DEG: dict[str, tuple[float, float]] = {"hip": (-20.0, 135.0), "knee": (-140.0, 0.0), "ankle": (-45.0, 25.0)}
STOCK_RANGES_DEG: dict[str, tuple[float, float]] = {"hip": (-150.0, 0.0), "knee": (-150.0, 0.0), "ankle": (-45.0, 45.0)}
RANGE_PRESETS = {"table2": TABLE2_RANGES_DEG, "stock": STOCK_RANGES_DEG}

# PyBullet link indices (see the module docstring).
N_LINKS = 16
TORSO_LINK = 3
ROOT_JOINTS = (0, 1, 2)  # x slide, z slide, pitch hinge
JOINT_LINKS = (10, 12, 14, 4, 6, 8)  # the six actuated joints, leg order
HIP_LINKS = (10, 4)
KNEE_LINKS = (12, 6)
ANKLE_LINKS = (14, 8)
FOOT_LINKS = (15, 9)  # foot capsules: contact bodies, leg order
LEFT_LINKS = (10, 11, 12, 13, 14, 15)
RIGHT_LINKS = (4, 5, 6, 7, 8, 9)
FOOT_LENGTH_M = 0.2
FOOT_RADIUS_M = 0.06
# Colours of the rendered robot on either engine: left leg red, right leg blue (as in the figures).
LEFT_RGBA = (0.85, 0.12, 0.12, 1.0)
RIGHT_RGBA = (0.25, 0.35, 0.75, 1.0)
TORSO_RGBA = (0.55, 0.55, 0.55, 1.0)
TORSO_START_Z_M = 1.25  # torso centre at zero root joints


def model_path() -> Path:
    """Path of the shipped stock MJCF."""
    return Path(str(resources.files("planargait") / "data" / "mjcf" / "walker2d.xml"))


def resolve_joint_ranges(joint_ranges: str | Mapping[str, tuple[float, float]] = "table2") -> dict[str, tuple[float, float]]:
    """Joint ranges in degrees per joint kind (hip, knee, ankle), both legs alike.

    Args:
        joint_ranges: ``"table2"`` (the paper's human ranges, default), ``"stock"``
            (the stock model's), or a mapping from ``hip``/``knee``/``ankle`` to
            ``(lower, upper)`` degrees; kinds left out keep their Table 2 range.
    """
    if isinstance(joint_ranges, str):
        if joint_ranges not in RANGE_PRESETS:
            raise unknown_name("joint range preset", joint_ranges, tuple(RANGE_PRESETS))
        return dict(RANGE_PRESETS[joint_ranges])
    ranges = dict(TABLE2_RANGES_DEG)
    for kind, value in dict(joint_ranges).items():
        if kind not in JOINT_KINDS:
            raise unknown_name("joint", kind, JOINT_KINDS)
        try:
            lower, upper = (float(v) for v in value)
        except (TypeError, ValueError):
            raise InputError(f"joint range of {kind!r} must be (lower, upper) in degrees, got {value!r}") from None
        if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
            raise InputError(f"joint range of {kind!r} must be finite with lower < upper, got {value!r}")
        ranges[kind] = (lower, upper)
    return ranges


def ranges_rad_leg_order(ranges_deg: Mapping[str, tuple[float, float]]) -> tuple[list[float], list[float]]:
    """(lower, upper) radians of the six joints in leg order."""
    kinds = JOINT_KINDS + JOINT_KINDS
    return [math.radians(ranges_deg[k][0]) for k in kinds], [math.radians(ranges_deg[k][1]) for k in kinds]


def patched_model_xml(ranges_deg: Mapping[str, tuple[float, float]]) -> str:
    """The stock MJCF text with the given joint ranges (degrees)."""
    tree = ElementTree.parse(model_path())
    kinds = dict(zip(JOINT_NAMES, JOINT_KINDS + JOINT_KINDS))
    for joint in tree.getroot().iter("joint"):
        kind = kinds.get(joint.get("name", ""))
        if kind is not None:
            lower, upper = ranges_deg[kind]
            joint.set("range", f"{lower!r} {upper!r}")
    return ElementTree.tostring(tree.getroot(), encoding="unicode")


def load_walker(client, ranges_deg: Mapping[str, tuple[float, float]]) -> int:
    """Load the walker with ``ranges_deg`` into ``client``; returns its body id."""
    import pybullet

    fd, name = tempfile.mkstemp(prefix="planargait_walker2d_", suffix=".xml")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(patched_model_xml(ranges_deg))
        bodies = client.loadMJCF(
            name,
            flags=pybullet.URDF_USE_SELF_COLLISION
            | pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
            | pybullet.URDF_GOOGLEY_UNDEFINED_COLORS,
        )
    finally:
        os.unlink(name)
    body = bodies[0]
    if client.getNumJoints(body) != N_LINKS:
        raise RuntimeError(f"walker2d model has {client.getNumJoints(body)} links, expected {N_LINKS}")
    names = tuple(client.getJointInfo(body, j)[1].decode() for j in JOINT_LINKS)
    if names != JOINT_NAMES:
        raise RuntimeError(f"walker2d joint order {names} differs from {JOINT_NAMES}")
    # Free joints: PyBullet's default velocity motors off (as Gymperium does).
    links = list(range(N_LINKS))
    client.setJointMotorControlArray(
        body,
        links,
        pybullet.POSITION_CONTROL,
        forces=[0.0] * N_LINKS,
        positionGains=[0.1] * N_LINKS,
        velocityGains=[0.1] * N_LINKS,
    )
    return body


def body_mass_kg(client, body: int) -> float:
    """Total mass of the walker."""
    return float(sum(client.getDynamicsInfo(body, link)[0] for link in range(-1, N_LINKS)))


THIGH_LENGTH_M = 0.45
SHANK_LENGTH_M = 0.5
HIP_HEIGHT_M = 1.05  # hip above the root z slide's zero, at zero pitch


def pose_qpos(
    hip_deg: float | tuple[float, float] = 0.0,
    knee_deg: float | tuple[float, float] = 0.0,
    ankle_deg: float | tuple[float, float] = 0.0,
    clearance_m: float = 0.02,
    pitch_rad: float = 0.0,
    x_m: float = 0.0,
) -> "list[float]":
    """Generalized coordinates that place the robot with its lowest foot point ``clearance_m`` above the ground.

    For ``WalkerEnv.reset(options={"qpos": ...})`` or ``WalkerEnv.set_state``:
    joint angles in the walker's coordinates (hip flexion +, knee flexion -,
    ankle dorsiflexion +), each one value for both legs or ``(left, right)``;
    the torso pitched by ``pitch_rad`` (+ forward) about the model's pitch hinge.
    A foot dropped toes-up is ``ankle_deg=20``, flat ``0``, toes-down ``-30``.

    Returns:
        ``[x, z, pitch, left hip, knee, ankle, right hip, knee, ankle]`` (m, rad).
    """
    def pair(value):
        if isinstance(value, (int, float)):
            return (float(value), float(value))
        left, right = value
        return (float(left), float(right))

    hips, knees, ankles = pair(hip_deg), pair(knee_deg), pair(ankle_deg)
    lowest = math.inf
    for leg in (0, 1):
        # Elevation angles from the downward vertical; pitching the torso forward
        # swings the legs back. Heights relative to the root z slide (at 0).
        thigh = math.radians(hips[leg]) - pitch_rad
        shank = thigh + math.radians(knees[leg])
        foot = shank + math.radians(ankles[leg]) + math.pi / 2.0
        hip_z = TORSO_START_Z_M + HIP_HEIGHT_M * math.cos(pitch_rad) - TORSO_START_Z_M
        ankle_z = hip_z - THIGH_LENGTH_M * math.cos(thigh) - SHANK_LENGTH_M * math.cos(shank)
        toe_z = ankle_z - FOOT_LENGTH_M * math.cos(foot)
        lowest = min(lowest, ankle_z - FOOT_RADIUS_M, toe_z - FOOT_RADIUS_M)
    root_z = clearance_m - lowest
    angles = [math.radians(v) for v in (hips[0], knees[0], ankles[0], hips[1], knees[1], ankles[1])]
    return [float(x_m), root_z + TORSO_START_Z_M, float(pitch_rad), *angles]
