"""REINFORCE collection env steps/s: in-process ``collect_episodes`` against an EnvPool, side by side.

For short episodes (falls, early training) and 1000-step episodes (no
termination), with ``--envs`` episodes per batch, prints env steps/s of
collection alone (the policy sampling included, the update left out) for
``collect_episodes`` on a list of envs and ``collect_episodes_pool`` on an
EnvPool of one worker plus a block here (spinning, and blocking), as ratios to
the 2-core random-action limit measured right before each row (target >= 0.7x).

Usage: ``python benchmarks/reinforce_pipeline.py [--envs N ...] [--seconds S]``
"""

from __future__ import annotations

import argparse
import time

import torch

from ppo_pipeline import random_limit_steps_per_s

from planargait.learn import TrainConfig
from planargait.learn.reinforce import Reinforce
from planargait.learn.environments import TrainingEnvFactory, episode_seed, make_training_env
from planargait.learn.reinforce import collect_episodes
from planargait.learn.reinforce import collect_episodes_pool
from planargait.learn.vecenv import EnvPool


def collect_rate(config: TrainConfig, how: str, envs: int, seconds: float) -> float:
    """Env steps/s of whole batches of ``envs`` episodes for about ``seconds``."""
    learner = Reinforce(22, 6, config.reinforce, seed=0)
    if how == "inproc":
        pool, plain = None, [make_training_env(config) for _ in range(envs)]
    else:
        plain = []
        pool = EnvPool([TrainingEnvFactory(config) for _ in range(envs)], n_workers=1,
                       spin_s=0.0 if how == "pool_block" else 0.05)
    steps, batch = 0, 0

    def collect(seeds: list[int]):
        return collect_episodes(plain, learner, seeds) if pool is None else collect_episodes_pool(pool, learner, seeds)

    try:
        collect([10**6 + k for k in range(envs)])  # warm-up: the workers build their envs at the first command
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            seeds = [episode_seed(config.seed, batch * envs + k) for k in range(envs)]
            episodes = collect(seeds)
            steps += sum(e.length for e in episodes)
            batch += 1
        return steps / (time.perf_counter() - start)
    finally:
        if pool is not None:
            pool.close()
        for env in plain:
            env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", type=int, nargs="*", default=[2, 8])
    parser.add_argument("--seconds", type=float, default=4.0, help="per measurement")
    parser.add_argument("--random-steps", type=int, default=4000)
    args = parser.parse_args()
    torch.set_num_threads(1)
    lengths = {"short": TrainConfig(algo="reinforce"),
               "1000-step": TrainConfig(algo="reinforce", env={"terminate_when_unhealthy": False})}
    print(f"{'episodes':10s} {'envs':>4s} {'limit':>6s} " + " ".join(f"{h:>18s}" for h in ("inproc", "pool", "pool_block")))
    for name, config in lengths.items():
        for envs in args.envs:
            limit = random_limit_steps_per_s(config, args.random_steps)
            rates = [collect_rate(config, how, envs, args.seconds) for how in ("inproc", "pool", "pool_block")]
            cells = " ".join(f"{r:7.0f} = {r / limit:4.2f}x   " for r in rates)
            print(f"{name:10s} {envs:4d} {limit:6.0f} {cells}", flush=True)


if __name__ == "__main__":
    main()
