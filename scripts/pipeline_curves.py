"""Learning curves of training pipelines side by side, from committed records (results/records/).

Usage: .venv/bin/python scripts/pipeline_curves.py --out docs/results/pipeline_curves \\
           "LABEL=RECORD[,RECORD...]" ["LABEL=RECORD,..." ...]

For each label (a pipeline and recipe, its records one per training seed): the
episode return against env steps, mean and range across seeds on a common grid,
and the wall time to the budget. Writes OUT.png and OUT.json (per record: the
return at 25, 50, 75 and 100 % of the budget, each the mean over the rows of the
last 5 % before it, steps/s and wall time; per label: their mean and spread).
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"
MARKS = (0.25, 0.5, 0.75, 1.0)


def read_curve(name: str) -> tuple[np.ndarray, np.ndarray, float]:
    with open(RECORDS / name / "metrics.csv", newline="") as handle:
        rows = [r for r in csv.DictReader(handle) if r["return"] not in ("", "nan")]
    steps = np.array([float(r["env_steps"]) for r in rows])
    returns = np.array([float(r["return"]) for r in rows])
    wall = float(rows[-1]["wall_time_s"]) if rows and rows[-1]["wall_time_s"] else float("nan")
    return steps, returns, wall


def returns_at(steps: np.ndarray, returns: np.ndarray, budget: float) -> dict[str, float]:
    marks = {}
    for mark in MARKS:
        window = (steps <= mark * budget) & (steps > (mark - 0.05) * budget)
        marks[f"{int(mark * 100)}%"] = float(returns[window].mean()) if window.any() else float("nan")
    return marks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("groups", nargs="+", help="LABEL=RECORD[,RECORD...]")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary: dict[str, dict] = {}
    figure, axis = plt.subplots(figsize=(8, 4.5))
    for group in args.groups:
        label, _, names = group.partition("=")
        curves = [read_curve(n) for n in names.split(",")]
        budget = max(c[0][-1] for c in curves)
        grid = np.linspace(budget * 0.02, budget, 200)
        interpolated = np.array([np.interp(grid, s, r) for s, r, _ in curves])
        line = axis.plot(grid, interpolated.mean(axis=0), label=f"{label} ({len(curves)} seed{'s' if len(curves) != 1 else ''})")[0]
        axis.fill_between(grid, interpolated.min(axis=0), interpolated.max(axis=0), alpha=0.2, color=line.get_color())
        per_record = {}
        for name, (steps, returns, wall) in zip(names.split(","), curves):
            per_record[name] = {"returns": returns_at(steps, returns, budget), "env_steps": float(steps[-1]),
                                "wall_time_s": wall, "steps_per_s": float(steps[-1] / wall) if wall else None}
        marks = {m: [r["returns"][m] for r in per_record.values()] for m in per_record[names.split(",")[0]]["returns"]}
        summary[label] = {"records": per_record,
                          "return_mean": {m: float(np.mean(v)) for m, v in marks.items()},
                          "return_min": {m: float(np.min(v)) for m, v in marks.items()},
                          "return_max": {m: float(np.max(v)) for m, v in marks.items()}}
    axis.set_xlabel("env steps")
    axis.set_ylabel("episode return")
    axis.set_title("Return against env steps: mean and range across training seeds")
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    figure.savefig(args.out.with_suffix(".png"), dpi=120)
    args.out.with_suffix(".json").write_text(json.dumps(summary, indent=2) + "\n")
    for label, data in summary.items():
        print(label, {m: round(v, 1) for m, v in data["return_mean"].items()})


if __name__ == "__main__":
    main()
