"""How each reward term is computed: one class per term, with its own state and reset.

:data:`planargait.sim.rewards.TERMS` pairs each class with the term's name, default
weight and doc. :class:`~planargait.sim.walker.WalkerEnv` builds one instance per term
whose weight is not 0, resets them with the episode, and calls each once per control
step with the step's :class:`StepInput`; the call returns the weighted value, which
is ``info["reward_<name>"]``.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from planargait.errors import InputError
from planargait.gait.accumulator import CycleScore, PlanarAccumulator
from planargait.gait.events import HEEL_MAX_S
from planargait.gait.kinematics import ankle_angle_deg, knee_flexion_deg
from planargait.sim.config import KNEE_LIMIT_DEG, WalkerConfig


@dataclass(slots=True)
class StepInput:
    """What the terms read in one control step (after the physics step, before the next action)."""

    step_index: int  # control steps since reset, this one included
    actions: Sequence[float]  # clipped to [-1, 1]
    joint_speeds: Sequence[float]  # rad/s, leg order
    elevation_deg: np.ndarray  # (2, 3): thigh, shank, foot per leg
    pitch_rad: float
    healthy: bool
    advance_m: float  # distance to the walk target, last step's minus this one's
    joints_at_limit: int
    contact: Sequence[bool]  # raw, per leg
    events: tuple  # LegEvent confirmed this step
    points: np.ndarray  # (2, 5, 3): hip, knee, ankle, heel, toe per leg, world m
    contact_s_max: Sequence[float]  # per leg, the toe-most contact along the foot, 0 heel .. 1 toe (NaN: none)
    clock_phase: float = math.nan  # the gait clock's phase of the left leg, 0..1 (NaN: no clock)
    policy_actions: Sequence[float] = ()  # the policy's action clipped to [-1, 1] (in pd mode: the targets)
    scores: list[tuple[str, int, Any]] = field(default_factory=list)  # cycle terms add (name, leg, CycleScore)


class TermCompute:
    """One term's computation: ``term(step) -> weighted value``; ``reset()`` at each episode start.

    ``name`` is the registry's (:func:`planargait.sim.rewards.build_terms` sets it); cycle terms
    label their scores with it.
    """

    name = ""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        self.weight = float(weight)

    def reset(self) -> None:
        pass

    def __call__(self, step: StepInput) -> float:
        raise NotImplementedError


class Alive(TermCompute):
    def __call__(self, step: StepInput) -> float:
        return self.weight if step.healthy else -self.weight


class Fall(TermCompute):
    """A fall, charged once: where the shaping penalties outweigh alive and progress, or a lunge pays
    more than a balance not yet learnt, ending the episode early would otherwise pay."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.reset()

    def reset(self) -> None:
        self.fallen = False

    def __call__(self, step: StepInput) -> float:
        return 0.0 if step.healthy else self.charge()

    def charge(self) -> float:
        """The fall's charge, once an episode (a physics blow-up ends it as a fall does)."""
        if self.fallen:
            return 0.0
        self.fallen = True
        return -self.weight


class Progress(TermCompute):
    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.cap_m = None if config.target_speed_mps is None else config.target_speed_mps * config.control_dt

    def __call__(self, step: StepInput) -> float:
        advance = step.advance_m
        if self.cap_m is not None:
            # Pays most at the target speed and less either side: faster is not better.
            advance = min(advance, 2.0 * self.cap_m - advance)
        return self.weight * advance


class JointLimit(TermCompute):
    def __call__(self, step: StepInput) -> float:
        return -self.weight * step.joints_at_limit


class Electricity(TermCompute):
    def __call__(self, step: StepInput) -> float:
        power = sum(abs(x * 0.1 * speed) for x, speed in zip(step.actions, step.joint_speeds))
        return -self.weight * power / 6.0


class Torque(TermCompute):
    def __call__(self, step: StepInput) -> float:
        return -self.weight * sum(x * x for x in step.actions) / 6.0


class KneeRange(TermCompute):
    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.free_deg = float(config.knee_free_deg)

    def __call__(self, step: StepInput) -> float:
        elevation = step.elevation_deg
        excess = sum(max(0.0, elevation[leg, 0] - elevation[leg, 1] - self.free_deg) for leg in (0, 1))
        return -self.weight * float(excess) / (2.0 * (KNEE_LIMIT_DEG - self.free_deg))


class SegmentRange(TermCompute):
    """An angle of each leg outside a free range ``[low, high]`` (deg, the WalkerConfig field
    ``free_range_field``): -w x the mean over legs of the excess past the nearer edge, in units of
    ``RANGE_SCALE_DEG``, each leg's at most 1. Subclasses say which angle, and with ``counted_contact``
    which legs count: the others add 0 to the mean over both legs."""

    free_range_field = ""
    counted_contact: bool | None = None  # None: every leg; False: a foot off the ground, True: on it (raw contact)

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        low, high = getattr(config, self.free_range_field)
        self.free_deg = (float(low), float(high))

    def angle_deg(self, elevation_deg: np.ndarray) -> float:
        """The angle of one leg from its ``(3,)`` thigh, shank and foot elevation angles."""
        raise NotImplementedError

    def counts(self, step: StepInput, leg: int) -> bool:
        return self.counted_contact is None or bool(step.contact[leg]) == self.counted_contact

    def __call__(self, step: StepInput) -> float:
        low, high = self.free_deg
        excess = 0.0
        for leg in (0, 1):
            if not self.counts(step, leg):
                continue
            angle = self.angle_deg(step.elevation_deg[leg])
            excess += min(1.0, max(0.0, low - angle, angle - high) / RANGE_SCALE_DEG)
        return -self.weight * excess / 2.0


RANGE_SCALE_DEG = 20.0  # an angle this far past its free range costs the full weight


class AnkleRange(SegmentRange):
    """The ankle (dorsiflexion +) outside ``ankle_free_deg``: a walker that swings its ankle from one
    joint stop to the other (-45 to 25 deg) against the human's -22 to 4."""

    free_range_field = "ankle_free_deg"

    def angle_deg(self, elevation_deg: np.ndarray) -> float:
        return float(ankle_angle_deg(elevation_deg))


class SwingAnkle(AnkleRange):
    """The ankle of a swinging foot outside ``swing_ankle_free_deg``: the walkers that come nearest
    the human bring the foot flat by mid-swing on an ankle dorsiflexed 20-25 deg (pd19 s2 at 80 % of
    the cycle), where a human's ankle stays plantarflexed until terminal swing (-22 to 0 deg from toe
    off to heel strike in the bundled trials) and the knee alone clears the toe. Unlike ankle_range it
    leaves the stance alone, where the ankle carries the body."""

    free_range_field = "swing_ankle_free_deg"
    counted_contact = False


class StanceKnee(SegmentRange):
    """The knee of a foot on the ground flexed past ``stance_knee_free_deg``: the walkers that come
    nearest the human bend the trailing knee 8-10 % of the cycle early, 50-70 deg while its toe is
    still down (pd19 s1, pd22 s0), and their swing ends early; a human's knee reaches about 38 deg
    by toe off (the bundled trials) and flexes further only in the air."""

    free_range_field = "stance_knee_free_deg"
    counted_contact = True

    def angle_deg(self, elevation_deg: np.ndarray) -> float:
        return float(knee_flexion_deg(elevation_deg))


THIGH_SPEED_SCALE_DPS = 100.0  # a thigh this much faster than its free speed costs the full weight


class ThighSpeed(TermCompute):
    """A thigh that swings faster than ``thigh_speed_free_dps``: the walkers nearest the human swing
    the leg through its arc in a tenth to a fifth of a cycle less than a human, with the thigh's
    cycle-mean speed peaking at 200-320 deg/s against the bundled trials' 166, and then wait for the
    touchdown with the foot flat. The speed is the change of the thigh's elevation over a control step."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.free_dps = float(config.thigh_speed_free_dps)
        self.dt = float(config.control_dt)
        self.reset()

    def reset(self) -> None:
        self.previous_deg: tuple[float, float] | None = None

    def __call__(self, step: StepInput) -> float:
        thigh_deg = (float(step.elevation_deg[0, 0]), float(step.elevation_deg[1, 0]))
        previous_deg, self.previous_deg = self.previous_deg, thigh_deg
        if previous_deg is None:
            return 0.0
        excess = sum(min(1.0, max(0.0, abs(now - before) / self.dt - self.free_dps) / THIGH_SPEED_SCALE_DPS)
                     for now, before in zip(thigh_deg, previous_deg))
        return -self.weight * excess / 2.0


class ThighRange(SegmentRange):
    """The thigh's elevation angle outside ``thigh_free_deg``: a walker that reaches its thigh 35-80 deg
    forward in late swing (over-striding) against the human's 20."""

    free_range_field = "thigh_free_deg"

    def angle_deg(self, elevation_deg: np.ndarray) -> float:
        return float(elevation_deg[0])


