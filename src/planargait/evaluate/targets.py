"""Issue 6's targets for a human-like walk, checked on an evaluation summary (``gait.json``).

The targets: heel strike and toe off on at least 90 % of touchdowns and liftoffs
of each leg, PV3 at most 2.9 % per leg (the paper's Table 6), PV1 of the two legs
within 5 points, a duty factor of at least 0.55 (humans: about 0.6), a walking
speed of 0.8-1.8 m/s, and no fall.

A two-footed hop, or a skip with one long and one short step, can meet all of
them. :data:`WALK_TARGETS` tells those from a walk: a cadence of 80-180 steps/min
(human walking: about 100-130; the shipped ``humanlike-ppo`` walks at 114, the
hop of RESULTS.md at 340-420) and a step-time ratio L/R of 0.8-1.25 (human: about
1.0; the skip at 4.8-8.7).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from planargait.gait.report import GaitReport

LEGS = ("left", "right")


@dataclass(frozen=True)
class Target:
    name: str
    description: str
    value: Callable[[GaitReport], Any]
    met: Callable[[Any], bool]


@dataclass(frozen=True)
class TargetResult:
    name: str
    description: str
    value: Any
    met: bool


def _per_leg(key: str) -> Callable[[GaitReport], list]:
    return lambda summary: [getattr(summary.legs[leg], key) for leg in LEGS]


def _both(test: Callable[[float], bool]) -> Callable[[list], bool]:
    return lambda values: all(v is not None and test(float(v)) for v in values)


def _pv3(summary: GaitReport) -> list:
    return [(summary.legs[leg].pv or [None, None, None])[2] for leg in LEGS]


def _pv1_diff(summary: GaitReport):
    diff = summary.symmetry.pv1_diff
    return None if diff is None else abs(float(diff))


def _falls(summary: GaitReport) -> int:
    return summary.falls if summary.falls is not None else int(bool(summary.fell))


HUMANLIKE_TARGETS: tuple[Target, ...] = (
    Target("heel_strike", "heel-strike ratio >= 0.9, each leg", _per_leg("heel_strike_ratio"),
           _both(lambda v: v >= 0.9)),
    Target("toe_off", "toe-off ratio >= 0.9, each leg", _per_leg("toe_off_ratio"), _both(lambda v: v >= 0.9)),
    Target("pv3", "PV3 <= 2.9 %, each leg", _pv3, _both(lambda v: v <= 2.9)),
    Target("pv1_symmetry", "|PV1 left - right| <= 5 points", _pv1_diff, lambda v: v is not None and v <= 5.0),
    Target("duty_factor", "duty factor >= 0.55", lambda s: s.duty_factor,
           lambda v: v is not None and v >= 0.55),
    Target("speed", "speed 0.8-1.8 m/s", lambda s: s.speed_mps,
           lambda v: v is not None and 0.8 <= v <= 1.8),
    Target("no_fall", "no fall in any episode", _falls, lambda v: v == 0),
)


WALK_TARGETS: tuple[Target, ...] = (
    Target("cadence", "cadence 80-180 steps/min", lambda s: s.cadence_spm,
           lambda v: v is not None and 80.0 <= v <= 180.0),
    Target("step_time_ratio", "step-time ratio L/R 0.8-1.25", lambda s: s.symmetry.step_time_ratio,
           lambda v: v is not None and 0.8 <= v <= 1.25),
)
"""Beside issue 6's targets: the steps of a walk, not of a hop or a skip."""

HUMANLIKE_WALK_TARGETS = HUMANLIKE_TARGETS + WALK_TARGETS


def _segment(key: str, segment: str) -> Callable[[GaitReport], list]:
    return lambda summary: [(getattr(summary.legs[leg], key) or {}).get(segment) for leg in LEGS]


def _waveform_target(segment: str) -> Target:
    def value(summary: GaitReport) -> list:
        return [list(pair) for pair in zip(_segment("waveform_r", segment)(summary),
                                           _segment("waveform_rms_deg", segment)(summary))]

    def met(pairs: list) -> bool:
        return all(r is not None and rms is not None and r >= 0.9 and rms <= 10.0 for r, rms in pairs)

    return Target(f"{segment}_waveform", f"{segment} waveform r >= 0.9 and RMS <= 10 deg against the human, each leg",
                  value, met)


def torso_pitch_reading(summary: GaitReport) -> list:
    """The torso's [min, max] pitch, as the torso target reads them."""
    return [summary.torso_pitch_min_deg, summary.torso_pitch_max_deg]


KINEMATIC_TARGETS: tuple[Target, ...] = (
    *(_waveform_target(segment) for segment in ("thigh", "shank", "foot")),
    Target("knee_peak", "knee flexion peak 45-75 deg, each leg", _per_leg("knee_peak_deg"),
           _both(lambda v: 45.0 <= v <= 75.0)),
    Target("torso_pitch", "torso pitch within +-10 deg (its min and max; episode means)", torso_pitch_reading,
           lambda v: all(x is not None for x in v) and -10.0 <= v[0] and v[1] <= 10.0),
)
"""The kinematics issue's targets (SPEC 2.6): joints that move like a human's, not only events.

On an evaluation summary the waveform RMS and r are the means over episodes of each
episode's values, and the torso's min and max the means of each episode's."""

HUMAN_KINEMATICS_TARGETS = HUMANLIKE_WALK_TARGETS + KINEMATIC_TARGETS


def check_targets(summary: GaitReport | Mapping[str, Any],
                  targets: tuple[Target, ...] = HUMANLIKE_TARGETS) -> list[TargetResult]:
    """Each target's value in ``summary`` (an evaluation's ``gait.json``, read or as its dict) and whether it is met."""
    if not isinstance(summary, GaitReport):
        summary = GaitReport.from_dict(summary)
    results = []
    for target in targets:
        value = target.value(summary)
        results.append(TargetResult(target.name, target.description, value, bool(target.met(value))))
    return results


def meets_targets(summary: GaitReport | Mapping[str, Any], targets: tuple[Target, ...] = HUMANLIKE_TARGETS) -> bool:
    return all(result.met for result in check_targets(summary, targets))


def unmet_targets(summary: GaitReport | Mapping[str, Any], targets: tuple[Target, ...] = HUMANLIKE_TARGETS) -> list[str]:
    return [result.name for result in check_targets(summary, targets) if not result.met]


def target_rank(summary: GaitReport | Mapping[str, Any],
                targets: tuple[Target, ...] = HUMAN_KINEMATICS_TARGETS) -> tuple[int, int, float]:
    """How far an evaluation is from meeting ``targets`` (by default the kinematics issue's), to choose a
    checkpoint on validation seeds by: the targets it misses, its falls, and its mean waveform RMS over
    the segments and legs (inf without waveforms). Lower is better, compared in that order."""
    if not isinstance(summary, GaitReport):
        summary = GaitReport.from_dict(summary)
    rms = [value for leg in LEGS for value in (summary.legs[leg].waveform_rms_deg or {}).values() if value is not None]
    mean_rms = sum(rms) / len(rms) if rms else float("inf")
    return len(unmet_targets(summary, targets)), _falls(summary), mean_rms


TARGET_SETS: dict[str, tuple[Target, ...]] = {
    "kinematics": HUMAN_KINEMATICS_TARGETS, "walk": HUMANLIKE_WALK_TARGETS, "humanlike": HUMANLIKE_TARGETS}
"""By name, for the command line: the kinematics issue's targets, issue 6's with a walk's, issue 6's alone."""
