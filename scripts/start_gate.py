"""Judge one checkpoint of a run as the start gate judges a start (issue 15's screens of single starts).

Usage: .venv/bin/python scripts/start_gate.py RUN CHECKPOINT [--seed 500] [--episodes 5]

A run with ``starts`` > 1 judges each start at ``start_steps`` (planargait.learn.trainer): the mean forward
speed and distance of its training episodes over the last tenth of those steps, then the worst waveform
RMS (deg) and the worse leg's PV3 (%) of the policy over EPISODES deterministic episodes from reset seed
SEED (the validation seeds 500-504 by default, the recipes' start_gait_seed and start_gait_episodes), and
the thigh's elevation at 60 % of the cycle (deg, mean of legs; the human's is -13).
This reads the same measures at any checkpoint of any run (RUN/checkpoints/CHECKPOINT, its env steps in
the name): a start trained on its own (``planargait train --seed <the start's seed> --set starts=1``) is
the start up to that step, so one start can be screened without the ones before it. It prints one CSV
row (with --header, the column names first).
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from planargait.errors import InputError
from planargait.evaluate.records import refuse_held_out_seeds
from planargait.layout import checkpoint_step

COLUMNS = ("run", "checkpoint", "env_steps", "seed", "speed_mps", "distance_m", "worst_waveform_rms_deg",
           "worse_pv3_percent", "thigh_at_60pct_deg")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path)
    parser.add_argument("checkpoint", help="a file name in RUN/checkpoints, e.g. ckpt_000000800000.safetensors")
    parser.add_argument("--seed", type=int, default=500)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--header", action="store_true", help="print the column names first")
    args = parser.parse_args()
    refuse_held_out_seeds(args.seed, args.episodes, "judge on others (default 500-504)")
    path = args.run / "checkpoints" / args.checkpoint
    try:
        steps = checkpoint_step(path)
    except ValueError:
        steps = None
    if steps is None or not path.is_file():
        raise InputError(f"{path}: no such checkpoint; give a file name from {args.run / 'checkpoints'}")
    import torch

    from planargait.learn.policy import load_policy
    from planargait.learn.rollout import gait_gate_measures
    from planargait.learn.runs import RunDir
    from planargait.learn.trainer import start_travel

    torch.set_num_threads(1)
    run = RunDir(args.run)
    config = run.load_config()
    distance, speed = start_travel(run, steps, config.env.control_dt)
    gate = gait_gate_measures(load_policy(path), config, args.seed, args.episodes)
    writer = csv.writer(sys.stdout, lineterminator="\n")
    if args.header:
        writer.writerow(COLUMNS)
    writer.writerow([args.run, args.checkpoint, steps, config.seed, round(speed, 3), round(distance, 2),
                     round(gate["waveform_rms_deg"], 2), round(gate["pv3_percent"], 2),
                     round(gate["thigh_at_60pct_deg"], 2)])


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
