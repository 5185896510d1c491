"""Throughput of the walker environment against a bare PyBullet loop.

Prints control steps per second of:

- a bare loop: the same model loaded the same way (same ground, engine settings
  and joint ranges), random torques applied, ``stepSimulation``; nothing read,
  never reset (the robot falls and lies on the ground);
- the same bare loop restoring the start state whenever the torso falls (reads
  the torso once per step), so it spends its time in the same physical regime
  as the env (standing up and falling), which is cheaper to simulate;
- ``WalkerEnv`` with random actions (reset on termination) for the
  ``comparative`` and ``proposed`` presets, as a ratio to both bare loops;
- ``SyncVectorEnv`` of 2 envs against 1 (env steps per second), with the full
  gait info and with ``gait_info=False`` (the vector env batches every info key).

Usage: ``python benchmarks/env_throughput.py [--steps N] [--repeats R]``. Each
figure is the best of R runs of N steps, all in this process.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from common import bare_loop

from planargait.sim.walker import WalkerEnv


def env_loop(actions: np.ndarray, preset: str, **settings) -> tuple[float, int]:
    """Steps/s and resets of ``WalkerEnv`` with these actions (``settings``: WalkerConfig fields)."""
    env = WalkerEnv(reward=preset, **settings)
    env.reset(seed=0)
    episodes = 0
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
            episodes += 1
    elapsed = time.perf_counter() - start
    env.close()
    return len(actions) / elapsed, episodes


def vector_loop(actions: np.ndarray, n_envs: int, preset: str = "proposed", gait_info: bool = True) -> float:
    import gymnasium as gym

    from planargait.sim import ENV_ID, register_envs

    register_envs()
    envs = gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID, reward=preset, gait_info=gait_info) for _ in range(n_envs)])
    envs.reset(seed=0)
    steps = len(actions) // n_envs
    batch = np.repeat(actions[:steps, None, :], n_envs, axis=1).astype(np.float32)
    start = time.perf_counter()
    for action in batch:
        envs.step(action)
    elapsed = time.perf_counter() - start
    envs.close()
    return steps * n_envs / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (args.steps, 6))

    # Interleave the measurements so that load from other processes hits all alike.
    rates: dict[str, list[float]] = {}
    episodes: dict[str, int] = {}
    for _ in range(args.repeats):
        rates.setdefault("bare", []).append(bare_loop(actions, reset_on_fall=False))
        rates.setdefault("bare_reset", []).append(bare_loop(actions, reset_on_fall=True))
        for preset in ("comparative", "proposed"):
            rate, count = env_loop(actions, preset)
            rates.setdefault(preset, []).append(rate)
            episodes[preset] = count
        rates.setdefault("vec1", []).append(vector_loop(actions, 1))
        rates.setdefault("vec2", []).append(vector_loop(actions, 2))
        rates.setdefault("vec1_lean", []).append(vector_loop(actions, 1, gait_info=False))
        rates.setdefault("vec2_lean", []).append(vector_loop(actions, 2, gait_info=False))
    best = {key: max(values) for key, values in rates.items()}
    bare, bare_reset = best["bare"], best["bare_reset"]
    print(f"steps per run {args.steps}, best of {args.repeats} interleaved runs")
    print(f"bare pybullet loop (never reset)          {bare:9.0f} steps/s")
    print(f"bare pybullet loop (restore when fallen)  {bare_reset:9.0f} steps/s")
    for preset in ("comparative", "proposed"):
        rate = best[preset]
        print(
            f"WalkerEnv {preset:<12s} random actions   {rate:9.0f} steps/s  "
            f"ratio {rate / bare:5.2f} x bare, {rate / bare_reset:5.2f} x bare-with-restore  "
            f"({episodes[preset]} episodes, mean length {args.steps / max(episodes[preset], 1):.0f})"
        )
    one, two = best["vec1"], best["vec2"]
    print(f"SyncVectorEnv x1 (proposed)               {one:9.0f} env steps/s")
    print(f"SyncVectorEnv x2 (proposed)               {two:9.0f} env steps/s  ratio 2/1 {two / one:5.2f}")
    one, two = best["vec1_lean"], best["vec2_lean"]
    print(f"SyncVectorEnv x1 (proposed, gait_info=False) {one:6.0f} env steps/s")
    print(f"SyncVectorEnv x2 (proposed, gait_info=False) {two:6.0f} env steps/s  ratio 2/1 {two / one:5.2f}")


if __name__ == "__main__":
    main()
