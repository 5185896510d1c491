"""Cost of the gait core relative to simulating the walker, measured side by side.

Prints, as ratios to the time PyBullet takes for 1000 control steps of the
walker2d model (4 substeps each, random torques, bare stepping loop):

- a full gait report of a 1000-step two-leg trajectory (event detection from
  raw contact, cycles, PCA and plane per cycle, gait measures);
  target <= 2 % of the simulation time;
- the planar-reward accumulator per step (append every step, a plane fit at
  each heel strike); target <= 3 % of one simulated control step.

Each measurement is the best of several interleaved repeats (this machine is noisy).
Run: .venv/bin/python benchmarks/gait_core.py
"""

from __future__ import annotations

import time

import numpy as np
import pybullet
import pybullet_data
from pybullet_utils import bullet_client

from planargait.gait.accumulator import PlanarAccumulator
from planargait.gait.report import gait_report
from planargait.gait.synthetic import synthetic_trajectory
from planargait.gait.trajectory import recording_from_trajectory

STEPS = 1000
SUBSTEPS = 4
CONTROL_DT = 0.0165
REPEATS = 5


def make_bare_walker():
    client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    client.setAdditionalSearchPath(pybullet_data.getDataPath())
    client.setGravity(0, 0, -9.8)
    client.setPhysicsEngineParameter(fixedTimeStep=CONTROL_DT / SUBSTEPS, numSubSteps=1)
    client.loadMJCF("mjcf/ground_plane.xml")
    robot = client.loadMJCF("mjcf/walker2d.xml", flags=pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS)[0]
    joints = [j for j in range(client.getNumJoints(robot)) if client.getJointInfo(robot, j)[2] == pybullet.JOINT_REVOLUTE]
    joints = [j for j in joints if client.getJointInfo(robot, j)[1].decode() != "ignorey"]
    client.setJointMotorControlArray(robot, joints, pybullet.VELOCITY_CONTROL, forces=[0.0] * len(joints))
    return client, robot, joints


def time_simulation(client, robot, joints, torques) -> float:
    start = time.perf_counter()
    for step in range(STEPS):
        client.setJointMotorControlArray(robot, joints, pybullet.TORQUE_CONTROL, forces=torques[step])
        for _ in range(SUBSTEPS):
            client.stepSimulation()
    return time.perf_counter() - start


def time_report(arrays) -> float:
    start = time.perf_counter()
    gait_report(recording_from_trajectory(arrays))
    return time.perf_counter() - start


def time_accumulator(angles, strikes) -> float:
    accumulator = PlanarAccumulator()
    start = time.perf_counter()
    for step in range(STEPS):
        accumulator.append(angles[step])
        for leg in (0, 1):
            if strikes[step, leg]:
                accumulator.close_cycle(leg, keep_last=2)
    return time.perf_counter() - start


def main() -> None:
    client, robot, joints = make_bare_walker()
    rng = np.random.default_rng(0)
    torques = rng.uniform(-40, 40, size=(STEPS, len(joints)))
    arrays = synthetic_trajectory(steps=STEPS)
    recording = recording_from_trajectory(arrays)
    angles, strikes = arrays["elevation"], recording.heel_strike
    time_report(arrays)  # warm caches and imports
    sim, report, accumulate = [], [], []
    for _ in range(REPEATS):
        client.resetSimulation()
        client.setGravity(0, 0, -9.8)
        client.setPhysicsEngineParameter(fixedTimeStep=CONTROL_DT / SUBSTEPS, numSubSteps=1)
        client.loadMJCF("mjcf/ground_plane.xml")
        robot = client.loadMJCF("mjcf/walker2d.xml")[0]
        client.setJointMotorControlArray(robot, joints, pybullet.VELOCITY_CONTROL, forces=[0.0] * len(joints))
        sim.append(time_simulation(client, robot, joints, torques))
        report.append(time_report(arrays))
        accumulate.append(time_accumulator(angles, strikes))
    sim_s, report_s, acc_s = min(sim), min(report), min(accumulate)
    print(f"PyBullet, {STEPS} control steps x {SUBSTEPS} substeps: {sim_s * 1e3:8.1f} ms ({sim_s / STEPS * 1e6:.0f} us/step)")
    print(f"gait report of a {STEPS}-step trajectory:        {report_s * 1e3:8.2f} ms")
    print(f"planar accumulator, per step:                  {acc_s / STEPS * 1e6:8.2f} us "
          f"({int(strikes.sum())} heel strikes)")
    print(f"ratio report / simulation:       {report_s / sim_s * 100:6.2f} %  (target <= 2 %)")
    print(f"ratio accumulator / sim step:    {acc_s / sim_s * 100:6.2f} %  (target <= 3 %)")
    client.disconnect()


if __name__ == "__main__":
    main()
