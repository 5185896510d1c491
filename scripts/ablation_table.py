"""Issue 14's ablation table, from the records of a sweep with conditions (one row per condition).

Usage: .venv/bin/python scripts/ablation_table.py [--out STEM] SWEEP_FILE
(the records are results/records/<prefix>-<trial id>, written by `planargait sweep ... --records`;
a trial without a record is shown as not run)

Per trial, from its record:
- training (metrics.csv): the env steps to its first episode of the full length, and the mean return
  and steps per episode over the last tenth of its env steps;
- held out (evaluation/episodes.csv): episodes that fall, mean steps, distance and speed, and the
  episodes that walk (the full length, no fall, at least 0.5 m/s; issue 14's test).

Prints Markdown, each cell the seeds' values in order (``a / b``). With --out, writes STEM.json (every
number behind the table) and STEM.png/.svg (steps per episode, return and policy loss against env
steps, mean and spread across seeds per condition).
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from planargait.evaluate.records import record_name
from planargait.layout import RunLayout
from planargait.report.curves import read_metrics
from planargait.sim import MAX_EPISODE_STEPS
from planargait.sweep.spec import load_sweep

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"
WALK_SPEED_MPS = 0.5


def trial_numbers(record: Path, episode_steps: int) -> dict[str, Any]:
    metrics = read_metrics(RunLayout(record).metrics)
    steps, lengths, returns = metrics["env_steps"], metrics["episode_length"], metrics["return"]
    full = np.flatnonzero(lengths >= episode_steps)
    tail = steps >= steps[-1] * 0.9
    with open(RunLayout(record).evaluation.path / "episodes.csv", newline="") as handle:
        episodes = list(csv.DictReader(handle))
    fell = [row["fell"] == "True" for row in episodes]
    walks = [not f and int(row["steps"]) >= episode_steps and float(row["speed_mps"]) >= WALK_SPEED_MPS
             for f, row in zip(fell, episodes)]
    return {
        "record": record.name,
        "env_steps": int(steps[-1]),
        "episodes": int(metrics["episodes"][-1]),
        "first_full_episode_env_steps": int(steps[full[0]]) if full.size else None,
        "final_return": float(np.nanmean(returns[tail])),
        "final_steps_per_episode": float(np.nanmean(lengths[tail])),
        "held_out_episodes": len(episodes),
        "held_out_falls": int(sum(fell)),
        "held_out_walks": int(sum(walks)),
        "held_out_steps_mean": float(np.mean([int(r["steps"]) for r in episodes])),
        "held_out_distance_m": float(np.mean([float(r["distance_m"]) for r in episodes])),
        "held_out_speed_mps": float(np.mean([float(r["speed_mps"]) for r in episodes])),
    }


COLUMNS = [
    ("first 1000-step episode (M env steps)", "first_full_episode_env_steps", lambda v: "never" if v is None else f"{v / 1e6:.2f}"),
    ("return, last tenth", "final_return", lambda v: f"{v:.0f}"),
    ("steps per episode, last tenth", "final_steps_per_episode", lambda v: f"{v:.0f}"),
    ("held out: walk / fall (of 20)", None, None),
    ("held out: distance (m)", "held_out_distance_m", lambda v: f"{v:.1f}"),
    ("held out: speed (m/s)", "held_out_speed_mps", lambda v: f"{v:.2f}"),
]


def markdown(table: dict[str, list[dict[str, Any] | None]]) -> str:
    lines = ["| condition | seeds | " + " | ".join(c[0] for c in COLUMNS) + " |",
             "| --- | --- | " + " | ".join("---" for _ in COLUMNS) + " |"]
    for condition, trials in table.items():
        done = [t for t in trials if t is not None]
        cells = []
        for _, key, fmt in COLUMNS:
            if key is None:
                cells.append(" / ".join(f"{t['held_out_walks']}, {t['held_out_falls']}" for t in done))
            else:
                cells.append(" / ".join(fmt(t[key]) for t in done))
        lines.append(f"| `{condition}` | {len(done)} of {len(trials)} | " + " | ".join(c or "not run" for c in cells) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--records", type=Path, default=RECORDS)
    parser.add_argument("sweep_file", type=Path)
    args = parser.parse_args()
    spec = load_sweep(args.sweep_file)
    if not spec.records_prefix:
        from planargait.errors import InputError

        raise InputError(f"{args.sweep_file} has no [records] prefix; give a sweep whose trials write records")
    table: dict[str, list[dict[str, Any] | None]] = {}
    curves: dict[str, list[dict[str, np.ndarray]]] = {}
    for trial in spec.trials:
        condition = str(trial.params.get("condition", trial.trial_id))
        record = args.records / record_name(spec.records_prefix, trial.trial_id)
        done = RunLayout(record).evaluation.gait.is_file()
        table.setdefault(condition, []).append(trial_numbers(record, trial.config.env.max_episode_steps or MAX_EPISODE_STEPS) if done else None)
        if done:
            curves.setdefault(condition, []).append(read_metrics(RunLayout(record).metrics))
    print(markdown(table))
    if args.out:
        from planargait.atomic import atomic_write_text
        from planargait.report.curves import learning_curves_figure
        from planargait.report.figures import save_figure

        args.out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out.with_suffix(".json"), json.dumps(table, indent=2) + "\n")
        if curves:
            save_figure(learning_curves_figure(curves, x_key="env_steps"), args.out)


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
