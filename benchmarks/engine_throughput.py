"""Throughput of the walker on MuJoCo against PyBullet, side by side in one run.

Prints control steps per second of ``WalkerEnv`` with random actions (reset on
termination) on each engine, for the ``humanlike`` preset with the training
env's lean info (``gait_info=False``) and with the full gait info, and the
ratio MuJoCo / PyBullet. The engines alternate, R rounds of N steps each, and
each figure is the best round (the host's speed varies between rounds).

Usage: ``python benchmarks/engine_throughput.py [--steps N] [--repeats R]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from env_throughput import env_loop

ENGINES = ("pybullet", "mujoco")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    actions = np.random.default_rng(0).uniform(-1, 1, (args.steps, 6))
    for gait_info in (False, True):
        best = dict.fromkeys(ENGINES, 0.0)
        falls = dict.fromkeys(ENGINES, 0)
        for _ in range(args.repeats):
            for backend in ENGINES:
                rate, count = env_loop(actions, "humanlike", backend=backend, gait_info=gait_info)
                best[backend] = max(best[backend], rate)
                falls[backend] = count
        label = "full gait info" if gait_info else "lean info (training)"
        for backend in ENGINES:
            print(f"{backend:9s} {label:22s} {best[backend]:7.0f} steps/s ({falls[backend]} falls in {args.steps} steps)")
        print(f"mujoco / pybullet, {label}: {best['mujoco'] / best['pybullet']:.2f}x")


if __name__ == "__main__":
    main()
