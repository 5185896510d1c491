"""Wall-clock time from ``planargait train`` to a walker that meets issue 6's targets.

For each seed: run ``planargait train`` with a checkpoint every ``--checkpoint-s``
seconds (all kept), then evaluate the checkpoints in order, 5 episodes on the
validation reset seeds 100-104 (never the reported 1000-1019), until one meets
every target of issue 6 and walks (cadence and step-time ratio, since a hop or a
skip can meet issue 6's targets: ``planargait.evaluate.targets.HUMANLIKE_WALK_TARGETS``). The time to a walker is the
checkpoint's time since the launch of ``planargait train`` plus the time to
evaluate that checkpoint. The 2-core random-action limit is measured before and
after, in the same run, because the load of other tenants on the host changes.

``--analyze RUN ...`` measures existing runs instead (the time base is then the
run's ``config.toml``, written when training starts, a few seconds after launch).

Usage: python benchmarks/time_to_walker.py --config configs/humanlike_mirror_fast_ppo.toml --seeds 0 1 \\
       --out runs/time-to-walker [--json results.json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import random_limit_steps_per_s

from planargait.pipelines import evaluate
from planargait.evaluate.targets import HUMANLIKE_WALK_TARGETS, unmet_targets
from planargait.learn import TrainConfig
from planargait.layout import checkpoint_step
from planargait.learn.runs import RunDir

VALIDATION_SEED = 100
EPISODES = 5


def train(config: Path, seed: int, out: Path, checkpoint_s: float, extra: list[str]) -> float:
    """Run ``planargait train``; returns the launch time (epoch seconds)."""
    command = [str(Path(sys.executable).with_name("planargait")), "train", "--config", str(config), "--seed", str(seed),
               "--out", str(out), "--set", f"checkpoint_every_s={checkpoint_s}", "--set", "keep_checkpoints=100000"]
    for override in extra:
        command += ["--set", override]
    launched = time.time()
    subprocess.run(command, check=True)
    return launched


def analyze(run: Path, launched: float | None, after_steps: int = 0) -> dict:
    """Evaluate ``run``'s checkpoints in order (those past ``after_steps``) until one meets every target."""
    base = launched if launched is not None else (run / "config.toml").stat().st_mtime
    rows = []
    found = None
    for checkpoint in RunDir(run).checkpoints():
        if checkpoint_step(checkpoint) <= after_steps:
            continue
        with tempfile.TemporaryDirectory() as scratch:
            start = time.perf_counter()
            evaluation = evaluate(checkpoint, out=Path(scratch) / "evaluation", episodes=EPISODES,
                                  seed=VALIDATION_SEED, figures=False)
            eval_s = time.perf_counter() - start
        summary = evaluation.summary
        unmet = unmet_targets(summary, HUMANLIKE_WALK_TARGETS)
        row = {"checkpoint": checkpoint.name, "train_s": checkpoint.stat().st_mtime - base, "eval_s": eval_s,
               "unmet": unmet, "cadence_spm": summary.get("cadence_spm"),
               "step_time_ratio": summary.get("symmetry", {}).get("step_time_ratio"),
               "duty_factor": summary.get("duty_factor"), "speed_mps": summary.get("speed_mps"),
               "falls": summary.get("falls")}
        rows.append(row)
        print(f"  {checkpoint.name}: {row['train_s']:7.0f} s trained, {eval_s:4.0f} s to evaluate, "
              f"unmet: {', '.join(unmet) or 'none'}", flush=True)
        if not unmet:
            found = row
            break
    return {"run": str(run), "checkpoints": rows,
            "time_to_walker_s": None if found is None else found["train_s"] + found["eval_s"],
            "walker_checkpoint": None if found is None else found["checkpoint"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", type=Path, default=Path("configs/humanlike_mirror_fast_ppo.toml"))
    parser.add_argument("--seeds", type=int, nargs="*", default=[0, 1])
    parser.add_argument("--out", type=Path, default=Path("runs/time-to-walker"))
    parser.add_argument("--checkpoint-s", type=float, default=60.0)
    parser.add_argument("--set", dest="overrides", action="append", default=[], help="extra config overrides")
    parser.add_argument("--analyze", type=Path, nargs="*", default=None, help="existing runs to measure")
    parser.add_argument("--after", type=int, default=0,
                        help="skip the checkpoints up to this many env steps (measured before: a seed gives the "
                             "same run on the same pipeline)")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    limit_before = random_limit_steps_per_s(TrainConfig(algo="ppo"), 4000)
    results = []
    if args.analyze is not None:
        for run in args.analyze:
            print(run, flush=True)
            results.append(analyze(run, None, args.after))
    else:
        for seed in args.seeds:
            run = args.out / f"s{seed}"
            launched = train(args.config, seed, run, args.checkpoint_s, args.overrides)
            print(run, flush=True)
            results.append(analyze(run, launched, args.after))
    limit_after = random_limit_steps_per_s(TrainConfig(algo="ppo"), 4000)
    print(f"2-core random-action limit: {limit_before:.0f} steps/s before, {limit_after:.0f} after")
    for result in results:
        minutes = result["time_to_walker_s"]
        print(f"{result['run']}: " + ("no checkpoint met every target" if minutes is None else
                                      f"{minutes / 60:.1f} min to a walker ({result['walker_checkpoint']})"))
    if args.json:
        args.json.write_text(json.dumps({"limit_before": limit_before, "limit_after": limit_after,
                                         "runs": results}, indent=2) + "\n")


if __name__ == "__main__":
    main()
