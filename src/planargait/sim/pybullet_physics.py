"""The walker on PyBullet: Gymperium's ``Walker2DPyBulletEnv-v0`` robot, ground and solver.

One ``BulletClient`` in DIRECT mode per environment, created in the process that
uses it. Four PyBullet calls per control step read everything (joint states, the
7 link frames needed, the torso velocity, the foot-ground contacts); the rest
follows in :func:`~planargait.sim.sensing.assemble_sense`.
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from typing import TYPE_CHECKING

import numpy as np

from planargait.sim import robot
from planargait.sim.sensing import Sensing, assemble_sense, foot_axis_from_quaternion

if TYPE_CHECKING:
    from planargait.sim.config import WalkerConfig

STATE_JOINTS = list(robot.ROOT_JOINTS + robot.JOINT_LINKS)
ASSISTED_JOINTS = [*robot.JOINT_LINKS, robot.ROOT_JOINTS[2]]
# Torso, then per leg (left, right) the hip, knee and ankle frames.
FRAME_LINKS = [robot.TORSO_LINK, 10, 12, 14, 4, 6, 8]


@contextlib.contextmanager
def _silenced_stdout_fd():
    """Drop what C code writes to file descriptor 1 (PyBullet's connect prints ``argv[0]=``)."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no real stdout to silence
        yield
        return
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class PybulletPhysics:
    """A PyBullet client with the walker and the stadium ground; ``place``, ``step``, ``read``, ``render``."""

    def __init__(self, config: WalkerConfig, ranges_deg: dict[str, tuple[float, float]]) -> None:
        import pybullet
        import pybullet_data
        from pybullet_utils import bullet_client

        with _silenced_stdout_fd():
            client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
        client.resetSimulation()
        client.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        client.setGravity(0, 0, -config.gravity)
        client.setDefaultContactERP(config.contact_erp)
        client.setPhysicsEngineParameter(
            fixedTimeStep=config.control_dt,
            numSolverIterations=config.solver_iterations,
            numSubSteps=config.substeps,
        )
        ground = client.loadSDF(os.path.join(pybullet_data.getDataPath(), "plane_stadium.sdf"))[0]
        client.changeDynamics(ground, -1, lateralFriction=config.ground_friction, restitution=config.ground_restitution)
        body = robot.load_walker(client, ranges_deg)
        for link in robot.LEFT_LINKS:
            client.changeVisualShape(body, link, rgbaColor=robot.LEFT_RGBA)
        for link in robot.RIGHT_LINKS:
            client.changeVisualShape(body, link, rgbaColor=robot.RIGHT_RGBA)
        client.changeVisualShape(body, robot.TORSO_LINK, rgbaColor=robot.TORSO_RGBA)
        self.client = client
        self.body = body
        self.ground = ground
        self.foot_contact_tolerance_m = float(config.foot_contact_tolerance_m)
        self.mass_kg = robot.body_mass_kg(client, body)
        self._state_id = client.saveState()
        self._torque_mode = pybullet.TORQUE_CONTROL
        self._euler = pybullet.getEulerFromQuaternion
        self._renderer = pybullet.ER_TINY_RENDERER
        # Bound once: BulletClient builds a new partial on every attribute access.
        cid = client._client
        self._get_joint_states = functools.partial(pybullet.getJointStates, physicsClientId=cid)
        self._get_link_states = functools.partial(pybullet.getLinkStates, physicsClientId=cid)
        self._get_link_state = functools.partial(pybullet.getLinkState, physicsClientId=cid)
        self._get_contact_points = functools.partial(pybullet.getContactPoints, physicsClientId=cid)
        self._set_motors = functools.partial(pybullet.setJointMotorControlArray, physicsClientId=cid)
        self._step_simulation = functools.partial(pybullet.stepSimulation, physicsClientId=cid)

    def close(self) -> None:
        try:
            self.client.disconnect()
        except Exception:  # pragma: no cover - already gone
            pass

    def place(self, qpos: np.ndarray, qvel: np.ndarray, fresh: bool) -> None:
        """Set the 9 coordinates (x, torso z, pitch, six joints in leg order) and rates.

        ``fresh`` starts from the saved initial simulator state first (a reset).
        Lifting the robot clear of the ground and running collision detection
        drops every contact manifold (and its warm-start impulses), so a reset
        after any history gives the same trajectory as in a fresh simulator.
        """
        c, b = self.client, self.body
        if fresh:
            c.restoreState(self._state_id)
        c.resetJointState(b, robot.ROOT_JOINTS[1], 100.0, 0.0)
        c.performCollisionDetection()
        root = qpos[:3] - np.array([0.0, robot.TORSO_START_Z_M, 0.0])
        values = np.concatenate([root, qpos[3:]])
        c.resetJointStatesMultiDof(
            b, STATE_JOINTS, targetValues=[[v] for v in values.tolist()], targetVelocities=[[v] for v in qvel.tolist()]
        )
        c.performCollisionDetection()

    def step(self, torques: list[float], pitch_torque: float | None = None) -> None:
        """One control step (``substeps`` physics steps) with the joint torques (N m, leg order) and, if
        given, a torque on the torso's pitch hinge from the world (N m: ``assist_pitch_gains``)."""
        if pitch_torque is None:
            self._set_motors(self.body, robot.JOINT_LINKS, self._torque_mode, forces=torques)
        else:
            self._set_motors(self.body, ASSISTED_JOINTS, self._torque_mode, forces=[*torques, pitch_torque])
        self._step_simulation()

    def read(self, forward_kinematics: bool) -> Sensing:
        """Read the simulator once: joints, links, contacts; everything else follows.

        The body position of Gymperium (mean x, y of the 16 links' centres of mass)
        is computed from the frames: the root links sit at the root slide, each
        segment's centre of mass at the middle of its capsule (tested against the
        16-link mean). Link frames are read as PyBullet caches them after a step
        (as Gymperium reads them), consistent with the contact points of that step.
        """
        fk = 1 if forward_kinematics else 0
        b = self.body
        states = self._get_joint_states(b, STATE_JOINTS)
        links = self._get_link_states(b, FRAME_LINKS, computeForwardKinematics=fk)
        torso = self._get_link_state(b, robot.TORSO_LINK, computeLinkVelocity=1, computeForwardKinematics=fk)
        contacts = self._get_contact_points(b, self.ground)

        q = [s[0] for s in states[3:]]
        qd = [s[1] for s in states[3:]]
        root = [s[0] for s in states[:3]]
        root[1] += robot.TORSO_START_Z_M
        frames = [(links[1 + 3 * leg][4], links[2 + 3 * leg][4], links[3 + 3 * leg][4],
                   foot_axis_from_quaternion(links[3 + 3 * leg][5])) for leg in (0, 1)]
        foot_contacts: tuple[list, list] = ([], [])
        left_foot, right_foot = robot.FOOT_LINKS
        for point in contacts:
            link = point[3]
            if link == left_foot:
                foot_contacts[0].append(point[5])
            elif link == right_foot:
                foot_contacts[1].append(point[5])
        # Root links 0-2 sit at the pitch hinge, which is the torso link's frame (torso[4]).
        return assemble_sense(q, qd, root, [s[1] for s in states[:3]], torso[0], self._euler(torso[1]), torso[6],
                              torso[4], frames, foot_contacts, self.foot_contact_tolerance_m)

    def render(self, x: float, width: int, height: int, camera_distance: float) -> np.ndarray:
        """A side view following the torso at ``x``: ``(height, width, 3)`` uint8 (TinyRenderer, no GPU)."""
        c = self.client
        view = c.computeViewMatrix(
            cameraEyePosition=(x, -camera_distance, 1.1),
            cameraTargetPosition=(x, 0.0, 0.75),
            cameraUpVector=(0.0, 0.0, 1.0),
        )
        projection = c.computeProjectionMatrixFOV(fov=50.0, aspect=width / height, nearVal=0.05, farVal=60.0)
        _, _, pixels, _, _ = c.getCameraImage(
            width, height, viewMatrix=view, projectionMatrix=projection, renderer=self._renderer,
            lightDirection=(0.4, -1.0, 1.5), shadow=0,
        )
        image = np.asarray(pixels, dtype=np.uint8).reshape(height, width, 4)
        return np.ascontiguousarray(image[:, :, :3])
