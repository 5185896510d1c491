"""Sweep results: ``results.csv`` (one row per trial), ``summary.md`` and ``summary.png`` per condition."""

from __future__ import annotations

import csv
import io
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from planargait.atomic import atomic_path, atomic_write_text

LEG_METRICS = ("pv1", "pv2", "pv3", "u3t", "eps_mean", "heel_strike_ratio", "toe_off_ratio", "flat_foot_ratio",
               "hs_spread_deg", "to_spread_deg", "duty_factor", "cycles")
GAIT_METRICS = ("return_mean", "steps", "falls", "fall_rate", "speed_mps", "distance_m", "cadence_spm",
                "step_length_m", "duty_factor", "cost_of_transport", "pv1_diff", "step_time_ratio", "step_length_ratio")
SUMMARY_METRICS = (
    ("pv3_left", "PV3 left (%)"), ("pv3_right", "PV3 right (%)"), ("pv1_diff", "PV1 asymmetry L−R"),
    ("heel_strike_ratio_left", "heel-strike ratio L"), ("heel_strike_ratio_right", "heel-strike ratio R"),
    ("toe_off_ratio_left", "toe-off ratio L"), ("toe_off_ratio_right", "toe-off ratio R"),
    ("speed_mps", "speed (m/s)"), ("duty_factor", "duty factor"), ("falls", "falls"),
)


def flatten_gait(summary: dict[str, Any]) -> dict[str, Any]:
    """The SPEC 2.4 measures of an aggregated gait report as flat columns."""
    row: dict[str, Any] = {}
    for key in GAIT_METRICS:
        if key in ("pv1_diff", "step_time_ratio", "step_length_ratio"):
            row[key] = summary.get("symmetry", {}).get(key)
        else:
            row[key] = summary.get(key)
    for leg in ("left", "right"):
        data = summary.get("legs", {}).get(leg, {})
        pv = data.get("pv") or [None, None, None]
        for index, name in enumerate(("pv1", "pv2", "pv3")):
            row[f"{name}_{leg}"] = pv[index]
        for key in LEG_METRICS[3:]:
            row[f"{key}_{leg}"] = data.get(key)
    return row


def columns(swept: list[str]) -> list[str]:
    leg_columns = [f"{k}_{leg}" for leg in ("left", "right") for k in LEG_METRICS]
    return ["trial_id", "status", *swept, *GAIT_METRICS, *leg_columns, "run_dir", "error"]


def write_results(out: Path, swept: list[str], rows: list[dict[str, Any]]) -> None:
    """Rewrite results.csv, summary.md and summary.png from all rows so far (atomic writes)."""
    header = columns(swept)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=header, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in sorted(rows, key=lambda r: r["trial_id"]):
        writer.writerow({k: _cell(row.get(k)) for k in header})
    atomic_write_text(out / "results.csv", buffer.getvalue())
    groups = group_conditions(rows, swept)
    atomic_write_text(out / "summary.md", summary_markdown(groups, rows, swept))
    if any(group["ok"] for group in groups.values()):
        _summary_figure(groups, out / "summary.png")


def read_results(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def group_conditions(rows: list[dict[str, Any]], swept: list[str]) -> dict[str, dict[str, Any]]:
    """Trials grouped by every swept field except the seed."""
    condition_keys = [k for k in swept if k != "seed"]
    groups: dict[str, dict[str, Any]] = defaultdict(lambda: {"ok": [], "failed": []})
    for row in rows:
        label = ", ".join(f"{k}={row.get(k)}" for k in condition_keys) or "all trials"
        groups[label]["ok" if row.get("status") == "ok" else "failed"].append(row)
    return dict(groups)


def summary_markdown(groups: dict[str, dict[str, Any]], rows: list[dict[str, Any]], swept: list[str]) -> str:
    done = sum(1 for r in rows if r.get("status") == "ok")
    failed = sum(1 for r in rows if r.get("status") != "ok")
    lines = ["# Sweep summary", "", f"{done} trials finished, {failed} failed. Mean ± standard deviation across seeds.", ""]
    header = ["condition", "n", *(label for _, label in SUMMARY_METRICS)]
    lines += ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for label, group in groups.items():
        cells = [label, str(len(group["ok"]))]
        for key, _ in SUMMARY_METRICS:
            values = [float(r[key]) for r in group["ok"] if _is_number(r.get(key))]
            cells.append(f"{np.mean(values):.2f} ± {np.std(values):.2f}" if values else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    failures = [r for r in rows if r.get("status") != "ok"]
    if failures:
        lines += ["", "## Failed trials", ""]
        lines += [f"- `{r['trial_id']}`: {r.get('error', '')}" for r in failures]
    lines += ["", "![main metrics per condition](summary.png)", ""]
    return "\n".join(lines)


def _summary_figure(groups: dict[str, dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [label for label, group in groups.items() if group["ok"]]
    figure, axes = plt.subplots(2, 5, figsize=(16, 6))
    for ax, (key, title) in zip(axes.flat, SUMMARY_METRICS):
        means, spreads = [], []
        for label in labels:
            values = [float(r[key]) for r in groups[label]["ok"] if _is_number(r.get(key))]
            means.append(np.mean(values) if values else np.nan)
            spreads.append(np.std(values) if values else 0.0)
        ax.bar(range(len(labels)), means, yerr=spreads, color="tab:blue", alpha=0.7, capsize=3)
        ax.set_xticks(range(len(labels)), [label.replace(", ", "\n") for label in labels], fontsize=7)
        ax.set_title(title, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    figure.suptitle("Main gait metrics per condition (mean ± sd across seeds)")
    figure.tight_layout()
    with atomic_path(path) as tmp:
        figure.savefig(tmp, format="png", dpi=110)
    plt.close(figure)


def _is_number(value: Any) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.6g}"
    return str(value).replace("\n", " ")
