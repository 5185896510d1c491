"""The walker on MuJoCo: the same robot, ground and settings as on PyBullet.

The model is ``data/mjcf/walker2d_mujoco.xml`` (the PyBullet MJCF converted by
MuJoCo 2.3.3, see its README) with the joint ranges patched in (Table 2 by
default), a ground plane at z = 0 with the ground friction, gravity, and a
physics step of ``control_dt / substeps``. Torques go straight to the joints
(``qfrc_applied``), in leg order, as on PyBullet. After each control step the
kinematics and contacts are recomputed (``mj_forward``), so what is read is the
state the step ended in, with its contacts.

Known differences from PyBullet, by design of the engines: MuJoCo's soft contacts
have no restitution coefficient (``ground_restitution`` does not apply); contact
points are the middle of the penetration instead of a point on the foot; the
solver is MuJoCo's (``solver_iterations`` and ``contact_erp`` do not apply).
"""

from __future__ import annotations

import math
import os
import re
from importlib import resources
from typing import TYPE_CHECKING, Any

import numpy as np

from planargait.sim import robot
from planargait.sim.sensing import Sensing, assemble_sense

if TYPE_CHECKING:
    from planargait.sim.config import WalkerConfig

# planargait leg order (left hip, knee, ankle, right hip, knee, ankle) -> MJCF joint names
JOINTS = ("thigh_left_joint", "leg_left_joint", "foot_left_joint", "thigh_joint", "leg_joint", "foot_joint")
ROOT = ("ignorex", "ignorez", "ignorey")
FEET = ("foot_left_geom", "foot_geom")
FLOOR = "floor"


def model_xml(ranges_deg: dict[str, tuple[float, float]], config: WalkerConfig) -> str:
    """The converted MJCF with joint ranges, a ground plane, gravity and the physics step."""
    text = (resources.files("planargait") / "data" / "mjcf" / "walker2d_mujoco.xml").read_text()
    for name in JOINTS:
        kind = robot.JOINT_KINDS[JOINTS.index(name) % 3]
        low, high = (math.radians(v) for v in ranges_deg[kind])
        text, count = re.subn(rf'(<joint name="{name}"[^>]*range=")[^"]*(")', rf"\g<1>{low:.10g} {high:.10g}\g<2>", text)
        if count != 1:
            raise RuntimeError(f"joint {name} not found once in walker2d_mujoco.xml")
    timestep = config.control_dt / config.substeps
    text = text.replace('<option integrator="RK4"/>',
                        f'<option integrator="RK4" timestep="{timestep:.10g}" gravity="0 0 {-config.gravity:.10g}"/>')
    floor = (f'<geom name="{FLOOR}" type="plane" size="500 5 0.1" contype="1" conaffinity="1" '
             f'friction="{config.ground_friction:.10g} 0.1 0.1"/>')
    return text.replace("<worldbody>", "<worldbody>\n    " + floor, 1)


