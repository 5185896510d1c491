"""The bare PyBullet loop every benchmark compares against, measured in the caller's process.

It loads the walker exactly as the environment does (same model, ground, engine
settings and joint ranges), applies random torques and steps; nothing is read.
"""

from __future__ import annotations

import time

import numpy as np
import pybullet

from planargait.sim import robot
from planargait.sim.walker import WalkerEnv


def bare_loop(actions: np.ndarray, reset_on_fall: bool = False) -> float:
    """Control steps per second of the bare loop (optionally restoring the start state after a fall)."""
    env = WalkerEnv()
    env.reset(seed=0)
    client, body = env.client, env.body
    cid = client._client
    limits = env.torque_limits
    joints = list(robot.JOINT_LINKS)
    torque = pybullet.TORQUE_CONTROL
    state = env._state_id
    start = time.perf_counter()
    for action in actions:
        pybullet.setJointMotorControlArray(body, joints, torque, forces=(limits * action).tolist(), physicsClientId=cid)
        pybullet.stepSimulation(physicsClientId=cid)
        if reset_on_fall:
            position, orientation = pybullet.getLinkState(body, robot.TORSO_LINK, physicsClientId=cid)[:2]
            if position[2] < 0.8 or abs(pybullet.getEulerFromQuaternion(orientation)[1]) > 1.0:
                pybullet.restoreState(state, physicsClientId=cid)
    elapsed = time.perf_counter() - start
    env.close()
    return len(actions) / elapsed


def bare_seconds(steps: int = 1000, repeats: int = 3, seed: int = 0) -> float:
    """Best-of-``repeats`` wall time of ``steps`` bare control steps."""
    actions = np.random.default_rng(seed).uniform(-1, 1, size=(steps, 6))
    return min(steps / bare_loop(actions) for _ in range(repeats))