class TrailingThigh(ThighRange):
    """The trailing leg's thigh outside ``trailing_thigh_free_deg`` while both feet are on the ground (the
    trailing leg: the one whose ankle is further back). A human's trailing thigh stays behind the hip until
    its toe leaves the ground (-15 to -11 deg from the other heel strike to toe off in the bundled trials);
    the walkers that swing early pull it 5-20 deg ahead with the toe still down (pd27 s0 and pd28 s0: 18 deg
    at lift off, the foot past vertical), and lift off late into a swing that is already half done."""

    free_range_field = "trailing_thigh_free_deg"

    def counts(self, step: StepInput, leg: int) -> bool:
        ankle_x_m = step.points[:, 2, 0]
        return bool(step.contact[0] and step.contact[1]) and ankle_x_m[leg] < ankle_x_m[1 - leg]


class TorsoLean(TermCompute):
    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.free_deg = float(config.torso_free_deg)
        self.limit_deg = math.degrees(config.healthy_pitch)

    def __call__(self, step: StepInput) -> float:
        lean = max(0.0, abs(math.degrees(step.pitch_rad)) - self.free_deg)
        return -self.weight * min(lean, self.limit_deg) / (self.limit_deg - self.free_deg)


class Support(TermCompute):
    """Pays single and double support, charges flight and (with ``max_double_support_s``) long double
    support. A foot off the ground for fewer than ``support_flicker_steps`` control steps does not end
    double support: otherwise a shuffle that flickers a foot restarts the clock and is paid for
    standing on both feet."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.dt = float(config.control_dt)
        self.max_double_support_s = config.max_double_support_s
        self.flicker_steps = int(config.support_flicker_steps)
        self.reset()

    def reset(self) -> None:
        self.double_support_steps = 0
        self.off_steps = [self.flicker_steps, self.flicker_steps]  # control steps each foot has been off

    def __call__(self, step: StepInput) -> float:
        feet = sum(map(bool, step.contact))
        for leg in (0, 1):
            self.off_steps[leg] = 0 if step.contact[leg] else self.off_steps[leg] + 1
        both_down = all(off < self.flicker_steps for off in self.off_steps)
        self.double_support_steps = self.double_support_steps + 1 if both_down else 0
        if self.max_double_support_s is not None and self.double_support_steps * self.dt > self.max_double_support_s:
            feet = 0
        return self.weight * (feet - 1)


class FootStrike(TermCompute):
    def __call__(self, step: StepInput) -> float:
        # Penalties only: a bonus per event would pay for many short steps.
        return -self.weight * sum(1 for e in step.events if e.kind == "touchdown" and not e.heel_strike)


class ToeOff(TermCompute):
    def __call__(self, step: StepInput) -> float:
        return -self.weight * sum(1 for e in step.events if e.kind == "liftoff" and not e.toe_off)


class HeelBonus(TermCompute):
    def __call__(self, step: StepInput) -> float:
        return self.weight * sum(1 for e in step.events if e.kind == "touchdown" and e.heel_strike)


class StepRhythm(TermCompute):
    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.reset()

    def reset(self) -> None:
        # (leg, control step, duration of the step it ended) of the last touchdown; leg -1 before the first.
        self.last_touchdown = (-1, 0, 0)

    def __call__(self, step: StepInput) -> float:
        total = 0.0
        for event in step.events:
            if event.kind == "touchdown":
                total -= self.weight * self.unevenness(event, step.step_index)
        return total

    def unevenness(self, touchdown, step_index: int) -> float:
        """1 - min(T, T')/max(T, T') of alternate steps T, T'; 1 for a repeated leg; 0 before two steps."""
        when = step_index - touchdown.delay_steps
        last_leg, last_when, last_step = self.last_touchdown
        if last_leg < 0 or last_leg == touchdown.leg:
            self.last_touchdown = (touchdown.leg, when, 0)
            return 0.0 if last_leg < 0 else 1.0
        length = when - last_when
        self.last_touchdown = (touchdown.leg, when, length)
        if last_step <= 0 or length <= 0:
            return 0.0
        return 1.0 - min(length, last_step) / max(length, last_step)


class SwingRhythm(TermCompute):
    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.reset()

    def reset(self) -> None:
        self.liftoff_step = [-1, -1]  # control step of each leg's last liftoff (-1: none yet)
        self.swing_steps = [0, 0]  # duration of each leg's last swing (0: none yet)

    def __call__(self, step: StepInput) -> float:
        total = 0.0
        for event in step.events:
            if event.kind == "liftoff":
                self.liftoff_step[event.leg] = step.step_index - event.delay_steps
            else:
                total -= self.weight * self.unevenness(event, step.step_index)
        return total

    def unevenness(self, touchdown, step_index: int) -> float:
        """1 - min(S, S')/max(S, S'): this leg's swing time S against the other leg's last, S'."""
        leg = touchdown.leg
        if self.liftoff_step[leg] < 0:
            return 0.0
        swing = step_index - touchdown.delay_steps - self.liftoff_step[leg]
        self.swing_steps[leg] = swing
        other = self.swing_steps[1 - leg]
        if swing <= 0 or other <= 0:
            return 0.0
        return 1.0 - min(swing, other) / max(swing, other)


class ShortSwing(TermCompute):
    """Per touchdown, the swing it ended against ``min_swing_s``: a shuffle, a stutter and a dragged toe
    all land after short swings."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.min_swing_steps = float(config.min_swing_s) / float(config.control_dt)
        self.reset()

    def reset(self) -> None:
        self.liftoff_step = [-1, -1]

    def __call__(self, step: StepInput) -> float:
        total = 0.0
        for event in step.events:
            when = step.step_index - event.delay_steps
            if event.kind == "liftoff":
                self.liftoff_step[event.leg] = when
            elif self.liftoff_step[event.leg] >= 0:
                swing = when - self.liftoff_step[event.leg]
                total -= self.weight * max(0.0, 1.0 - swing / self.min_swing_steps)
        return total


class FootSlide(TermCompute):
    """A foot in contact that moves along the ground: a slipping stance or a dragged swing.

    Its speed is the slower of its two ends: a foot that rolls over its heel or its toe
    keeps that end still, a dragged or sliding foot moves both."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.dt = float(config.control_dt)
        self.reset()

    def reset(self) -> None:
        self.last_ends_x: list[tuple[float, float] | None] = [None, None]

    def __call__(self, step: StepInput) -> float:
        total = 0.0
        for leg in (0, 1):
            ends_x = (float(step.points[leg, 3, 0]), float(step.points[leg, 4, 0]))
            last = self.last_ends_x[leg]
            if step.contact[leg] and last is not None:
                speed = min(abs(ends_x[0] - last[0]), abs(ends_x[1] - last[1])) / self.dt
                total += min(speed, FOOT_SLIDE_CAP_MPS)
            self.last_ends_x[leg] = ends_x
        return -self.weight * total


FOOT_SLIDE_CAP_MPS = 3.0  # a physics glitch of one step costs no more than a fast drag


class StanceClock:
    """Control steps each foot has been in raw contact, this one included (0 in the air)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.steps = [0, 0]

    def update(self, contact: Sequence[bool]) -> list[int]:
        self.steps = [steps + 1 if touching else 0 for steps, touching in zip(self.steps, contact)]
        return self.steps


class ContactSchedule(TermCompute):
    """A foot on the ground when the gait clock says swing, or in the air when it says stance.

    Each leg's stance is the first ``clock_duty_factor`` of its clock cycle, the right leg
    half a cycle behind the left. It fixes when the feet touch and leave, two gait features
    (cadence and duty factor), and nothing of how the joints move."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        if config.gait_clock_spm is None:
            raise InputError("the contact_schedule term needs a gait clock: set env.gait_clock_spm (steps/min), "
                             "or give contact_schedule weight 0")
        self.duty = float(config.clock_duty_factor)
        self.slack = float(config.clock_slack)

    def __call__(self, step: StepInput) -> float:
        wrong = 0
        for leg in (0, 1):
            phase = (step.clock_phase + 0.5 * leg) % 1.0
            to_transition = min(phase, 1.0 - phase, abs(phase - self.duty))
            if to_transition >= self.slack and bool(step.contact[leg]) != (phase < self.duty):
                wrong += 1
        return -self.weight * 0.5 * wrong


class HeelRock(TermCompute):
    """A stance spent on the heel alone, the toe held up: humans bring the foot flat within about
    0.1 s of heel strike (the end of loading response) and stay on it until heel off."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.free_steps = float(config.loading_s) / float(config.control_dt)
        self.stance = StanceClock()

    def reset(self) -> None:
        self.stance.reset()

    def __call__(self, step: StepInput) -> float:
        rocking = 0
        contact_steps = self.stance.update(step.contact)
        for leg in (0, 1):
            on_heel_alone = step.contact[leg] and step.contact_s_max[leg] <= HEEL_MAX_S
            rocking += int(on_heel_alone and contact_steps[leg] > self.free_steps)
        return -self.weight * rocking


class LateHeelOff(TermCompute):
    """Per touchdown, the other foot if it is still flat on the ground: a human's trailing heel has
    risen before the leading heel strikes (heel off at about 30-40 % of the cycle, the other heel
    strike at 50 %, the foot then pitched 10-20 deg toe down in the bundled trials), where a walker
    that keeps it flat rolls over a dorsiflexed ankle and pushes off late."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.max_deg = float(config.heel_off_max_deg)
        self.reset()

    def reset(self) -> None:
        # Events are confirmed a few steps after they happen: the feet as they were then.
        self.history: deque[tuple[tuple[float, float], tuple[bool, ...]]] = deque(maxlen=32)

    def __call__(self, step: StepInput) -> float:
        elevation = step.elevation_deg
        self.history.append(((float(elevation[0, 2]), float(elevation[1, 2])), tuple(step.contact)))
        total = 0.0
        for event in step.events:
            if event.kind != "touchdown":
                continue
            foot_deg, contact = self.history[-1 - min(event.delay_steps, len(self.history) - 1)]
            other = 1 - event.leg
            if contact[other]:
                total -= self.weight * min(1.0, max(0.0, foot_deg[other] - self.max_deg) / 10.0)
        return total


class FallEscape:
    """The losses that a fall ends (``WalkerConfig.fall_escape_gamma``): once the shaping penalties
    outweigh what a walk pays, the reward per step is negative, ending the episode pays, and a walker
    that has learnt to walk collapses into early falls (RESULTS, the forty-second recipe). At the
    first unhealthy step it charges the episode's mean reward per step so far, if negative, over the
    discounted steps that follow, gamma / (1 - gamma): the infinite horizon, as a learner that
    bootstraps at the time limit sees it. A fall then costs about the fall term's weight more than
    going on at that rate, and while the reward per step is positive it charges nothing."""

    def __init__(self, gamma: float) -> None:
        self.horizon_steps = gamma / (1.0 - gamma)
        self.reset()

    def reset(self) -> None:
        self.reward_total = 0.0
        self.steps = 0
        self.charged = False

    def __call__(self, reward_without_fall: float, healthy: bool) -> float:
        """The charge for this step, given its reward less the fall term."""
        if self.charged:
            return 0.0
        if healthy:
            self.reward_total += reward_without_fall
            self.steps += 1
            return 0.0
        self.charged = True
        if self.steps == 0:
            return 0.0
        return min(0.0, self.reward_total / self.steps) * self.horizon_steps


class ActionRate(TermCompute):
    """How far the policy's action moved in one control step: a bang-bang policy swings its targets
    from end to end within a step or two, where a human's joints move smoothly (legged_gym's
    action_rate term)."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.reset()

    def reset(self) -> None:
        self.previous = None

    def __call__(self, step: StepInput) -> float:
        previous, self.previous = self.previous, step.policy_actions
        if previous is None:
            return 0.0
        change = sum((x - y) * (x - y) for x, y in zip(step.policy_actions, previous))
        return -self.weight * change / (4.0 * len(previous))


class Cadence(TermCompute):
    """Per touchdown after one of the other leg, the cadence of that step against a human band: a
    shuffle steps too often, an over-stride or a long stance too rarely. The charge is per second of
    the step, so that fewer, longer steps off the band cost as much per second as many short ones."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.dt = float(config.control_dt)
        self.band_spm = (float(config.cadence_min_spm), float(config.cadence_max_spm))
        self.reset()

    def reset(self) -> None:
        self.last_touchdown = (-1, 0)  # (leg, control step); leg -1 before the first

    def __call__(self, step: StepInput) -> float:
        total = 0.0
        for event in step.events:
            if event.kind != "touchdown":
                continue
            when = step.step_index - event.delay_steps
            last_leg, last_when = self.last_touchdown
            self.last_touchdown = (event.leg, when)
            if last_leg < 0 or last_leg == event.leg or when <= last_when:
                continue  # step_rhythm charges a repeated leg
            step_s = (when - last_when) * self.dt
            total -= self.weight * self.off_band(60.0 / step_s) * step_s
        return total

    def off_band(self, cadence_spm: float) -> float:
        """0 inside the band, growing with the log ratio to its nearer edge: 1 at about 28 % outside."""
        nearest = min(max(cadence_spm, self.band_spm[0]), self.band_spm[1])
        return min(1.0, CADENCE_SLOPE * abs(math.log(cadence_spm / nearest)))