class MujocoPhysics:
    """One MuJoCo model and data; ``place``, ``step`` and ``read`` as the environment needs them."""

    def __init__(self, config: WalkerConfig, ranges_deg: dict[str, tuple[float, float]]) -> None:
        if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
            os.environ["MUJOCO_GL"] = "egl"  # off-screen rendering without a display (read at import)
        import mujoco

        self._mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_string(model_xml(ranges_deg, config))
        self.data = mujoco.MjData(self.model)
        self.substeps = int(config.substeps)
        self.foot_contact_tolerance_m = float(config.foot_contact_tolerance_m)
        model = self.model
        joint = [model.joint(name).id for name in ROOT + JOINTS]
        self._qpos = np.array([model.jnt_qposadr[j] for j in joint])
        self._dof = np.array([model.jnt_dofadr[j] for j in joint])
        self._leg_joints = joint[3:]
        self._pitch_joint = joint[2]
        self._torso = model.body("torso").id
        self._feet = [model.geom(name).id for name in FEET]
        self._floor = model.geom(FLOOR).id
        self._velocity = np.zeros(6)
        for names, rgba in ((("thigh_left_geom", "leg_left_geom", "foot_left_geom"), robot.LEFT_RGBA),
                            (("thigh_geom", "leg_geom", "foot_geom"), robot.RIGHT_RGBA),
                            (("torso_geom",), robot.TORSO_RGBA)):
            for name in names:
                model.geom_rgba[model.geom(name).id] = rgba
        self.mass_kg = float(model.body_mass.sum())
        self._renderers: dict[tuple[int, int], Any] = {}

    def close(self) -> None:
        self._renderers.clear()

    def place(self, qpos: np.ndarray, qvel: np.ndarray, fresh: bool = True) -> None:
        """Set the 9 coordinates of planargait (x, torso z, pitch, six joints in leg order) and their rates.

        MuJoCo keeps no contact cache between steps, so a placement is always fresh."""
        data = self.data
        self._mujoco.mj_resetData(self.model, data)
        data.qpos[self._qpos] = qpos
        data.qvel[self._dof] = qvel
        self._mujoco.mj_forward(self.model, data)

    def step(self, torques: list[float], pitch_torque: float | None = None) -> None:
        """One control step: the joint torques (N m, leg order) and, if given, a torque on the torso's pitch
        hinge from the world (N m: ``assist_pitch_gains``), held for ``substeps`` physics steps."""
        data = self.data
        data.qfrc_applied[self._dof[3:]] = torques
        if pitch_torque is not None:
            data.qfrc_applied[self._dof[2]] = pitch_torque
        for _ in range(self.substeps):
            self._mujoco.mj_step(self.model, data)
        self._mujoco.mj_forward(self.model, data)

    def read(self, forward_kinematics: bool = True) -> Sensing:
        """The sensing record (:func:`~planargait.sim.sensing.assemble_sense`) of the current state."""
        model, data = self.model, self.data
        values = data.qpos[self._qpos].tolist()
        rates = data.qvel[self._dof].tolist()
        frames = []
        for leg in (0, 1):
            hip, knee, ankle = (data.xanchor[j] for j in self._leg_joints[3 * leg: 3 * leg + 3])
            axis = data.geom_xpos[self._feet[leg]] - ankle  # the foot capsule's centre lies ahead of the ankle
            frames.append((hip.tolist(), knee.tolist(), ankle.tolist(), (axis / np.linalg.norm(axis)).tolist()))
        foot_contacts: tuple[list, list] = ([], [])
        left, right = self._feet
        for index in range(data.ncon):
            contact = data.contact[index]
            geoms = (contact.geom1, contact.geom2)
            if self._floor not in geoms:
                continue
            other = geoms[1] if geoms[0] == self._floor else geoms[0]
            if other == left:
                foot_contacts[0].append(contact.pos.tolist())
            elif other == right:
                foot_contacts[1].append(contact.pos.tolist())
        self._mujoco.mj_objectVelocity(model, data, self._mujoco.mjtObj.mjOBJ_BODY, self._torso, self._velocity, 0)
        return assemble_sense(values[3:], rates[3:], values[:3], rates[:3], data.xpos[self._torso].tolist(),
                              _euler(data.xquat[self._torso]), self._velocity[3:].tolist(),
                              data.xanchor[self._pitch_joint].tolist(), frames, foot_contacts,
                              self.foot_contact_tolerance_m)


    def render(self, x: float, width: int, height: int, camera_distance: float) -> np.ndarray:
        """A side view following the torso at ``x`` (MuJoCo's OpenGL renderer: needs EGL or OSMesa,
        chosen with ``MUJOCO_GL``)."""
        from planargait.errors import InputError

        key = (width, height)
        if key not in self._renderers:
            try:
                self._renderers[key] = self._mujoco.Renderer(self.model, height, width)
            except Exception as error:  # no OpenGL context on this machine
                raise InputError(f"MuJoCo cannot render here ({error}); set MUJOCO_GL=egl or osmesa, or render "
                                 "with backend = pybullet") from None
        camera = self._mujoco.MjvCamera()
        camera.lookat[:] = (x, 0.0, 0.75)
        camera.distance = camera_distance
        camera.azimuth = 90.0
        camera.elevation = -5.0
        renderer = self._renderers[key]
        renderer.update_scene(self.data, camera)
        return renderer.render().copy()


def _euler(quaternion_wxyz: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw of a MuJoCo quaternion (w, x, y, z), as PyBullet's getEulerFromQuaternion gives them."""
    w, x, y, z = (float(v) for v in quaternion_wxyz)
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw
