"""Learning curves from ``metrics.csv`` (the paper's Figs. 8 and 9), several runs overlaid."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from planargait.errors import InputError  # noqa: E402

PANELS = (("episode_length", "steps per episode"), ("return", "return per episode"), ("policy_loss", "policy loss"))


def read_metrics(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a run's ``metrics.csv`` as float arrays (empty cells NaN)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no metrics.csv; give a run folder that training wrote")
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    if not rows:
        raise InputError(f"{path}: no rows yet; let the run train for at least one update")
    columns = {}
    for key in rows[0]:
        columns[key] = np.array([float(r[key]) if r[key] not in ("", None) else np.nan for r in rows])
    return columns


def smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average that ignores NaN (same length)."""
    if window <= 1:
        return values.copy()
    finite = np.isfinite(values)
    kernel = np.ones(window)
    sums = np.convolve(np.where(finite, values, 0.0), kernel, mode="same")
    counts = np.convolve(finite.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / counts, np.nan)


def learning_curves_figure(groups: dict[str, list[dict[str, np.ndarray]]], x_key: str | None = None) -> Figure:
    """Steps per episode, return and policy loss; raw and smoothed for one run, mean and spread across seeds.

    Args:
        groups: label -> list of runs' metrics (seeds of one condition).
        x_key: ``"episodes"`` or ``"env_steps"``; default episodes when every run is REINFORCE-like
            (one row per episode), else env steps.
    """
    if x_key is None:
        x_key = "env_steps"
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for index, (label, runs) in enumerate(groups.items()):
        color = colors[index % len(colors)]
        for ax, (key, title) in zip(axes, PANELS):
            if len(runs) == 1:
                x, y = runs[0][x_key], runs[0][key]
                window = max(len(y) // 20, 1)
                ax.plot(x, y, color=color, alpha=0.25, lw=0.8, gid=f"raw:{label}")
                ax.plot(x, smooth(y, window), color=color, lw=1.8, label=label, gid=f"smooth:{label}")
            else:
                grid = np.linspace(0, min(r[x_key][-1] for r in runs), 200)
                curves = np.array([np.interp(grid, r[x_key], smooth(r[key], max(len(r[key]) // 20, 1))) for r in runs])
                mean, spread = np.nanmean(curves, axis=0), np.nanstd(curves, axis=0)
                ax.plot(grid, mean, color=color, lw=1.8, label=f"{label} (n={len(runs)} seeds)", gid=f"mean:{label}")
                ax.fill_between(grid, mean - spread, mean + spread, color=color, alpha=0.2, lw=0)
            ax.set_title(title)
            ax.set_xlabel("episodes" if x_key == "episodes" else "environment steps")
            ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, frameon=False)
    figure.suptitle("Learning curves")
    figure.tight_layout()
    return figure