CADENCE_SLOPE = 4.0  # per unit of |ln(cadence / band edge)|


class KneeLoading(TermCompute):
    """The knee of a foot that has just touched down: humans land on an almost straight knee and bend it
    15-20 deg as the weight comes on; a walker that lands bent carries its weight on a flexed knee."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.free_deg = float(config.knee_loading_free_deg)
        self.loading_steps = float(config.loading_s) / float(config.control_dt)
        self.stance = StanceClock()

    def reset(self) -> None:
        self.stance.reset()

    def __call__(self, step: StepInput) -> float:
        excess = 0.0
        contact_steps = self.stance.update(step.contact)
        for leg in (0, 1):
            if 0 < contact_steps[leg] <= self.loading_steps:
                knee_deg = step.elevation_deg[leg, 0] - step.elevation_deg[leg, 1]
                excess += max(0.0, float(knee_deg) - self.free_deg)
        return -self.weight * excess / (2.0 * (KNEE_LIMIT_DEG - self.free_deg))


class Planar(TermCompute):
    """The paper's term: scored at each heel strike on the angles since that leg's last one."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.accumulator = PlanarAccumulator(measure="eps", unit=planar_unit, k_planar=weight,
                                             min_samples=int(config.planar_min_samples))

    def reset(self) -> None:
        self.accumulator.reset()

    def __call__(self, step: StepInput) -> float:
        total = 0.0
        for event in step.events:
            if event.kind == "touchdown" and event.heel_strike:
                score = self.accumulator.close_cycle(event.leg, keep_last=event.delay_steps)
                total += score.reward
                step.scores.append((self.name, event.leg, score))
        self.accumulator.append(step.elevation_deg)
        return total


class CycleTerm(TermCompute):
    """A term of complete cycles only: the buffer before a leg's first heel strike is not scored."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        super().__init__(weight, config, planar_unit)
        self.accumulator = self.make_accumulator(weight, int(config.planar_min_samples))
        self.seen = [False, False]

    def make_accumulator(self, weight: float, min_samples: int) -> PlanarAccumulator:
        raise NotImplementedError

    def rescore(self, score: CycleScore) -> CycleScore:
        """The score this term pays for one cycle (default: the accumulator's)."""
        return score

    def reset(self) -> None:
        self.accumulator.reset()
        self.seen = [False, False]

    def __call__(self, step: StepInput) -> float:
        total = 0.0
        for event in step.events:
            if event.kind == "touchdown" and event.heel_strike:
                score = self.accumulator.close_cycle(event.leg, keep_last=event.delay_steps)
                if self.seen[event.leg]:
                    score = self.rescore(score)
                    total += score.reward
                    step.scores.append((self.name, event.leg, score))
                self.seen[event.leg] = True
        self.accumulator.append(step.elevation_deg)
        return total


class PlaneVariance(CycleTerm):
    def make_accumulator(self, weight: float, min_samples: int) -> PlanarAccumulator:
        return PlanarAccumulator(measure="pv3", k_planar=weight, min_samples=min_samples)


class PlaneNormal(CycleTerm):
    def make_accumulator(self, weight: float, min_samples: int) -> PlanarAccumulator:
        from planargait.gait.reference import human_kinematic_reference

        return PlanarAccumulator(measure="u3", k_planar=weight, min_samples=min_samples,
                                 reference_u3=human_kinematic_reference().u3)


PV3_EXCESS_SPAN_PERCENT = 5.0


class PlaneVarianceExcess(CycleTerm):
    """A penalty, not a bonus: pv3's positive pay per cycle is a bonus for cycling that a walker can farm, and
    it changes by only w/100 per point of PV3."""

    def __init__(self, weight: float, config: WalkerConfig, planar_unit: str) -> None:
        self.free_percent = float(config.pv3_free_percent)
        super().__init__(weight, config, planar_unit)

    def make_accumulator(self, weight: float, min_samples: int) -> PlanarAccumulator:
        return PlanarAccumulator(measure="pv3", k_planar=1.0, min_samples=min_samples)

    def rescore(self, score: CycleScore) -> CycleScore:
        if not math.isfinite(score.pv3):
            return replace(score, reward=0.0)
        excess = min(1.0, max(0.0, score.pv3 - self.free_percent) / PV3_EXCESS_SPAN_PERCENT)
        return replace(score, reward=-self.weight * excess)
