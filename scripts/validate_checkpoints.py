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
The same choice ends a recipe with a [choose] table (planargait train --recipe).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from planargait.errors import InputError
from planargait.pipelines.selection import check_validation_settings, select_checkpoint, validate_checkpoints


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--targets", default="kinematics", help="the targets to choose by: kinematics, walk, humanlike")
    parser.add_argument("--every", type=int, default=1, help="evaluate each K-th checkpoint, the newest always")
    parser.add_argument("--select", type=Path, default=None, help="make this folder a run of the chosen checkpoint")
    args = parser.parse_args()
    check_validation_settings(args.seed, args.episodes, args.targets, args.every)
    if args.select is not None and args.select.exists():
        raise InputError(f"{args.select} exists; give a new folder to --select")
    validation = validate_checkpoints(args.run, args.seed, args.episodes, args.targets, args.every)
    for row in validation.rows:
        print(f"{'*' if row is validation.best else ' '} {row['env_steps']:>9}  missed {row['targets_missed']:>2}  falls "
              f"{row['falls']:>2}  rms {row['mean_waveform_rms_deg']:6.2f} (worst {row['worst_waveform_rms_deg']})  pv3 "
              f"{row['worst_pv3_percent']}  thigh at 60 % {row['thigh_at_60pct_deg']}  torso "
              f"{row['torso_pitch_min_deg']}..{row['torso_pitch_max_deg']}  {row['missed']}")
    print(f"chosen: {validation.best['checkpoint']} ({validation.path})")
    if args.select is not None:
        steps = select_checkpoint(args.run, validation, args.select)
        print(f"{args.select}: a run of {validation.best['checkpoint']} ({steps} env steps)")


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
