"""Reward terms and presets of the walker (SPEC 1.3, 3.2).

Every term is a weight times a raw value; the step reward is the sum of the
terms (each one also in ``info`` as ``reward_<name>``). A preset names the
weights of its terms (terms it leaves out weigh 0) and the unit of eps; any
weight can be overridden by name.

{term_table}

foot_strike, toe_off, step_rhythm and support are not the paper's: they shape the
gait events themselves (``humanlike`` switches them on beside the planar term) so
that a walker can be asked for heel strike, toe off, even steps and double support
directly. The event terms only ever take away: paying per good event is farmed by
stepping in place (measured: a touchdown every 9 control steps at 0.3 m/s).
knee_range, plane_normal and torso_lean are not the paper's either: they penalise
a plane turned away from the human one and joints that leave a human range (knee
flexion past about 75 deg, where human walking peaks at 55-65; a torso leaning more
than 5 deg), with no reference trajectory to track. short_swing and foot_slide
penalise the steps of a shuffle: swings shorter than a human's, and a foot that
slides or drags along the ground while it touches it.

Both tables are generated from :data:`TERMS` and :data:`PRESET_TERMS`.

{preset_table}
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from planargait.errors import InputError, unknown_name
from planargait.gait.plane import ANGLE_UNITS
from planargait.sim import reward_terms as t


@dataclass(frozen=True)
class RewardTerm:
    """One reward term: its name, default weight, what it pays (one line, deg and s as named), and the
    class that computes it (:mod:`planargait.sim.reward_terms`: its state, reset and per-step value)."""

    name: str
    default_weight: float
    doc: str
    compute: type[t.TermCompute]


TERMS: tuple[RewardTerm, ...] = (
    RewardTerm("alive", 1.0, "+w if torso z > healthy_z and abs(pitch) < healthy_pitch, else -w", t.Alive),
    RewardTerm("progress", 121.2, "w x (p_{t-1} - p_t), p = distance body -> walk target (Gymperium's; body: mean "
                                  "x, y of the links); with target_speed_mps: w x min(d, 2 v dt - d) (w = 2/dt)",
               t.Progress),
    RewardTerm("joint", 0.1, "-w x number of joints with abs(scaled position) > joint_limit_threshold", t.JointLimit),
    RewardTerm("planar", 3.0, "per leg, at its heel strike: fit foot = A thigh + B shank + C on the angles since its "
                              "last heel strike (>= planar_min_samples), pay w(1 - eps/2) if eps < 1, w/(2 eps) "
                              "otherwise; eps in planar_unit^2 (k_planar = w)", t.Planar),
    RewardTerm("electricity", 2.0, "-w x mean abs(a_i x 0.1 w_i), a clipped action, w joint speed", t.Electricity),
    RewardTerm("torque", 0.1, "-w x mean a_i^2", t.Torque),
    RewardTerm("heel_bonus", 3.0, "+w per heel strike, planarity not looked at (the ablation's control)", t.HeelBonus),
    RewardTerm("pv3", 3.0, "per leg, per complete cycle (heel strike to heel strike): w x (1 - PV3/100), PV3 from "
                           "PCA of the cycle's angles", t.PlaneVariance),
    RewardTerm("foot_strike", 10.0, "-w per touchdown that is not a heel strike (flat, toe, mid)", t.FootStrike),
    RewardTerm("toe_off", 5.0, "-w per liftoff that is not from the toes", t.ToeOff),
    RewardTerm("step_rhythm", 10.0, "per touchdown after one of the other leg: -w x (1 - min(T, T')/max(T, T')), T "
                                    "this step's time, T' the previous one's; -w when the same leg touches down "
                                    "twice in a row", t.StepRhythm),
    RewardTerm("support", 0.5, "w x (feet in raw contact - 1): -w in flight, +w in double support (with "
                               "max_double_support_s: -w once double support lasts longer)", t.Support),
    RewardTerm("swing_rhythm", 10.0, "per touchdown: -w x (1 - min(S, S')/max(S, S')), S this leg's swing time "
                                     "(liftoff to touchdown), S' the other leg's last: catches a leg that shuffles",
               t.SwingRhythm),
    RewardTerm("knee_range", 2.0, "-w x mean over legs of max(0, knee - knee_free_deg)/(140 - knee_free_deg), knee "
                                  "= thigh - shank elevation", t.KneeRange),
    RewardTerm("plane_normal", 3.0, "per leg, per complete cycle: -w x angle(u3, human u3)/90, u3 the normal of "
                                    "the cycle's PCA plane, the human's from the bundled trials (deg)", t.PlaneNormal),
    RewardTerm("torso_lean", 2.0, "-w x max(0, abs(pitch) - torso_free_deg)/(57.3 - torso_free_deg), pitch in deg "
                                  "(57.3 = the alive test's 1 rad)", t.TorsoLean),
    RewardTerm("short_swing", 10.0, "per touchdown: -w x max(0, 1 - S/min_swing_s), S the swing it ended (liftoff "
                                    "to touchdown of that leg, s)", t.ShortSwing),
    RewardTerm("foot_slide", 0.5, "-w x sum over feet in raw contact of the foot's forward speed, the slower of its "
                                  "heel and toe (a rolling foot keeps one still), m/s, each at most 3", t.FootSlide),
    RewardTerm("cadence", 10.0, "per touchdown after one of the other leg: -w x T x min(1, 4 |ln(c / c')|), T the "
                                "step time (s), c = 60 / T (steps/min), c' the nearer edge of [cadence_min_spm, "
                                "cadence_max_spm] (0 inside)", t.Cadence),
    RewardTerm("knee_loading", 5.0, "-w x mean over legs of max(0, knee - knee_loading_free_deg)/(140 - free) while "
                                    "that foot has touched for at most loading_s (raw contact), knee in deg",
               t.KneeLoading),
    RewardTerm("ankle_range", 2.0, "-w x mean over legs of min(1, excess / 20 deg), the excess of the ankle (foot - "
                                   "shank elevation - 90, dorsiflexion +) past ankle_free_deg", t.AnkleRange),
    RewardTerm("swing_ankle", 2.0, "-w x mean over both legs of min(1, excess / 20 deg), the excess of the ankle "
                                   "past swing_ankle_free_deg, for a foot off the ground (raw contact; 0 on it)",
               t.SwingAnkle),
    RewardTerm("stance_knee", 2.0, "-w x mean over both legs of min(1, excess / 20 deg), the excess of the knee "
                                   "flexion past stance_knee_free_deg, for a foot on the ground (raw contact; 0 "
                                   "off it)",
               t.StanceKnee),
    RewardTerm("trailing_thigh", 2.0, "-w x min(1, excess / 20 deg) / 2, the excess of the trailing leg's thigh "
                                      "elevation past trailing_thigh_free_deg while both feet are on the ground "
                                      "(raw contact; the trailing leg: its ankle further back)", t.TrailingThigh),
    RewardTerm("thigh_speed", 2.0, "-w x mean over legs of min(1, excess / 100 deg/s), the excess of the thigh "
                                   "elevation's speed over the control step past thigh_speed_free_dps; 0 on an "
                                   "episode's first step", t.ThighSpeed),
    RewardTerm("thigh_range", 2.0, "-w x mean over legs of min(1, excess / 20 deg), the excess of the thigh "
                                   "elevation past thigh_free_deg", t.ThighRange),
    RewardTerm("contact_schedule", 1.0, "-w x the share of legs whose raw contact disagrees with the gait clock "
                                        "(stance: the first clock_duty_factor of each leg's cycle), outside "
                                        "clock_slack of a scheduled touchdown or liftoff; needs gait_clock_spm",
               t.ContactSchedule),
    RewardTerm("pv3_excess", 10.0, "per leg, per complete cycle: -w x min(1, max(0, PV3 - pv3_free_percent) / 5), "
                                   "PV3 (%) from PCA of the cycle's angles: pv3's measure as a penalty",
               t.PlaneVarianceExcess),
    RewardTerm("heel_rock", 1.0, "-w per foot and step on its heel alone (contact only in the heel third) once it "
                                 "has touched for longer than loading_s: a stance on the heel, toe up", t.HeelRock),
    RewardTerm("action_rate", 1.0, "-w x mean over joints of ((a_t - a_{t-1}) / 2)^2, a the clipped policy action "
                                   "(in pd mode the targets'); 0 on an episode's first step", t.ActionRate),
    RewardTerm("late_heel_off", 5.0, "per touchdown: -w x min(1, max(0, foot - heel_off_max_deg) / 10) for the "
                                     "other leg's foot if it is in raw contact, its elevation (deg, 90 flat) at "
                                     "that touchdown: a trailing heel still down", t.LateHeelOff),
    RewardTerm("fall", 25.0, "-w once, on the first step that is not healthy (the alive test; with "
                              "terminate_when_unhealthy the episode ends there); with fall_escape_gamma also the "
                              "losses the fall ends", t.Fall),
)
TERM_NAMES = tuple(term.name for term in TERMS)
DEFAULT_WEIGHTS = {term.name: term.default_weight for term in TERMS}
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


def term_table(width: int = 66) -> str:
    """The terms as a Markdown table (name, what each pays, default weight, the presets that use it)."""
    import textwrap

    rows = []
    for term in TERMS:
        used = [preset for preset, (names, _) in PRESET_TERMS.items() if term.name in names]
        weight = f"{term.default_weight:g}" + ("" if used else " (opt-in)")
        lines = textwrap.wrap(term.doc, width)
        rows.append(f"| {term.name:<12} | {lines[0]:<{width}} | {weight:<14} | {', '.join(used) or '-'} |")
        rows.extend(f"| {'':<12} | {line:<{width}} | {'':<14} | |" for line in lines[1:])
    header = f"| {'term':<12} | {'value per control step':<{width}} | {'weight':<14} | presets |"
    rule = f"|{'-' * 14}|{'-' * (width + 2)}|{'-' * 16}|---------|"
    return "\n".join([header, rule, *rows])


def preset_table() -> str:
    """The presets as a Markdown table (their terms and the unit of eps)."""
    rows = [f"| {name:<12} | {', '.join(terms)} | {unit if 'planar' in terms else '-'} |"
            for name, (terms, unit) in PRESET_TERMS.items()]
    return "\n".join(["| preset       | terms | eps unit |", "|---|---|---|", *rows])


__doc__ = __doc__.replace("{term_table}", term_table()).replace("{preset_table}", preset_table())


@dataclass(frozen=True)
class RewardConfig:
    """Resolved reward: ``weights`` of all the terms (0 = off) and the eps unit."""

    preset: str
    weights: dict[str, float] = field(default_factory=dict)
    planar_unit: str = "rad"

    def active(self, term: str) -> bool:
        return self.weights.get(term, 0.0) != 0.0


def build_terms(reward: RewardConfig, config) -> list[t.TermCompute]:
    """One computing instance per term whose weight is not 0, in registry order (``config``: a WalkerConfig)."""
    built = []
    for term in TERMS:
        weight = reward.weights[term.name]
        if weight != 0.0:
            instance = term.compute(weight, config, reward.planar_unit)
            instance.name = term.name
            built.append(instance)
    return built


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
