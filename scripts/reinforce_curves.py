"""The paper's Figs. 8-9 for REINFORCE records: steps per episode, return and policy loss against episodes.

Usage: .venv/bin/python scripts/reinforce_curves.py --out STEM "LABEL=RECORD[,RECORD...]" ...
(records under results/records/; several records of one label are drawn as mean and spread across seeds)

Writes STEM.png, STEM.svg and STEM.json (per label: the episodes, env steps and mean steps per episode
of every 10th of the run, the numbers behind the figure).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from planargait.atomic import atomic_write_text
from planargait.report.curves import learning_curves_figure, read_metrics
from planargait.report.figures import save_figure

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("groups", nargs="+")
    args = parser.parse_args()
    groups, numbers = {}, {}
    for item in args.groups:
        label, _, names = item.partition("=")
        runs = [read_metrics(RECORDS / name / "metrics.csv") for name in names.split(",")]
        groups[label] = runs
        numbers[label] = [{
            "record": name,
            "episodes": int(run["episodes"][-1]),
            "env_steps": int(run["env_steps"][-1]),
            "steps_per_episode_by_tenth": [float(np.nanmean(part)) for part in np.array_split(run["episode_length"], 10)],
        } for name, run in zip(names.split(","), runs)]
    figure = learning_curves_figure(groups, x_key="episodes")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    save_figure(figure, args.out)
    atomic_write_text(args.out.with_suffix(".json"), json.dumps(numbers, indent=2) + "\n")
    for label, runs in numbers.items():
        for run in runs:
            print(f"{label}: {run['record']}: {run['episodes']} episodes, {run['env_steps']:,} steps; steps per episode "
                  "by tenth: " + " ".join(f"{v:.0f}" for v in run["steps_per_episode_by_tenth"]))


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
