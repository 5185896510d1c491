"""Mean and spread of gait reports over episodes (or seeds)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

_SKIP = {"source", "notes", "per_cycle", "kind", "cycle_basis"}


def aggregate(reports: list[dict[str, Any]], source: str) -> dict[str, Any]:
    """One ``gait.json``-shaped object of the means, plus ``spread`` (standard deviations).

    Numbers and lists of numbers are averaged over the reports that have them
    (nulls left out); ``fell`` becomes the share of episodes that fell
    (``falls``, ``fell`` = any fell). Counts are averaged too: ``cycles`` 3.5
    means 3.5 cycles per episode. A text that every report shares (the kinematic
    reference) is kept; texts that differ become null.
    """
    if not reports:
        raise ValueError("no reports to aggregate")
    mean = _combine(reports, np.mean)
    spread = _combine(reports, lambda v: np.std(v) if len(v) > 1 else 0.0)
    falls = [bool(r.get("fell")) for r in reports]
    mean.update(
        source=source,
        fell=any(falls),
        falls=int(sum(falls)),
        episodes=len(reports),
        fall_rate=float(np.mean(falls)),
        spread=spread,
        notes=_merged_notes(reports),
    )
    for leg in ("left", "right"):
        bases = {r["legs"][leg].get("cycle_basis") for r in reports}
        mean["legs"][leg]["cycle_basis"] = bases.pop() if len(bases) == 1 else "mixed"
    return mean


def _combine(items: list[Any], reduce) -> Any:
    first = next((item for item in items if item is not None), None)
    if isinstance(first, dict):
        keys = [k for k in first if k not in _SKIP]
        return {k: _combine([item.get(k) if isinstance(item, dict) else None for item in items], reduce) for k in keys}
    if isinstance(first, list) and all(isinstance(v, (int, float)) for v in first):
        rows = [item for item in items if isinstance(item, list) and len(item) == len(first)]
        return [float(reduce([row[i] for row in rows])) for i in range(len(first))]
    if isinstance(first, str):
        return first if all(item == first for item in items) else None
    if isinstance(first, bool):
        return float(reduce([float(bool(v)) for v in items if v is not None]))
    if isinstance(first, (int, float)):
        values = [float(v) for v in items if isinstance(v, (int, float)) and math.isfinite(float(v))]
        return float(reduce(values)) if values else None
    return None


def _merged_notes(reports: list[dict[str, Any]]) -> list[str]:
    """Notes of every episode as they are; others say in how many episodes they held."""
    counts: dict[str, int] = {}
    for report in reports:
        for note in dict.fromkeys(report.get("notes", [])):
            counts[note] = counts.get(note, 0) + 1
    total = len(reports)
    return [note if count == total else f"in {count} of {total} episodes: {note}" for note, count in counts.items()]
