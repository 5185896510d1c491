"""The walker's settings: one frozen dataclass, the single source of their defaults and help.

:class:`WalkerConfig` holds every setting of :class:`~planargait.sim.walker.WalkerEnv`
besides the reward (preset and weights) and the renderer. It is the ``env`` table of a
training config (``TrainConfig.env``, ``[env]`` in TOML, ``--set env.NAME=VALUE``), and
whatever reads a run (evaluation, figures) takes its values from here instead of
guessing defaults. ``None`` means "not set" where a field allows it; TOML has no null,
so such fields are left out of a written config, and ``--set env.NAME=none`` clears one.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from planargait.errors import InputError, unknown_name
from planargait.settings import coerce, help_field
from planargait.gait.events import DEFAULT_MIN_HOLD_STEPS
from planargait.gait.plane import ANGLE_UNITS

BACKENDS = ("pybullet", "mujoco")
ACTION_MODES = ("torque", "pd")
KNEE_LIMIT_DEG = 140.0  # the knee's flexion limit (Table 2), where knee_range reaches its weight


_f = help_field


@dataclass(frozen=True)
class WalkerConfig:
    """Physics, sensing and reward-shape settings of the walker (SPEC 1.1-1.3, 2.2)."""

    backend: str = _f("pybullet", "physics engine: pybullet (the paper's Gymperium walker) or mujoco (the same "
                                  "robot, data/mjcf/walker2d_mujoco.xml)")
    planar_unit: str | None = _f(None, "unit of eps for the planar term, rad or deg (none: the preset's)")
    planar_min_samples: int = _f(10, "a heel-strike cycle with fewer samples pays no planar reward (SPEC 1.3)")
    min_hold_steps: int = _f(DEFAULT_MIN_HOLD_STEPS, "contact debounce in control steps (SPEC 2.2; 1 = none)")
    joint_ranges: str | dict = _f("table2", "table2 (the paper's), stock (-150..0, -150..0, -45..45 deg), or a table "
                                            "{hip|knee|ankle = [lower, upper]} in deg")
    control_dt: float = _f(0.0165, "control step, s")
    substeps: int = _f(4, "physics steps per control step")
    gravity: float = _f(9.8, "m/s^2")
    power: float = _f(0.40, "torque = power x coef x action")
    power_coefs: tuple = _f((100.0, 100.0, 30.0), "torque coefs of (hip, knee, ankle)")
    action_mode: str = _f("torque", "torque (the paper: an action is a torque, power x coef x action), or pd: an "
                                    "action is a joint target, pd_neutral_deg + action x pd_span_deg (held within "
                                    "the joint's range), and the torque kp (target - angle) - kd speed, within "
                                    "the same limits, once per control step")
    pd_neutral_deg: tuple = _f((0.0, -15.0, 0.0), "the pd target of a zero action for (hip, knee, ankle), deg (a "
                                                  "slightly bent knee, as a standing human's)")
    pd_span_deg: tuple | None = _f(None, "how far an action of +-1 moves the pd target from pd_neutral_deg, for (hip, "
                                         "knee, ankle), deg (none: half the joint's range). A smaller span bounds "
                                         "the targets, as a joint's range of motion in walking bounds a human's")
    pd_kp: tuple = _f((80.0, 80.0, 24.0), "pd stiffness of (hip, knee, ankle), N m/rad (the default: the torque "
                                          "limit at 0.5 rad from the target)")
    pd_kd: tuple = _f((4.0, 4.0, 0.6), "pd damping of (hip, knee, ankle), N m s/rad")
    reset_noise_scale: float = _f(0.1, "joint angles at reset are U(-scale, scale) rad")
    healthy_z: float = _f(0.8, "the alive test: torso height above this, m")
    healthy_pitch: float = _f(1.0, "the alive test: abs(torso pitch) below this, rad")
    terminate_when_unhealthy: bool = _f(True, "end the episode when the alive test fails")
    reward_floor: float | None = _f(None, "none, or the least reward of a step: the sum of the terms held at or "
                                          "above it (legged_gym's only_positive_rewards at 0), so that a walker whose "
                                          "penalties outweigh its pay cannot gain by falling; info keeps each term")
    fall_escape_gamma: float | None = _f(None, "none, or a discount in (0, 1): a fall is also charged the losses "
                                               "it ends, the episode's mean reward per step so far (the fall term "
                                               "aside) if negative, times gamma / (1 - gamma), so that a walker whose "
                                               "penalties outweigh its pay cannot gain by falling; added to the fall "
                                               "term's value after its weight and ramp scale")
    assist_pitch_gains: tuple = _f((0.0, 0.0), "a training aid (Yu, Turk & Liu 2018): (kp N m/rad, kd N m s/rad) of "
                                                "a torque on the torso from the world, -scale (kp pitch + kd pitch "
                                                "rate), that holds it upright while a trainer sets the scale "
                                                "(TrainConfig.assist_steps; 0 otherwise, so evaluation has none)")
    walk_target: tuple = _f((1000.0, 0.0), "(x, y) of the walk target, m")
    target_speed_mps: float | None = _f(None, "none (the paper: progress pays for any speed), or a walking speed: "
                                              "progress pays up to it and loses as much above it")
    max_double_support_s: float | None = _f(None, "none (support pays for any double support), or the longest "
                                                  "double support it pays for; past it -w a step")
    support_flicker_steps: int = _f(1, "a foot off the ground for fewer control steps than this does not end the "
                                       "double support that max_double_support_s times (1: any lift ends it, the "
                                       "behaviour of earlier runs; min_hold_steps closes a shuffle's loophole)")
    knee_free_deg: float = _f(75.0, "knee flexion (thigh - shank elevation) that knee_range leaves free, deg; past "
                                    "it the penalty grows linearly to w at the 140 deg limit")
    torso_free_deg: float = _f(5.0, "torso pitch (either way) that torso_lean leaves free, deg; past it the penalty "
                                    "grows linearly to w at healthy_pitch")
    min_swing_s: float = _f(0.3, "the shortest swing (liftoff to touchdown of one leg) that short_swing leaves free, "
                                 "s; shorter ones cost up to w (human swing at 1.2-1.4 m/s: about 0.4 s)")
    cadence_min_spm: float = _f(95.0, "the slowest cadence that cadence leaves free, steps/min (human walking at "
                                      "1.0-1.5 m/s: about 100-125)")
    cadence_max_spm: float = _f(130.0, "the fastest cadence that cadence leaves free, steps/min")
    knee_loading_free_deg: float = _f(25.0, "knee flexion that knee_loading leaves free in the loading of a stance, "
                                            "deg (human: 15-20 at its peak, Perry & Burnfield 2010)")
    loading_s: float = _f(0.15, "how long after a foot touches down knee_loading watches its knee, s (human: "
                                "the first 10-15 % of a 1.1 s cycle)")
    ankle_free_deg: tuple = _f((-25.0, 10.0), "the ankle range (dorsiflexion +) that ankle_range leaves free, deg "
                                              "(the bundled human trials: -22 to 4; the joint's stops: -45 and 25)")
    swing_ankle_free_deg: tuple = _f((-30.0, 5.0), "the ankle range (dorsiflexion +) that swing_ankle leaves free "
                                                   "while the foot is off the ground, deg (the bundled human trials: "
                                                   "-22 to 0 from toe off to heel strike)")
    stance_knee_free_deg: tuple = _f((-10.0, 40.0), "the knee flexion range that stance_knee leaves free while the "
                                                    "foot is on the ground, deg (the bundled human trials: -3 to 38, "
                                                    "the most at toe off)")
    trailing_thigh_free_deg: tuple = _f((-45.0, 0.0), "the thigh elevation range (forward +) that trailing_thigh "
                                                      "leaves free for the trailing leg in double support, deg (the "
                                                      "bundled human trials: -15 to -11 from the other heel strike "
                                                      "to toe off)")
    thigh_speed_free_dps: float = _f(180.0, "the thigh's elevation speed that thigh_speed leaves free, deg/s (the "
                                            "bundled human trials: 166 at the peak of the cycle mean, in mid-swing)")
    pv3_free_percent: float = _f(2.0, "the PV3 of one cycle (heel strike to heel strike) that pv3_excess leaves "
                                      "free, percent; past it the penalty grows linearly to w at 5 points more "
                                      "(issue 6's target: 2.9; humanlike-ppo: 1.1)")
    heel_off_max_deg: float = _f(80.0, "the elevation of the trailing foot at the other leg's touchdown that "
                                       "late_heel_off leaves free, deg (90: flat, less: heel up; the bundled "
                                       "human trials: 70-80 at the six other heel strikes)")
    thigh_free_deg: tuple = _f((-20.0, 25.0), "the thigh elevation range that thigh_range leaves free, deg (the "
                                              "bundled human trials: -15 to 20)")
    gait_clock_spm: float | None = _f(None, "none (the paper's 22 observations), or the cadence of a gait clock, "
                                            "steps/min: a phase that turns once per two steps, whatever the robot "
                                            "does, as a central pattern generator's; the observation gains its sin "
                                            "and cos (24 numbers) and contact_schedule reads it")
    clock_duty_factor: float = _f(0.6, "the share of a clock cycle that contact_schedule asks each foot to be on the "
                                       "ground (human walking: about 0.6); the right leg runs half a cycle behind "
                                       "the left")
    clock_slack: float = _f(0.05, "the share of a cycle either side of each touchdown and liftoff of the schedule "
                                  "in which contact_schedule charges nothing")
    clock_coupling: float = _f(0.0, "the share of its phase error that the gait clock takes up at each touchdown "
                                    "(the touchdown's leg phase against its scheduled 0): 0 a fixed clock, 1 a "
                                    "clock reset by every touchdown (planargait.sim.gait_clock)")
    joint_limit_threshold: float = _f(0.99, "scaled joint position counted as at the limit (the joint term)")
    observation_clip: float = _f(5.0, "observation bound")
    solver_iterations: int = _f(5, "PyBullet solver iterations (Gymperium's)")
    contact_erp: float = _f(0.9, "PyBullet contact ERP (Gymperium's)")
    ground_friction: float = _f(0.8, "ground friction (Gymperium's stadium)")
    ground_restitution: float = _f(0.5, "ground restitution (Gymperium's stadium)")
    foot_contact_tolerance_m: float = _f(0.005, "while a foot touches, each end of it within this height of the "
                                                "ground counts as touching, m")
    max_episode_steps: int | None = _f(None, "time limit in control steps, a wrapper of gymnasium.make (none: "
                                             "the registered 1000)")
    gait_info: bool | None = _f(None, "gait sensing (angles, points, contact, joint states, torques) in info; none: "
                                      "yes, except in training envs (faster)")

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise unknown_name("physics backend", self.backend, BACKENDS)
        if self.planar_unit is not None and self.planar_unit not in ANGLE_UNITS:
            raise unknown_name("angle unit", self.planar_unit, ANGLE_UNITS)
        if not (self.control_dt > 0 and self.substeps >= 1):
            raise InputError(f"control_dt must be > 0 and substeps >= 1, got {self.control_dt}, {self.substeps}")
        if len(self.power_coefs) != 3:
            raise InputError(f"power_coefs must give (hip, knee, ankle), got {self.power_coefs!r}")
        if self.action_mode not in ACTION_MODES:
            raise unknown_name("action mode", self.action_mode, ACTION_MODES)
        if self.reward_floor is not None and not math.isfinite(self.reward_floor):
            raise InputError(f"reward_floor must be a finite number or none, got {self.reward_floor!r}")
        if self.fall_escape_gamma is not None:
            if not 0.0 < self.fall_escape_gamma < 1.0:
                raise InputError(f"fall_escape_gamma must lie in (0, 1) (the learner's discount, e.g. 0.99) or be "
                                 f"none, got {self.fall_escape_gamma!r}")
            if not self.terminate_when_unhealthy:
                raise InputError("fall_escape_gamma charges the losses that a fall ends, and with "
                                 "terminate_when_unhealthy off a fall ends nothing: turn one of them off")
            if self.reward_floor is not None:
                raise InputError("fall_escape_gamma and reward_floor both keep a fall from paying, and the floor "
                                 "would clip the charge away: set one of them to none")
        if len(self.pd_neutral_deg) != 3:
            raise InputError(f"pd_neutral_deg must give (hip, knee, ankle) in deg, got {self.pd_neutral_deg!r}")
        if self.pd_span_deg is not None and (
                len(self.pd_span_deg) != 3 or not all(math.isfinite(v) and v > 0 for v in self.pd_span_deg)):
            raise InputError(f"pd_span_deg must give (hip, knee, ankle) in deg, each > 0, or none; got {self.pd_span_deg!r}")
        for name in ("pd_kp", "pd_kd"):
            value = getattr(self, name)
            if len(value) != 3 or not all(math.isfinite(v) and v >= 0 for v in value):
                raise InputError(f"{name} must give (hip, knee, ankle), each >= 0, got {value!r}")
        if len(self.assist_pitch_gains) != 2 or not all(math.isfinite(v) and v >= 0 for v in self.assist_pitch_gains):
            raise InputError(f"assist_pitch_gains must give (kp, kd), each >= 0, got {self.assist_pitch_gains!r}")
        if len(self.walk_target) != 2:
            raise InputError(f"walk_target must be (x, y), got {self.walk_target!r}")
        for name in ("target_speed_mps", "max_double_support_s", "gait_clock_spm"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InputError(f"{name} must be a positive number or none, got {value!r}")
        if self.support_flicker_steps < 1:
            raise InputError(f"support_flicker_steps must be >= 1, got {self.support_flicker_steps}")
        if not 0.0 <= self.pv3_free_percent < 100.0:
            raise InputError(f"pv3_free_percent must lie in [0, 100), got {self.pv3_free_percent!r}")
        if not 0.0 <= self.knee_free_deg < KNEE_LIMIT_DEG:
            raise InputError(f"knee_free_deg must lie in [0, {KNEE_LIMIT_DEG:g}) deg, got {self.knee_free_deg!r}")
        if not 0.0 <= self.torso_free_deg < math.degrees(self.healthy_pitch):
            raise InputError(f"torso_free_deg must lie in [0, {math.degrees(self.healthy_pitch):.1f}) deg (the alive "
                             f"test), got {self.torso_free_deg!r}")
        if not 0.0 < self.cadence_min_spm < self.cadence_max_spm:
            raise InputError(f"cadence_min_spm and cadence_max_spm must satisfy 0 < min < max steps/min, got "
                             f"{self.cadence_min_spm!r} and {self.cadence_max_spm!r}")
        if not 0.0 <= self.knee_loading_free_deg < KNEE_LIMIT_DEG:
            raise InputError(f"knee_loading_free_deg must lie in [0, {KNEE_LIMIT_DEG:g}) deg, got "
                             f"{self.knee_loading_free_deg!r}")
        if not (math.isfinite(self.loading_s) and self.loading_s > 0):
            raise InputError(f"loading_s must be a positive number of seconds, got {self.loading_s!r}")
        if not 0.0 < self.heel_off_max_deg < 180.0:
            raise InputError(f"heel_off_max_deg must lie in (0, 180) deg (90: a flat foot), got "
                             f"{self.heel_off_max_deg!r}")
        if not self.thigh_speed_free_dps > 0.0:
            raise InputError(f"thigh_speed_free_dps must be > 0 deg/s, got {self.thigh_speed_free_dps!r}")
        for name in ("ankle_free_deg", "swing_ankle_free_deg", "stance_knee_free_deg", "trailing_thigh_free_deg",
                     "thigh_free_deg"):
            value = getattr(self, name)
            if len(value) != 2 or not value[0] < value[1]:
                raise InputError(f"{name} must be [low, high] with low < high, in deg, got {value!r}")
        if not 0.0 <= self.clock_coupling <= 1.0:
            raise InputError(f"clock_coupling must lie in [0, 1], got {self.clock_coupling!r}")
        if not 0.0 < self.clock_duty_factor < 1.0:
            raise InputError(f"clock_duty_factor must lie in (0, 1), got {self.clock_duty_factor!r}")
        if not 0.0 <= self.clock_slack < 0.5 * min(self.clock_duty_factor, 1.0 - self.clock_duty_factor):
            raise InputError(f"clock_slack must lie in [0, half the shorter of stance and swing), got "
                             f"{self.clock_slack!r}")
        if self.max_episode_steps is not None and self.max_episode_steps < 1:
            raise InputError(f"max_episode_steps must be >= 1 or none, got {self.max_episode_steps}")
        if self.planar_min_samples < 1:
            raise InputError(f"planar_min_samples must be >= 1, got {self.planar_min_samples}")

    def updated(self, changes: Mapping[str, Any], source: str = "WalkerConfig", prefix: str = "") -> WalkerConfig:
        """A copy with ``changes`` applied; unknown names and wrong types are one-line errors."""
        names = [f.name for f in dataclasses.fields(self)]
        hints = typing.get_type_hints(WalkerConfig)
        values = {}
        for key, value in changes.items():
            if key not in names:
                raise unknown_name(f"walker setting in {source}:", f"{prefix}{key}", [f"{prefix}{n}" for n in names])
            values[key] = coerce(value, hints[key], f"{prefix}{key}", source)
        return dataclasses.replace(self, **values)

    def to_dict(self) -> dict[str, Any]:
        """Every set field (None left out: TOML has no null), tuples as lists."""
        return {name: list(value) if isinstance(value, tuple) else value
                for name, value in dataclasses.asdict(self).items() if value is not None}


def walker_setting_names() -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(WalkerConfig))
