"""Learning curves of training pipelines side by side, from committed records (results/records/).

Usage: .venv/bin/python scripts/pipeline_curves.py --out docs/results/pipeline_curves \\
           "[PANEL|]LABEL=RECORD[,RECORD...]" ["[PANEL|]LABEL=RECORD,..." ...] [--compare NEW_LABEL:OLD_LABEL ...]

For each label (a pipeline and recipe, its records one per training seed): the
episode return against env steps, mean and range across seeds on a common grid,
and the wall time to the budget; labels with the same PANEL share a plot. Writes
OUT.png and OUT.json (per record: the return at 25, 50, 75 and 100 % of the
budget, each the mean over the rows of the last 5 % before it, steps/s and wall
time; per label: their mean and spread).

``--compare NEW:OLD`` (the full [PANEL|]LABEL of each) asks whether two pipelines'
curves agree within their seed spread: on 20 points (5-100 % of the budget, each
the mean return of the last 5 % of the budget before it), whether the ranges
across seeds overlap, and the difference of the means in units of the larger of
the two across-seed sds. The verdict is "agree" where the ranges overlap at 16 or
more of the 20 points.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

from planargait.errors import InputError

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"
MARKS = (0.25, 0.5, 0.75, 1.0)
COMPARE_POINTS = tuple(np.round(np.linspace(0.05, 1.0, 20), 4))
AGREE_AT = 16  # of the 20 points: the verdict "agree" when the seed ranges overlap at 80 % of the curve or more


def _panel_and_label(key: str) -> tuple[str, str]:
    """``PANEL|LABEL`` as its two parts; a key without ``|`` is a label on the one unnamed panel."""
    panel, sep, label = key.partition("|")
    return (panel, label) if sep else ("", key)


def compare(new: np.ndarray, old: np.ndarray) -> dict:
    """Seed x point return windows of two pipelines: where their ranges overlap, and how far apart the means are."""
    overlap = (new.min(axis=0) <= old.max(axis=0)) & (old.min(axis=0) <= new.max(axis=0))
    spread = np.maximum(new.std(axis=0, ddof=1) if len(new) > 1 else 0.0,
                        old.std(axis=0, ddof=1) if len(old) > 1 else 0.0)
    difference = (new.mean(axis=0) - old.mean(axis=0)) / np.where(spread > 0, spread, np.nan)
    return {"points": [float(p) for p in COMPARE_POINTS], "ranges_overlap": overlap.tolist(),
            "ranges_overlap_at": int(overlap.sum()),
            "mean_difference_in_sd": {"per_point": [None if np.isnan(d) else float(d) for d in difference],
                                      "median": float(np.nanmedian(difference)),
                                      "max_abs": float(np.nanmax(np.abs(difference)))},
            "new_mean": new.mean(axis=0).tolist(), "old_mean": old.mean(axis=0).tolist()}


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
    parser.add_argument("--compare", nargs="*", default=[], help="NEW_LABEL:OLD_LABEL pairs")
    args = parser.parse_args()
    missing = [n for g in args.groups for n in g.partition("=")[2].split(",") if not (RECORDS / n / "metrics.csv").is_file()]
    if missing:
        raise InputError(f"no record {missing[0]} (no {RECORDS / missing[0] / 'metrics.csv'}); name a folder under "
                         "results/records, or make it with scripts/record_run.py")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary: dict[str, dict] = {}
    panels = list(dict.fromkeys(_panel_and_label(g.partition("=")[0])[0] for g in args.groups))
    figure, axes = plt.subplots(1, len(panels), figsize=(7 * len(panels), 4.5), squeeze=False)
    windows: dict[str, np.ndarray] = {}
    for group in args.groups:
        key, _, names = group.partition("=")
        panel, label = _panel_and_label(key)
        axis = axes[0][panels.index(panel)]
        axis.set_title(panel or "Return against env steps")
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
        windows[key] = np.array([[returns[(steps <= f * budget) & (steps > (f - 0.05) * budget)].mean()
                                    for f in COMPARE_POINTS] for steps, returns, _ in curves])
        marks = {m: [r["returns"][m] for r in per_record.values()] for m in per_record[names.split(",")[0]]["returns"]}
        summary[key] = {"records": per_record,
                          "return_mean": {m: float(np.mean(v)) for m, v in marks.items()},
                          "return_min": {m: float(np.min(v)) for m, v in marks.items()},
                          "return_max": {m: float(np.max(v)) for m, v in marks.items()}}
    for axis in axes[0]:
        axis.set_xlabel("env steps")
        axis.set_ylabel("episode return (mean and range across training seeds)")
        axis.legend(fontsize=8)
        axis.grid(alpha=0.3)
    comparisons = {}
    for pair in args.compare:
        new, _, old = pair.partition(":")
        comparisons[pair] = compare(windows[new], windows[old])
        verdict = "agree" if comparisons[pair]["ranges_overlap_at"] >= AGREE_AT else "differ"
        print(f"{new} against {old}: seed ranges overlap at {comparisons[pair]['ranges_overlap_at']} of "
              f"{len(COMPARE_POINTS)} points; mean difference {comparisons[pair]['mean_difference_in_sd']['median']:+.2f} "
              f"sd (median), {comparisons[pair]['mean_difference_in_sd']['max_abs']:.2f} at most: {verdict}")
    summary["comparisons"] = comparisons
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    figure.savefig(args.out.with_suffix(".png"), dpi=120)
    args.out.with_suffix(".json").write_text(json.dumps(summary, indent=2) + "\n")
    for label, data in summary.items():
        if label != "comparisons":
            print(label, {m: round(v, 1) for m, v in data["return_mean"].items()})


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
