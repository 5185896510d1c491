"""Training throughput of each learner against stepping the same env with random actions.

Prints env steps/s while training (reinforce, ppo, sac) as a ratio to a loop
that steps the same walker with random actions, measured in the same run, and
the wall time per 1,000 REINFORCE episodes with what the paper's 500,000 would
cost here. Targets: reinforce >= 0.7x of one core, with the paper's one update
per episode and with 8 episodes per update, in this process or with 4 of the 8
stepped in a worker process (vec_env = shared). PPO is also given against the
2-core random-action limit (two processes stepping the walker with random
actions, measured in the same run): target >= 0.4x, for the Zoo settings
(DummyVecEnv, 4 envs, minibatch 128 x 20 epochs) and for the pipeline of
configs/humanlike_mirror_fast_ppo.toml (vec_env = shared: one worker process and
16 of 32 envs here, rollouts of 128 steps, minibatch 512 x 5 epochs on 2 torch
threads, fused Adam). The 2-core limit is measured right before and right after
the fast run and averaged, because other tenants of the host move it by up to 30 %
within a minute.

Run on a quiet machine (pause background training: kill -STOP / -CONT):
.venv/bin/python benchmarks/train_throughput.py [--steps N]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from common import random_limit_steps_per_s

from planargait.learn import TrainConfig, train
from planargait.learn.config import PAPER_EPISODES, apply_overrides, load_config_file
from planargait.learn.environments import make_env


def random_steps_per_s(config: TrainConfig, steps: int) -> float:
    env = make_env(config, gait_info=False)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        if terminated or truncated:
            env.reset()
    rate = steps / (time.perf_counter() - start)
    env.close()
    return rate


def training_steps_per_s(config: TrainConfig, folder: Path) -> tuple[float, dict]:
    """Env steps per second while training: between the first and last metrics rows
    (so simulator start-up and the final checkpoint are left out)."""
    from planargait.report.curves import read_metrics

    result = train(config, out=folder)
    metrics = read_metrics(folder / "metrics.csv")
    steps = metrics["env_steps"][-1] - metrics["env_steps"][0]
    seconds = metrics["wall_time_s"][-1] - metrics["wall_time_s"][0]
    return steps / seconds, result.counters


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=20_000, help="env steps per measurement")
    parser.add_argument("--only", choices=("all", "reinforce"), default="all",
                        help="reinforce: only the REINFORCE rows (a minute or two)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    base = TrainConfig(preset="proposed")
    random_rate = random_steps_per_s(base, args.steps)
    # Most steps of a long run are in long episodes; a walker that never terminates
    # gives 1000-step episodes from the start, so the per-update cost is amortised
    # as it is later in training.
    long = TrainConfig(preset="proposed", env={"terminate_when_unhealthy": False})
    random_long = random_steps_per_s(long, args.steps)
    with tempfile.TemporaryDirectory() as tmp:
        reinforce_rate, counters = training_steps_per_s(
            TrainConfig(algo="reinforce", episodes=300, checkpoint_every_s=1e9), Path(tmp) / "reinforce")
        per_episode_s = counters["env_steps"] / reinforce_rate / counters["episodes"]
        batched_rate, _ = training_steps_per_s(
            TrainConfig(algo="reinforce", episodes=800, envs=8, checkpoint_every_s=1e9), Path(tmp) / "reinforce8")
        long_rate, _ = training_steps_per_s(
            TrainConfig(algo="reinforce", episodes=max(args.steps // 1000, 4), envs=1, checkpoint_every_s=1e9,
                        env={"terminate_when_unhealthy": False}), Path(tmp) / "reinforce_long")
        # The 8 episodes of an update stepped 4 here and 4 in a worker process (vec_env = shared).
        pooled = dict(envs=8, vec_env="shared", vec_workers=1, vec_main_envs=4, checkpoint_every_s=1e9)
        pooled_rate, _ = training_steps_per_s(
            TrainConfig(algo="reinforce", episodes=800, **pooled), Path(tmp) / "reinforce8_shared")
        pooled_long_rate, _ = training_steps_per_s(
            # Four updates of 8: the rate is taken between the first and last rows, and with two
            # updates (16 episodes, before session 6) that was a single update.
            TrainConfig(algo="reinforce", episodes=max(args.steps // 1000, 32), **pooled,
                        env={"terminate_when_unhealthy": False}), Path(tmp) / "reinforce8_shared_long")
        if args.only == "reinforce":
            _print_reinforce(random_rate, random_long, reinforce_rate, batched_rate, long_rate, pooled_rate,
                             pooled_long_rate)
            return
        ppo_rate, _ = training_steps_per_s(
            TrainConfig(algo="ppo", steps=args.steps, envs=4, checkpoint_every_s=1e9), Path(tmp) / "ppo")
        fast = apply_overrides(
            load_config_file(Path(__file__).resolve().parents[1] / "configs" / "humanlike_mirror_fast_ppo.toml"),
            [f"steps={max(args.steps, 16 * 128 * 32)}", "checkpoint_every_s=1e9"])
        limit_steps = max(args.steps // 4, 2000)
        limit_before = random_limit_steps_per_s(fast, limit_steps)
        fast_rate, _ = training_steps_per_s(fast, Path(tmp) / "ppo_fast")
        limit_after = random_limit_steps_per_s(fast, limit_steps)
        two_core = (limit_before + limit_after) / 2
        sac = apply_overrides(TrainConfig(algo="sac", steps=args.steps // 4, envs=1, checkpoint_every_s=1e9),
                              [f"sac.learning_starts={args.steps // 16}"])
        sac_rate, _ = training_steps_per_s(sac, Path(tmp) / "sac")
    print(f"random actions, one env:                     {random_rate:8.0f} steps/s (episodes end at falls)")
    print(f"random actions, one env, 1000-step episodes:  {random_long:8.0f} steps/s")
    print(f"random actions, 2 processes (2-core limit):   {two_core:8.0f} steps/s "
          f"({limit_before:.0f} before the fast run, {limit_after:.0f} after)")
    rows = (
        ("reinforce, short episodes, 1 per update (paper)", reinforce_rate, random_rate, 0.7),
        ("reinforce, short episodes, 8 per update", batched_rate, random_rate, 0.7),
        ("reinforce, 1000-step episodes, 1 per update", long_rate, random_long, 0.7),
        ("reinforce, short episodes, 8 per update, shared", pooled_rate, random_rate, 0.7),
        ("reinforce, 1000-step episodes, 8 per update, shared", pooled_long_rate, random_long, 0.7),
        ("ppo, Zoo settings (4 envs)", ppo_rate, random_rate, None),
        ("sac, Zoo settings", sac_rate, random_rate, None),
    )
    for name, rate, reference, target in rows:
        goal = f"(target >= {target}x)" if target else ""
        print(f"{name:52s} {rate:8.0f} steps/s = {rate / reference:5.2f}x {goal}")
    for name, rate in (("ppo, Zoo settings (4 envs)", ppo_rate), ("ppo, fast pipeline (humanlike_mirror_fast)", fast_rate)):
        print(f"{name:52s} {rate:8.0f} steps/s = {rate / two_core:5.2f}x of the 2-core limit (target >= 0.4x)")
    mean_length = counters["env_steps"] / counters["episodes"]
    print(f"reinforce: {per_episode_s * 1000:.0f} s per 1,000 episodes at a mean episode length of "
          f"{mean_length:.0f} steps (early training, falls are quick)")
    full = PAPER_EPISODES * 1000 / long_rate
    print(f"the paper's {PAPER_EPISODES:,} episodes at 1000 steps each would take {full / 3600:.0f} h "
          f"({full / 86400:.1f} days) on one core here")


def _print_reinforce(random_rate, random_long, reinforce_rate, batched_rate, long_rate, pooled_rate,
                     pooled_long_rate) -> None:
    print(f"random actions, one env:                     {random_rate:8.0f} steps/s (episodes end at falls)")
    print(f"random actions, one env, 1000-step episodes:  {random_long:8.0f} steps/s")
    for name, rate, reference in (
        ("reinforce, short episodes, 1 per update (paper)", reinforce_rate, random_rate),
        ("reinforce, short episodes, 8 per update", batched_rate, random_rate),
        ("reinforce, 1000-step episodes, 1 per update", long_rate, random_long),
        ("reinforce, short episodes, 8 per update, shared", pooled_rate, random_rate),
        ("reinforce, 1000-step episodes, 8 per update, shared", pooled_long_rate, random_long),
    ):
        print(f"{name:52s} {rate:8.0f} steps/s = {rate / reference:5.2f}x (target >= 0.7x)")


if __name__ == "__main__":  # worker processes (forkserver) import this file
    main()
