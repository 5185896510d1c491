"""The bare PyBullet loop every benchmark compares against, measured in the caller's process.

It loads the walker exactly as the environment does (same model, ground, engine
settings and joint ranges), applies random torques and steps; nothing is read.
"""

from __future__ import annotations

import multiprocessing as mp
import time

import numpy as np
import pybullet
import torch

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


# -- the 2-core random-action limit ---------------------------------------------


def _random_worker(config, steps: int, seed: int, barrier, results) -> None:
    torch.set_num_threads(1)
    from planargait.learn.environments import make_training_env

    env = make_training_env(config)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, (steps, 6)).astype(np.float32)
    env.reset(seed=seed)
    barrier.wait()
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    results.put(time.perf_counter() - start)
    env.close()


def random_limit_steps_per_s(config, steps: int, n_procs: int = 2) -> float:
    """Total env steps/s of ``n_procs`` processes, each stepping one walker with random actions.

    The processes start together (a barrier after env creation); the rate is all
    steps over the slowest process's wall time.
    """
    ctx = mp.get_context("forkserver")
    barrier, results = ctx.Barrier(n_procs), ctx.Queue()
    procs = [ctx.Process(target=_random_worker, args=(config, steps, seed, barrier, results)) for seed in range(n_procs)]
    for proc in procs:
        proc.start()
    elapsed_s = [results.get() for _ in procs]
    for proc in procs:
        proc.join()
    return n_procs * steps / max(elapsed_s)


def time_phases(model) -> dict[str, list[float]]:
    """Make an SB3-style algorithm record the seconds of each ``collect_rollouts`` and ``train``
    (the update); returns the lists it fills."""
    timings: dict[str, list[float]] = {"collect": [], "train": []}
    collect, train = model.collect_rollouts, model.train

    def timed_collect(*args, **kwargs):
        start = time.perf_counter()
        result = collect(*args, **kwargs)
        timings["collect"].append(time.perf_counter() - start)
        return result

    def timed_train():
        start = time.perf_counter()
        train()
        timings["train"].append(time.perf_counter() - start)

    model.collect_rollouts, model.train = timed_collect, timed_train
    return timings
