"""The paper's claims put to the test across training seeds (issue 17).

Each claim compares one measure of the evaluation summaries (``gait.json``) of two
conditions, one value per training seed:

- the effect: mean of A - mean of B, with a 95 % bootstrap interval
  (:func:`scipy.stats.bootstrap`, percentile, resampling seeds within each condition);
- a rank test: Mann-Whitney U (:func:`scipy.stats.mannwhitneyu`), one-sided in the
  claimed direction, two-sided for a claim of no effect;
- a verdict. A claim of a direction **holds** when the interval lies on its side of
  0 and p < 0.05, **fails** when the interval lies on the other side, and is **open**
  otherwise. A claim of no effect holds when the interval lies within +-margin,
  fails when it excludes 0, and is open otherwise. An open verdict says how many
  seeds per condition would settle it: the interval's half-width shrinks as
  1/sqrt(n), so n x (half-width / distance to settle)^2.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

LEGS = ("left", "right")
MIN_SEEDS = 2


def _legs_mean(key: str, index: int | None = None) -> Callable[[dict[str, Any]], float | None]:
    def value(summary: dict[str, Any]) -> float | None:
        values = []
        for leg in LEGS:
            item = summary.get("legs", {}).get(leg, {}).get(key)
            if index is not None:
                item = item[index] if isinstance(item, list) else None
            if item is None:
                return None
            values.append(float(item))
        return float(np.mean(values))

    return value


def _pv1_diff(summary: dict[str, Any]) -> float | None:
    value = summary.get("symmetry", {}).get("pv1_diff")
    return None if value is None else abs(float(value))


@dataclass(frozen=True)
class Claim:
    """``direction``: "greater" (A > B), "less" (A < B) or "equal" (|A - B| < ``margin``)."""

    name: str
    statement: str
    measure_label: str
    measure: Callable[[dict[str, Any]], float | None]
    a: str
    b: str
    direction: str
    margin: float = 0.0


CLAIMS: tuple[Claim, ...] = (
    Claim("heel_strike", "the planar reward raises the heel-strike ratio", "heel-strike ratio (mean of legs)",
          _legs_mean("heel_strike_ratio"), "proposed", "comparative", "greater"),
    Claim("pv3", "the planar reward lowers PV3", "PV3 % (mean of legs)", _legs_mean("pv", 2),
          "proposed", "comparative", "less"),
    Claim("pv1_symmetry", "the planar reward improves PV1 symmetry (paper: 2.8 against 13.9 points)",
          "|PV1 left - right| (points)", _pv1_diff, "proposed", "comparative", "less"),
    Claim("rad_is_heel_bonus", "in radians the planar reward acts as a plain heel-strike bonus",
          "heel-strike ratio (mean of legs)", _legs_mean("heel_strike_ratio"), "proposed", "heel_bonus", "equal",
          margin=0.1),
    Claim("deg_does_nothing", "in degrees the planar reward does nothing", "heel-strike ratio (mean of legs)",
          _legs_mean("heel_strike_ratio"), "planar_deg", "comparative", "equal", margin=0.1),
    Claim("pv3_reward", "a reward on PV3 itself gives flatter planes than the planar reward", "PV3 % (mean of legs)",
          _legs_mean("pv", 2), "pv3", "proposed", "less"),
    Claim("humanlike_planar_pv3", "with the gait-event penalties (humanlike), the planar term still lowers PV3",
          "PV3 % (mean of legs)", _legs_mean("pv", 2), "humanlike", "humanlike_no_planar", "less"),
    Claim("kinematics_planar_pv3", "with the kinematics recipe (human joints), the planar term still lowers PV3",
          "PV3 % (mean of legs)", _legs_mean("pv", 2), "kinematics", "kinematics_no_planar", "less"),
)


@dataclass(frozen=True)
class ClaimResult:
    claim: Claim
    a_values: tuple[float, ...]
    b_values: tuple[float, ...]
    effect: float | None
    low: float | None
    high: float | None
    p_value: float | None
    verdict: str  # holds, fails or open
    seeds_to_settle: int | None

    def row(self) -> list[str]:
        def number(value: float | None, digits: int = 2) -> str:
            return "n/a" if value is None else f"{value:.{digits}f}"

        interval = "n/a" if self.low is None else f"[{self.low:.2f}, {self.high:.2f}]"
        verdict = self.verdict if self.verdict != "open" or self.seeds_to_settle is None else \
            f"open (about {self.seeds_to_settle} seeds each would settle it)"
        return [self.claim.statement, f"{self.claim.a} vs {self.claim.b}", self.claim.measure_label,
                f"{len(self.a_values)} / {len(self.b_values)}", number(self.effect), interval,
                number(self.p_value, 3), verdict]


HEADER = ["claim", "conditions (A vs B)", "measure", "seeds A / B", "effect A - B", "95 % interval", "p (Mann-Whitney)",
          "verdict"]


def evaluate_claim(claim: Claim, a_values: Sequence[float], b_values: Sequence[float], seed: int = 0,
               resamples: int = 9999) -> ClaimResult:
    """The effect, interval, rank test and verdict of one claim from per-seed values of A and B."""
    from scipy import stats

    a = np.asarray([v for v in a_values if v is not None and math.isfinite(v)], dtype=float)
    b = np.asarray([v for v in b_values if v is not None and math.isfinite(v)], dtype=float)
    if a.size < MIN_SEEDS or b.size < MIN_SEEDS:
        return ClaimResult(claim, tuple(a), tuple(b), float(a.mean() - b.mean()) if a.size and b.size else None,
                           None, None, None, "open", None)
    effect = float(a.mean() - b.mean())
    if np.ptp(np.concatenate([a, b])) == 0.0:
        low = high = effect
    else:
        result = stats.bootstrap((a, b), lambda x, y, axis=-1: x.mean(axis=axis) - y.mean(axis=axis),
                                 n_resamples=resamples, confidence_level=0.95, method="percentile",
                                 random_state=np.random.default_rng(seed), vectorized=True)
        low, high = float(result.confidence_interval.low), float(result.confidence_interval.high)
    alternative = {"greater": "greater", "less": "less", "equal": "two-sided"}[claim.direction]
    p_value = float(stats.mannwhitneyu(a, b, alternative=alternative).pvalue)
    verdict, settle = _verdict(claim, low, high, p_value)
    to_settle = None
    if verdict == "open" and settle > 0:
        half_width = (high - low) / 2.0
        to_settle = int(math.ceil(max(a.size, b.size) * (half_width / settle) ** 2))
    return ClaimResult(claim, tuple(a), tuple(b), effect, low, high, p_value, verdict, to_settle)


def _verdict(claim: Claim, low: float, high: float, p_value: float) -> tuple[str, float]:
    """The verdict, and for an open one the half-width at which the interval would settle it
    (it shrinks about its centre c: a direction settles once the half-width is below abs(c); no
    effect once it is below margin - abs(c), or below abs(c), which then excludes 0)."""
    centre = (low + high) / 2.0
    if claim.direction == "equal":
        if low > 0.0 or high < 0.0:
            return "fails", 0.0
        if -claim.margin < low and high < claim.margin:
            return "holds", 0.0
        return "open", max(claim.margin - abs(centre), abs(centre))
    sign = 1.0 if claim.direction == "greater" else -1.0
    if sign * low > 0.0 and sign * high > 0.0 and p_value < 0.05:
        return "holds", 0.0
    if sign * low < 0.0 and sign * high < 0.0:
        return "fails", 0.0
    return "open", abs(centre)


def claims_table(groups: dict[str, list[dict[str, Any]]], claims: Sequence[Claim] = CLAIMS) -> list[ClaimResult]:
    """Every claim on ``groups`` (condition -> the seeds' evaluation summaries)."""
    results = []
    for claim in claims:
        a = [claim.measure(summary) for summary in groups.get(claim.a, [])]
        b = [claim.measure(summary) for summary in groups.get(claim.b, [])]
        results.append(evaluate_claim(claim, a, b))
    return results


def markdown(results: Sequence[ClaimResult]) -> str:
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(result.row()) + " |" for result in results]
    return "\n".join(lines)
