"""Share of training wall time spent writing checkpoints at the default interval.

For each learner, a short run measures the time one checkpoint takes to write
(model, optimisers, normaliser, random streams, counters, config; SAC with its
full 300,000-transition replay buffer, the Zoo size), and the share is that time
over the default interval (``checkpoint_every_s`` = 120 s) plus itself.
Target: <= 2 %.

Run: .venv/bin/python benchmarks/checkpoint_cost.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from planargait.learn import TrainConfig, train
from planargait.learn.config import apply_overrides
from planargait.learn.runs import RunDir

REPEATS = 3


def checkpoint_seconds(config: TrainConfig, folder: Path) -> tuple[float, float]:
    """(seconds per checkpoint write, checkpoint size in MB), best of REPEATS writes of the real state."""
    from planargait.learn.runs import read_checkpoint

    train(config, out=folder)
    run = RunDir(folder)
    path = run.checkpoints()[-1]
    state = read_checkpoint(path)
    best = float("inf")
    for index in range(REPEATS):
        start = time.perf_counter()
        written = run.save_checkpoint(state, 10**9 + index, keep=2)
        best = min(best, time.perf_counter() - start)
    return best, written.stat().st_size / 1e6


def main() -> None:
    interval = TrainConfig().checkpoint_every_s
    cases = {
        "reinforce": TrainConfig(algo="reinforce", episodes=2),
        "ppo": apply_overrides(TrainConfig(algo="ppo", steps=256, envs=2), ["ppo.n_steps=128", "ppo.n_epochs=1"]),
        "sac (300k buffer)": apply_overrides(TrainConfig(algo="sac", steps=200, envs=1),
                                             ["sac.learning_starts=100", "sac.train_freq=50", "sac.gradient_steps=1"]),
    }
    print(f"default checkpoint interval: {interval:.0f} s")
    with tempfile.TemporaryDirectory() as tmp:
        for name, config in cases.items():
            config.checkpoint_every_s = 1e9
            seconds, size_mb = checkpoint_seconds(config, Path(tmp) / name.split()[0])
            share = seconds / (interval + seconds) * 100
            print(f"{name:18s} checkpoint {size_mb:7.1f} MB in {seconds:6.3f} s -> {share:5.2f} % of wall time "
                  "(target <= 2 %)")


if __name__ == "__main__":
    main()
