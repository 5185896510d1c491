"""Evaluate every checkpoint of a run on validation reset seeds, and choose the most human one (issue 15).

Usage: .venv/bin/python scripts/validate_checkpoints.py RUN [--seed 100] [--episodes 10] [--targets kinematics]
                                                         [--every 1] [--select OUT]

Each checkpoint in RUN/checkpoints (with --every K, each K-th, counted back from the newest) is evaluated
on the reset seeds SEED..SEED+EPISODES-1 (by default 100-109: validation seeds, never the held-out
1000-1019 that records report) into
RUN/validation-SEED-EPISODES/<checkpoint>/, reused when it is there. RUN/validation-SEED-EPISODES/
validation.csv gets one row per checkpoint: its env steps, the targets it misses (--targets: kinematics,
issue 15's, the default; walk, issue 6's and a walk's; humanlike, issue 6's alone: the sets of
planargait.evaluate.targets.TARGET_SETS), its falls, its mean waveform RMS, and how its gait moves along
training: its speed, the start gate's two measures (the worst segment's and leg's waveform RMS, the worse
leg's PV3), the cycle-mean thigh elevation at 60 % of the cycle, over both legs (the human's is -13 deg,
still behind the hip before toe off; a walker that swings early has it ahead) and the torso's min and max
pitch, the means of each episode's, as the torso target reads them. The chosen checkpoint
misses the fewest targets, then falls least, then has the lowest mean RMS
(planargait.evaluate.targets.target_rank); of equals, the later. With --select OUT, OUT becomes a run
folder of it (as scripts/select_checkpoint.py makes), for scripts/record_run.py OUT NAME.
"""

from __future__ import annotations

import argparse
import csv
import io
import math
from pathlib import Path

from planargait.atomic import atomic_write_text
from planargait.errors import InputError
from planargait.evaluate.records import refuse_held_out_seeds
from planargait.evaluate.targets import TARGET_SETS, target_rank, torso_pitch_reading, unmet_targets
from planargait.gait.report import GaitReport
from planargait.layout import EvaluationLayout, checkpoint_step
from planargait.learn.rollout import worst_pv3_percent, worst_waveform_rms_deg
from planargait.learn.runs import RunDir, checkpoint_as_run


def _rounded(value: float | None) -> float | str:
    return "" if value is None or not math.isfinite(value) else round(value, 2)


def gait_along_training(summary: GaitReport) -> dict[str, float | str]:
    """The columns that follow a gait along training: speed, the start gate's measures, the thigh at 60 %,
    the torso's pitch range (episode means of each episode's min and max, as the torso target reads them)."""
    thighs = [leg.waveform_deg["thigh"][60] for leg in summary.legs.values() if leg.waveform_deg]
    return {"speed_mps": _rounded(summary.speed_mps),
            "worst_waveform_rms_deg": _rounded(worst_waveform_rms_deg([summary])),
            "worst_pv3_percent": _rounded(worst_pv3_percent([summary])),
            "thigh_at_60pct_deg": _rounded(sum(thighs) / len(thighs) if thighs else None),
            **dict(zip(("torso_pitch_min_deg", "torso_pitch_max_deg"), map(_rounded, torso_pitch_reading(summary))))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--targets", default="kinematics", help=f"the targets to choose by: {', '.join(TARGET_SETS)}")
    parser.add_argument("--every", type=int, default=1, help="evaluate each K-th checkpoint, the newest always")
    parser.add_argument("--select", type=Path, default=None, help="make this folder a run of the chosen checkpoint")
    args = parser.parse_args()
    refuse_held_out_seeds(args.seed, args.episodes, "validate on others (default 100-109)")
    if args.targets not in TARGET_SETS:
        raise InputError(f"--targets {args.targets}: no such set of targets; give one of {', '.join(TARGET_SETS)}")
    targets = TARGET_SETS[args.targets]
    if args.every < 1:
        raise InputError(f"--every {args.every}: give a whole number of 1 or more (1 evaluates every checkpoint)")
    if args.select is not None and args.select.exists():
        raise InputError(f"{args.select} exists; give a new folder to --select")
    checkpoints = RunDir(args.run).checkpoints() if args.run.is_dir() else []
    if not checkpoints:
        raise InputError(f"{args.run}: no checkpoints (RUN/checkpoints/ckpt_*.safetensors); give a training run's folder")
    checkpoints = checkpoints[::-1][::args.every][::-1]
    from rich.progress import track

    from planargait.pipelines import evaluate

    folder = args.run / f"validation-{args.seed}-{args.episodes}"
    rows = []
    for checkpoint in track(checkpoints, description=f"validating {len(checkpoints)} checkpoints"):
        out = folder / checkpoint.stem
        if not EvaluationLayout(out).is_evaluation():
            evaluate(checkpoint, out=out, episodes=args.episodes, seed=args.seed, figures=False)
        summary = GaitReport.load(EvaluationLayout(out).gait)  # parsed once for the rank and the names
        missed, falls, mean_rms = target_rank(summary, targets)
        rows.append({"env_steps": checkpoint_step(checkpoint), "checkpoint": checkpoint.name, "targets_missed": missed,
                     "falls": falls, "mean_waveform_rms_deg": round(mean_rms, 2),
                     "missed": " ".join(unmet_targets(summary, targets)), **gait_along_training(summary)})
    best = min(reversed(rows), key=lambda row: (row["targets_missed"], row["falls"], row["mean_waveform_rms_deg"]))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=[*rows[0], "chosen"], lineterminator="\n")
    writer.writeheader()
    writer.writerows({**row, "chosen": row is best} for row in rows)
    atomic_write_text(folder / "validation.csv", buffer.getvalue())
    for row in rows:
        print(f"{'*' if row is best else ' '} {row['env_steps']:>9}  missed {row['targets_missed']:>2}  falls "
              f"{row['falls']:>2}  rms {row['mean_waveform_rms_deg']:6.2f} (worst {row['worst_waveform_rms_deg']})  pv3 "
              f"{row['worst_pv3_percent']}  thigh at 60 % {row['thigh_at_60pct_deg']}  torso "
              f"{row['torso_pitch_min_deg']}..{row['torso_pitch_max_deg']}  {row['missed']}")
    print(f"chosen: {best['checkpoint']} ({folder / 'validation.csv'})")
    if args.select is not None:
        steps = checkpoint_as_run(args.run, args.run / "checkpoints" / best["checkpoint"], args.select,
                                  selection=buffer.getvalue())
        print(f"{args.select}: a run of {best['checkpoint']} ({steps} env steps)")


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
