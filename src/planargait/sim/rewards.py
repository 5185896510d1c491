"""Reward terms and presets of the walker (SPEC 1.3, 3.2).

Every term is a weight times a raw value; the step reward is the sum of the
terms (each one also in ``info`` as ``reward_<name>``). A preset names the
weights of its terms (terms it leaves out weigh 0) and the unit of eps; any
weight can be overridden by name.

============  =================================================================  ===========
term          value per control step                                             weight
============  =================================================================  ===========
alive         +w if torso z > 0.8 m and |pitch| < 1.0 rad, else -w               1.0
progress      w x (p_{t-1} - p_t), p = distance from the body to the target      121.2 (2/dt)
joint         -w x (joints with |scaled position| > 0.99)                        0.1
planar        per leg, at its heel strike: r_planar(eps) with k_planar = w       3.0
electricity   -w x mean_i |a_i x 0.1 w_i| (a clipped action, w joint speed)      2.0
torque        -w x mean_i a_i^2                                                  0.1
heel_bonus    +w at each heel strike (no planarity: the ablation's control)      3.0
pv3           per leg, per completed cycle: w x (1 - PV3 / 100) (PCA)            3.0
foot_strike   -w at each touchdown that is not a heel strike                     10.0
toe_off       -w at each liftoff that is not from the toes                       5.0
step_rhythm   at each touchdown after one of the other leg: -w x (1 - min(T,     10.0
              T') / max(T, T')) (T, T' = this and the previous step time); -w
              when the same leg touches down twice in a row
swing_rhythm  at each touchdown: -w x (1 - min(S, S') / max(S, S')), S this      10.0
              leg's swing time, S' the other leg's last (no preset has it; set a
              weight to add it: it catches a leg that only shuffles)
support       w x (feet on the ground - 1): -w in flight, +w in double support   0.5
knee_range    -w x mean over legs of max(0, knee flexion - knee_free_deg) /      2.0
              (140 - knee_free_deg); knee flexion = thigh - shank elevation
              (deg). No preset has it: the kinematics issue's candidate
torso_lean    -w x max(0, |torso pitch| - torso_free_deg) / (57.3 -              2.0
              torso_free_deg) (deg; 57.3 = the alive test's 1 rad). No preset
============  =================================================================  ===========

The last two are not the paper's either: they penalise joints that leave a human
range (knee flexion past about 75 deg, human walking peaks at 55-65; a torso
leaning more than 5 deg), without any reference trajectory to track.

foot_strike, toe_off, step_rhythm and support are not the paper's: they shape the gait events themselves
(``humanlike`` switches them on beside the planar term) so that a walker can be
asked for heel strike, toe off, even steps and double support directly. The
event terms only ever take away: paying per good event is farmed by stepping in
place (measured: a touchdown every 9 control steps at 0.3 m/s).

============  ===========================================  ===========
preset        terms                                        eps unit
============  ===========================================  ===========
proposed      alive, progress, joint, planar               rad
comparative   alive, progress, joint, electricity, torque  (none)
planar_deg    alive, progress, joint, planar               deg
heel_bonus    alive, progress, joint, heel_bonus           (none)
pv3           alive, progress, joint, pv3                  (none)
humanlike     alive, progress, joint, planar, foot_strike, rad
              toe_off, step_rhythm, support
============  ===========================================  ===========
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from planargait.errors import InputError, unknown_name
from planargait.gait.plane import ANGLE_UNITS

TERM_NAMES = (
    "alive", "progress", "joint", "planar", "electricity", "torque", "heel_bonus", "pv3",
    "foot_strike", "toe_off", "step_rhythm", "support", "swing_rhythm", "knee_range", "torso_lean",
)
DEFAULT_WEIGHTS = {
    "alive": 1.0,
    "progress": 121.2,
    "joint": 0.1,
    "planar": 3.0,
    "electricity": 2.0,
    "torque": 0.1,
    "heel_bonus": 3.0,
    "pv3": 3.0,
    "foot_strike": 10.0,
    "toe_off": 5.0,
    "step_rhythm": 10.0,
    "support": 0.5,
    "swing_rhythm": 10.0,
    "knee_range": 2.0,
    "torso_lean": 2.0,
}
_BASE = ("alive", "progress", "joint")
PRESET_TERMS: dict[str, tuple[tuple[str, ...], str]] = {
    "proposed": (_BASE + ("planar",), "rad"),
    "comparative": (_BASE + ("electricity", "torque"), "rad"),
    "planar_deg": (_BASE + ("planar",), "deg"),
    "heel_bonus": (_BASE + ("heel_bonus",), "rad"),
    "pv3": (_BASE + ("pv3",), "rad"),
    "humanlike": (_BASE + ("planar", "foot_strike", "toe_off", "step_rhythm", "support"), "rad"),
}
PRESETS = tuple(PRESET_TERMS)


@dataclass(frozen=True)
class RewardConfig:
    """Resolved reward: ``weights`` of all the terms (0 = off) and the eps unit."""

    preset: str
    weights: dict[str, float] = field(default_factory=dict)
    planar_unit: str = "rad"

    def active(self, term: str) -> bool:
        return self.weights.get(term, 0.0) != 0.0


def resolve_reward(
    preset: str = "proposed",
    weights: Mapping[str, float] | None = None,
    planar_unit: str | None = None,
) -> RewardConfig:
    """Weights of a preset with overrides.

    Args:
        preset: one of :data:`PRESETS`.
        weights: ``{term: weight}`` overrides; a term the preset leaves out is
            switched on by giving it a weight, and off by weight 0.
        planar_unit: unit of eps for the planar term, ``"rad"`` or ``"deg"``;
            None = the preset's.

    Raises:
        InputError: unknown preset, term or unit (the message lists the valid ones),
            or a non-finite weight.
    """
    if preset not in PRESET_TERMS:
        raise unknown_name("reward preset", preset, PRESETS)
    terms, unit = PRESET_TERMS[preset]
    resolved = {name: (DEFAULT_WEIGHTS[name] if name in terms else 0.0) for name in TERM_NAMES}
    for name, value in dict(weights or {}).items():
        if name not in resolved:
            raise unknown_name("reward term", name, TERM_NAMES)
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise InputError(f"reward weight {name!r} must be a number, got {value!r}") from None
        if not math.isfinite(value):
            raise InputError(f"reward weight {name!r} must be finite, got {value}")
        resolved[name] = value
    if planar_unit is not None:
        if planar_unit not in ANGLE_UNITS:
            raise unknown_name("angle unit", planar_unit, ANGLE_UNITS)
        unit = planar_unit
    return RewardConfig(preset=preset, weights=resolved, planar_unit=unit)
