"""SAC (the Zoo's settings in planargait) cost per gradient step, and the env steps/s it allows.

SAC's Zoo settings take one gradient step (batch 256, actor and two critics of
400-300) per env step (``train_freq 64``, ``gradient_steps 64``), so its env
steps/s is at most 1 / (seconds per gradient step), whatever the vector env.

Usage: ``python benchmarks/sac_gradient_cost.py [--threads T ...] [--steps N]``
"""

from __future__ import annotations

import argparse
import time

import torch

from planargait.learn import TrainConfig
from planargait.learn.config import apply_overrides
from planargait.learn.sb3 import build_model, build_vec_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, nargs="*", default=[1])
    parser.add_argument("--steps", type=int, default=64, help="gradient steps timed")
    args = parser.parse_args()
    for threads in args.threads:
        torch.set_num_threads(threads)
        config = apply_overrides(TrainConfig(algo="sac", envs=1), ["sac.learning_starts=1000"])
        venv = build_vec_env(config)
        model = build_model(config, venv)
        model.learn(total_timesteps=1064, progress_bar=False)  # 1000 random steps in the buffer, one training
        start = time.perf_counter()
        model.train(gradient_steps=args.steps, batch_size=config.sac.batch_size)
        per_step_s = (time.perf_counter() - start) / args.steps
        ratio = config.sac.gradient_steps / config.sac.train_freq
        print(f"torch {threads} thread(s): {per_step_s * 1e3:.1f} ms per gradient step => at most "
              f"{1 / (per_step_s * ratio):.0f} env steps/s at {ratio:g} gradient steps per env step; "
              f"300 env steps/s needs <= {1 / (300 * per_step_s):.2f} gradient steps per env step", flush=True)
        venv.close()


if __name__ == "__main__":
    main()
