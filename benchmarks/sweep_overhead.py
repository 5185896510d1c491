"""Wall time of a smoke sweep on local Ray against the same trials one after another in one process.

Runs the --smoke scale of sweeps/paper.toml (2 presets x 2 seeds, PPO) twice:
on Ray Tune with 2 CPUs (Ray start-up and shutdown included), and sequentially
in this process (the same train + evaluate per trial). Prints both and the
ratio. Target on 2 CPUs: <= 0.7x. Run on a quiet machine.

Run: .venv/bin/python benchmarks/sweep_overhead.py [SWEEP_FILE]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import torch

from planargait.sweep.runner import run_sweep, run_trial
from planargait.sweep.spec import load_sweep


def sequential(spec, folder: Path) -> float:
    torch.set_num_threads(1)
    start = time.perf_counter()
    for trial in spec.trials:
        run_trial({"trial": {"id": trial.trial_id, "config": trial.config.to_dict(),
                             "run_dir": str(folder / trial.trial_id), "episodes": spec.eval_episodes,
                             "eval_seed": spec.eval_seed}})
    return time.perf_counter() - start


def main() -> None:
    sweep_file = sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).parent.parent / "sweeps" / "paper.toml")
    spec = load_sweep(sweep_file, smoke=True)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = run_sweep(spec, Path(tmp) / "ray", cpus=2)
        on_ray = time.perf_counter() - start
        one_by_one = sequential(spec, Path(tmp) / "sequential")
    print(f"{len(spec.trials)} smoke trials of {sweep_file}")
    print(f"Ray Tune, 2 CPUs (start-up included): {on_ray:7.1f} s ({len(result.failed)} failed)")
    print(f"one after another in one process:     {one_by_one:7.1f} s")
    print(f"ratio: {on_ray / one_by_one:.2f}x (target <= 0.7x)")


if __name__ == "__main__":
    main()
