"""The simulated walker of Yamano et al. (2024): Gymnasium env on PyBullet (SPEC 1.1-1.3, 2)."""

from __future__ import annotations

import math
import os
import textwrap
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from planargait.errors import InputError, unknown_name
from planargait.gait.events import StreamingContactEvents
from planargait.sim import robot
from planargait.sim.config import WalkerConfig, walker_setting_names
from planargait.sim.gait_clock import phase_after_touchdowns
from planargait.sim.reward_terms import Fall, FallEscape, Progress, StepInput, Support
from planargait.sim.rewards import TERM_NAMES, build_terms, resolve_reward, term_table
from planargait.sim.sensing import Sensing

RESET_OPTIONS = ("qpos", "qvel")
OBS_SIZE = 22  # the paper's observation (the Gymperium layout)
CLOCK_OBS_SIZE = OBS_SIZE + 2  # with a gait clock: sin and cos of its phase
_REWARD_KEYS = tuple(f"reward_{name}" for name in TERM_NAMES)
_PROCESS_LOCAL = ("_physics", "_physics_pid", "_sense")


class WalkerEnv(gym.Env):
    r"""Planar biped walker2d on PyBullet with the rewards and gait sensing of Yamano et al. (2024).

    ## Description
    PyBullet Gymperium's ``Walker2DPyBulletEnv-v0`` (the same MJCF, shipped in the
    package), with the paper's human joint ranges (Table 2) and its reward for
    *planar covariation* of the thigh, shank and foot elevation angles, paid when
    a heel lands. Registered as ``planargait/Walker2D-v0`` (``max_episode_steps=1000``).
    One control step is ``control_dt`` = 0.0165 s = ``substeps`` (4) physics steps.
    Every PyBullet instance runs in DIRECT mode (no display), one ``BulletClient``
    per environment, created lazily in the process that first resets or renders.

    Leg order everywhere: 0 = left, 1 = right (the MJCF's unsuffixed chain is the
    right leg). Joint coordinates: hinge axis -y; positive = distal segment rotates
    forward/up (hip flexion +, knee flexion -, ankle dorsiflexion +).

    ## Action Space
    ``Box(-1, 1, (6,), float32)``; torque = ``power`` x power_coef x clip(a, -1, 1).
    Out-of-range actions are clipped (the clipped action also enters the costs);
    a non-finite action raises ``ValueError`` before the simulation is touched.
    With ``action_mode="pd"`` an action is a joint target instead: ``pd_neutral_deg`` (a
    standing pose) + a x ``pd_span_deg`` (none: half the joint's range), held within the range;
    the torque is ``pd_kp`` (target - angle) - ``pd_kd`` x speed, computed once per control step
    and held within the same limits; the effort costs then read torque / limit in place of the action.

    | Num | Action                    | Joint (MJCF)       | power_coef | Max torque (N m) |
    |-----|---------------------------|--------------------|------------|------------------|
    | 0   | left hip torque           | thigh_left_joint   | 100        | 40               |
    | 1   | left knee torque          | leg_left_joint     | 100        | 40               |
    | 2   | left ankle torque         | foot_left_joint    | 30         | 12               |
    | 3   | right hip torque          | thigh_joint        | 100        | 40               |
    | 4   | right knee torque         | leg_joint          | 100        | 40               |
    | 5   | right ankle torque        | foot_joint         | 30         | 12               |

    ## Observation Space
    ``Box(-5, 5, (22,), float32)``, the Gymperium layout, clipped to +-``observation_clip``:

    | Num   | Observation                                                      | Unit      |
    |-------|------------------------------------------------------------------|-----------|
    | 0     | torso height minus its height at reset                           | m         |
    | 1     | sin(angle to the walk target - yaw)                              |           |
    | 2     | cos(angle to the walk target - yaw)                              |           |
    | 3-5   | 0.3 x torso velocity (vx, vy, vz) in the yaw frame               | m/s x 0.3 |
    | 6     | torso roll                                                       | rad       |
    | 7     | torso pitch (+ = leaning forward)                                | rad       |
    | 8-19  | per joint in leg order: position scaled to -1..1 between its     |           |
    |       | limits, then 0.1 x joint speed (8 = left hip position, 9 = left  | , rad/s   |
    |       | hip speed, ..., 18 = right ankle position, 19 = its speed)       | x 0.1     |
    | 20-21 | foot-ground contact, left, right (0 or 1, raw, not debounced)    |           |
    | 22-23 | with ``gait_clock_spm`` only: sin, cos of 2 pi x the gait clock's |           |
    |       | phase of the left leg (the right leg is half a cycle behind)     |           |

    ## Rewards
    Named terms (``planargait.sim.rewards``); the reward is their sum, each is in
    ``info["reward_<name>"]`` (0.0 when off). Presets (``reward=``): ``proposed``
    (alive, progress, joint, planar in rad), ``comparative`` (the stock Walker2D
    reward: alive, progress, joint, electricity, torque), and the ablations
    ``planar_deg`` (eps in deg), ``heel_bonus`` and ``pv3``, and ``humanlike``
    (below). Override any weight
    by name with ``reward_weights={"planar": 5.0}``.

{reward_table}

    foot_strike, toe_off, step_rhythm and support are not the paper's; the
    ``humanlike`` preset (proposed plus these four) asks for the gait events
    directly, pair it with ``target_speed_mps``. The table is generated from
    :data:`planargait.sim.rewards.TERMS`, which pairs each term with the class in
    :mod:`planargait.sim.reward_terms` that computes it (its state, reset and value per step).
    The event terms are penalties only: a first version that also paid +w per heel
    strike, toe off and even step was farmed by stepping in place every 0.15 s.

    The buffer before a leg's first heel strike is scored by ``planar`` (as in the
    paper) but not by ``pv3`` (not a complete cycle). Heel strikes are confirmed
    ``min_hold_steps - 1`` steps after they happened, so the planar and pv3 terms
    arrive that many steps late; the cycle's samples end at the strike itself.

    ## Gait Events
    From the raw foot contact and its span along the foot, the gait core's
    :class:`~planargait.gait.events.StreamingContactEvents` (SPEC 2.2): a change of
    contact counts once held for ``min_hold_steps`` (3) control steps and is
    reported then, dated ``delay_steps`` back. Heel strike: touchdown with every
    contact at s <= 1/3; flat: at both ends; toe strike: s >= 2/3 only; toe off:
    liftoff from s >= 2/3. The ground is the flat plane z = 0.

    ## Starting State
    Torso upright at z = 1.25 m; every joint at U(-``reset_noise_scale``,
    ``reset_noise_scale``) rad, zero velocity. ``reset(options={"qpos": q, "qvel": v})``
    places the robot exactly instead (no noise): 9 generalized coordinates, as in
    MuJoCo's walker2d: root x (m), root z (m; the torso height at zero pitch),
    torso pitch (rad, + forward), then the six joints in leg order (rad); ``qvel``
    their rates (default zero); ``planargait.sim.robot.pose_qpos(hip_deg, knee_deg,
    ankle_deg, clearance_m, ...)`` builds them from joint angles and a height of
    the lowest foot point above the ground (e.g. a foot dropped toes-up). :meth:`set_state`
    does the same mid-episode. Every reset rebuilds PyBullet's contact caches, so
    a seeded reset gives the same episode after any history.

    ## Episode End
    Terminated when the robot fell (alive = -1) if ``terminate_when_unhealthy``,
    or on a physics blow-up (non-finite state: ``info["physics_blowup"]`` True,
    observation zeros, alive term -w, the fall term charged as for a fall, others 0). Truncated at 1000 steps by the
    registered ``TimeLimit``.

    ## Info
    Per step (and at reset, without the reward terms): ``reward_<term>`` for every
    term in the registry (0.0 when off); ``elevation_deg`` (2, 3) thigh, shank, foot elevation angles (deg,
    SPEC 2.1) from ``points`` (2, 5, 3) hip, knee, ankle (joint frames), heel and toe
    (the foot capsule's two ends: heel at the ankle, toe 0.2 m along the foot);
    ``contact`` (2,) bool raw foot-ground contact; ``contact_s_min``/``contact_s_max``
    (2,) contact locations along the foot (0 = heel, 1 = toe; -1 without contact, so
    that infos compare equal, as Gymnasium's checker requires; ``trajectory.npz``
    stores NaN there as SPEC 4 says):
    the projections of PyBullet's contact points on the heel->toe axis, clipped to
    [0, 1], plus each foot end within ``foot_contact_tolerance_m`` of the ground;
    ``events``: the :class:`~planargait.gait.events.LegEvent` confirmed this step;
    ``cycle_scores``: ``(term, leg, CycleScore)`` of the cycles scored this step;
    ``torso_xyz``, ``torso_pitch``, ``x_position``, ``joint_angles`` (rad),
    ``joint_speeds`` (rad/s), ``torques`` (N m), ``physics_blowup``.

    ## Arguments
    Every constant of the paper is an argument with the paper's value as default;
    see ``__init__``. Rendering: ``render_mode="rgb_array"`` gives a
    ``(height, width, 3)`` uint8 side view that follows the torso (PyBullet's
    TinyRenderer, no display or GPU), left leg red.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 61}

    def __init__(
        self,
        reward: str = "proposed",
        reward_weights: Mapping[str, float] | None = None,
        config: WalkerConfig | None = None,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
        camera_distance: float = 3.0,
        **settings: Any,
    ) -> None:
        """Create the environment (no simulator yet: that starts at the first reset).

        Args:
            reward: preset, one of ``proposed``, ``comparative``, ``planar_deg``,
                ``heel_bonus``, ``pv3``, ``humanlike``.
            reward_weights: ``{term: weight}`` overrides, by the names of
                :data:`planargait.sim.rewards.TERMS` (the table of reward terms in the class docstring).
            config: the physics, sensing and reward-shape settings
                (:class:`~planargait.sim.config.WalkerConfig`, whose fields document
                each one); ``settings`` given by name override it, for example
                ``WalkerEnv(min_hold_steps=1, target_speed_mps=1.3)``.
            render_mode: None or ``"rgb_array"``; width, height: image size in pixels;
                camera_distance: m from the torso, on the robot's right side.

        Raises:
            InputError: unknown argument, preset, term, unit or joint (the message
                lists the valid ones), or an invalid value.
        """
        unknown = sorted(set(settings) - set(walker_setting_names()))
        if unknown:
            raise unknown_name("WalkerEnv argument", unknown[0], _argument_names())
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise unknown_name("render mode", render_mode, self.metadata["render_modes"])
        config = (config if config is not None else WalkerConfig()).updated(settings, source="WalkerEnv")
        self.config = config
        self.reward_config = resolve_reward(reward, reward_weights, config.planar_unit)
        self.joint_ranges_deg = robot.resolve_joint_ranges(config.joint_ranges)
        if int(width) < 1 or int(height) < 1:
            raise InputError(f"render size must be positive, got {width} x {height}")
        self.control_dt = float(config.control_dt)
        self.substeps = int(config.substeps)
        self.gravity = float(config.gravity)
        self.power = float(config.power)
        self.power_coefs = tuple(float(c) for c in config.power_coefs)
        self.reset_noise_scale = float(config.reset_noise_scale)
        self.healthy_z = float(config.healthy_z)
        self.healthy_pitch = float(config.healthy_pitch)
        self.terminate_when_unhealthy = bool(config.terminate_when_unhealthy)
        self._reward_floor = None if config.reward_floor is None else float(config.reward_floor)
        self._assist_gains = (None if not any(config.assist_pitch_gains)
                              else tuple(float(v) for v in config.assist_pitch_gains))
        self._assist_scale = 0.0
        self.walk_target = tuple(float(v) for v in config.walk_target)
        self.joint_limit_threshold = float(config.joint_limit_threshold)
        self.observation_clip = float(config.observation_clip)
        self.solver_iterations = int(config.solver_iterations)
        self.contact_erp = float(config.contact_erp)
        self.ground_friction = float(config.ground_friction)
        self.ground_restitution = float(config.ground_restitution)
        self.foot_contact_tolerance_m = float(config.foot_contact_tolerance_m)
        self.gait_info = config.gait_info is not False
        self.planar_min_samples = int(config.planar_min_samples)
        self.min_hold_steps = max(int(config.min_hold_steps), 1)
        self.render_mode = render_mode
        self.width = int(width)
        self.height = int(height)
        self.camera_distance = float(camera_distance)
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.control_dt))}

        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        clip = self.observation_clip
        self.clock_cycles_per_step = (None if config.gait_clock_spm is None
                                      else float(config.gait_clock_spm) / 120.0 * self.control_dt)
        self.clock_coupling = float(config.clock_coupling)
        self._clock_locks = self.clock_coupling > 0.0 and self.clock_cycles_per_step is not None
        n_obs = OBS_SIZE if self.clock_cycles_per_step is None else CLOCK_OBS_SIZE
        self.observation_space = spaces.Box(-clip, clip, (n_obs,), np.float32)

        lower, upper = robot.ranges_rad_leg_order(self.joint_ranges_deg)
        self.joint_lower_rad = np.array(lower)
        self.joint_upper_rad = np.array(upper)
        self._joint_mid = 0.5 * (self.joint_lower_rad + self.joint_upper_rad)
        self._joint_inv_half = 2.0 / (self.joint_upper_rad - self.joint_lower_rad)
        self._joint_mid_list = self._joint_mid.tolist()
        self._joint_inv_half_list = self._joint_inv_half.tolist()
        self.torque_limits = self.power * np.array(self.power_coefs + self.power_coefs)
        self._torque_limit_list = self.torque_limits.tolist()
        self.action_mode = config.action_mode
        span_rad = ([1.0 / inv_half for inv_half in self._joint_inv_half_list] if config.pd_span_deg is None
                    else [math.radians(span_deg) for span_deg in config.pd_span_deg * 2])
        self._pd_gains = None if self.action_mode != "pd" else [(kp, kd, math.radians(neutral_deg), span, lower, upper, limit)
                          for kp, kd, neutral_deg, span, lower, upper, limit in zip(
                              config.pd_kp * 2, config.pd_kd * 2, config.pd_neutral_deg * 2,
                              span_rad, lower, upper, self._torque_limit_list)]

        self.reward_names = TERM_NAMES
        self._w = dict(self.reward_config.weights)
        self._terms = build_terms(self.reward_config, config)
        self._term_keys = [f"reward_{term.name}" for term in self._terms]
        self._term_scales = [1.0] * len(self._terms)
        self._fall_escape = None
        if config.fall_escape_gamma is not None:
            if not self.reward_config.active("fall"):
                raise InputError("fall_escape_gamma charges through the fall term, which is off: give fall a weight "
                                 "(reward_weights) or set fall_escape_gamma to none")
            self._fall_escape = FallEscape(float(config.fall_escape_gamma))
        self._events = StreamingContactEvents(n_legs=2, min_hold_steps=self.min_hold_steps)

        self._physics = None
        self._physics_pid: int | None = None
        self._physics_blown_up = False
        self._sense: Sensing | None = None
        self._initial_z = 0.0
        self._potential = 0.0
        self._step_index = 0
        self._clock_phase = math.nan

    # ----------------------------------------------------------------- properties
    @property
    def dt(self) -> float:
        """Control step, s."""
        return self.control_dt

    @property
    def mass_kg(self) -> float:
        """Total mass of the robot (starts the simulator if needed)."""
        self._ensure_sim()
        return self._physics.mass_kg

    @property
    def physics(self):
        """The engine of this environment (:mod:`~planargait.sim.pybullet_physics` or
        :mod:`~planargait.sim.mujoco_physics`), started if needed."""
        self._ensure_sim()
        return self._physics

    @property
    def client(self):
        """The ``BulletClient`` of this environment (started if needed; PyBullet only)."""
        return self._pybullet().client

    @property
    def body(self) -> int:
        """PyBullet body id of the walker."""
        return self._pybullet().body

    @property
    def ground(self) -> int:
        """PyBullet body id of the ground."""
        return self._pybullet().ground

    def _pybullet(self):
        if self.config.backend != "pybullet":
            raise InputError(f"this walker runs on {self.config.backend}; client, body and ground are PyBullet's")
        return self.physics

    def _ensure_sim(self) -> None:
        if self._physics is not None and self._physics_pid == os.getpid():
            return
        # An engine inherited through fork belongs to the parent: start our own.
        if self.config.backend == "mujoco":
            from planargait.sim.mujoco_physics import MujocoPhysics

            self._physics = MujocoPhysics(self.config, self.joint_ranges_deg)
        else:
            from planargait.sim.pybullet_physics import PybulletPhysics

            self._physics = PybulletPhysics(self.config, self.joint_ranges_deg)
        self._physics_pid = os.getpid()

    def close(self) -> None:
        """Stop the simulator; safe to call more than once."""
        physics, self._physics = self._physics, None
        if physics is not None and self._physics_pid == os.getpid():
            physics.close()
        self._physics_pid = None
        self._sense = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        for key in _PROCESS_LOCAL:
            state.pop(key, None)
        state["_physics"] = None
        state["_physics_pid"] = None
        state["_sense"] = None
        return state

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    # -------------------------------------------------------------------- sensing
    def _read(self, forward_kinematics: bool) -> Sensing:
        """The engine's sensing record (:func:`~planargait.sim.sensing.assemble_sense`)."""
        return self._physics.read(forward_kinematics)

    def _observe(self, sense: Sensing) -> tuple[np.ndarray, float, int, bool]:
        """Observation, distance to target, joints at limit, finite state."""
        tx, ty, tz = sense.torso_xyz
        roll, pitch, yaw = sense.rpy
        bx, by = sense.body_xy
        gx, gy = self.walk_target
        dist = math.hypot(gx - bx, gy - by)
        angle = math.atan2(gy - by, gx - bx) - yaw
        cos_y, sin_y = math.cos(yaw), math.sin(yaw)
        v0, v1, v2 = sense.vel
        values = [
            tz - self._initial_z,
            math.sin(angle),
            math.cos(angle),
            0.3 * (cos_y * v0 + sin_y * v1),
            0.3 * (-sin_y * v0 + cos_y * v1),
            0.3 * v2,
            roll,
            pitch,
        ]
        n_joint = 0
        limit = self.joint_limit_threshold
        for angle_rad, speed, mid, inv_half in zip(sense.q, sense.qd, self._joint_mid_list, self._joint_inv_half_list):
            scaled = (angle_rad - mid) * inv_half
            if abs(scaled) > limit:
                n_joint += 1
            values.append(scaled)
            values.append(0.1 * speed)
        contact = sense.contact
        values.append(1.0 if contact[0] else 0.0)
        values.append(1.0 if contact[1] else 0.0)
        if self.clock_cycles_per_step is not None:
            values.append(math.sin(2.0 * math.pi * self._clock_phase))
            values.append(math.cos(2.0 * math.pi * self._clock_phase))
        total = sum(values)
        finite = math.isfinite(total) and math.isfinite(dist) and math.isfinite(sense.points.sum())
        bound = self.observation_clip
        if finite:
            clipped = [bound if v > bound else (-bound if v < -bound else v) for v in values]
        else:
            clipped = [min(max(v, -bound), bound) if math.isfinite(v) else 0.0 for v in values]
        return np.array(clipped, dtype=np.float32), dist, n_joint, finite

    def _info(self, sense: Sensing, events=(), scores=(), blowup: bool = False) -> dict[str, Any]:
        tx, ty, tz = sense.torso_xyz
        if not self.gait_info:
            return {
                "events": tuple(events),
                "cycle_scores": tuple(scores),
                "x_position": tx,
                "physics_blowup": blowup,
            }
        return {
            "elevation_deg": sense.elevation,
            "points": sense.points,
            "contact": sense.contact,
            "contact_s_min": sense.info_s_min,
            "contact_s_max": sense.info_s_max,
            "events": tuple(events),
            "cycle_scores": tuple(scores),
            "torso_xyz": np.array((tx, ty, tz)),
            "torso_pitch": sense.rpy[1],
            "x_position": tx,
            "joint_angles": np.array(sense.q),
            "joint_speeds": np.array(sense.qd),
            "qpos": np.array(sense.qpos),
            "qvel": np.array(sense.qvel),
            "torques": sense.torques,
            "physics_blowup": blowup,
        }

    def set_term_scales(self, scales: dict[str, float]) -> None:
        """Multiply the named terms' weights by ``scales[name]`` from the next step on (the others by 1): a
        curriculum over the reward (``TrainConfig.ramp_terms``). Unknown names are an error."""
        unknown = set(scales) - set(TERM_NAMES)
        if unknown:
            raise unknown_name("reward term", sorted(unknown)[0], TERM_NAMES)
        self._term_scales = [float(scales.get(term.name, 1.0)) for term in self._terms]

    def set_support_flicker_steps(self, steps: int) -> None:
        """``support``'s flicker setting from the next step on (``TrainConfig.ramp_support_flicker``)."""
        if int(steps) < 1:
            raise InputError(f"support_flicker_steps must be >= 1, got {steps}")
        for term in self._terms:
            if isinstance(term, Support):
                term.flicker_steps = int(steps)

    def set_target_speed_mps(self, speed_mps: float) -> None:
        """The speed that ``progress`` pays best for from the next step on, m/s
        (``TrainConfig.ramp_target_speed_from_mps``); the env must have been made with a ``target_speed_mps``."""
        speed_mps = float(speed_mps)
        if self.config.target_speed_mps is None or not (math.isfinite(speed_mps) and speed_mps > 0.0):
            raise InputError(f"the target speed must be > 0 m/s, in an env made with target_speed_mps, got "
                             f"{speed_mps} (target_speed_mps = {self.config.target_speed_mps})")
        for term in self._terms:
            if isinstance(term, Progress):
                term.cap_m = speed_mps * self.config.control_dt

    def set_assist_scale(self, scale: float) -> None:
        """How much of ``assist_pitch_gains``' torque holds the torso up from the next step on, 0..1
        (``TrainConfig.assist_steps``); an env that is never told has none."""
        scale = float(scale)
        if not 0.0 <= scale <= 1.0:
            raise InputError(f"the assistance scale must lie in [0, 1], got {scale}")
        self._assist_scale = scale

    # ---------------------------------------------------------------- gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        for key in options:
            if key not in RESET_OPTIONS:
                raise unknown_name("reset option", key, RESET_OPTIONS)
        if self._physics_blown_up:
            # A non-finite state can survive restoreState in the engine's caches (the next seeded episode
            # then differs from a fresh engine's): start a new engine.
            self.close()
            self._physics_blown_up = False
        self._ensure_sim()
        if "qpos" in options or "qvel" in options:
            qpos, qvel = self._check_state(options.get("qpos"), options.get("qvel"))
        else:
            noise = self.np_random.uniform(-self.reset_noise_scale, self.reset_noise_scale, 6)
            qpos = np.concatenate([[0.0, robot.TORSO_START_Z_M, 0.0], noise])
            qvel = np.zeros(9)
        if self.clock_cycles_per_step is not None:
            # Drawn after the joint noise, so that a seed gives the same pose with or without a clock.
            self._clock_phase = 0.0 if "qpos" in options else float(self.np_random.uniform(0.0, 1.0))
        self._physics.place(qpos, qvel, fresh=True)
        self._events.reset()
        for term in self._terms:
            term.reset()
        if self._fall_escape is not None:
            self._fall_escape.reset()
        self._step_index = 0
        sense = self._read(forward_kinematics=True)
        self._initial_z = sense.torso_xyz[2]
        sense.torques = np.zeros(6)
        obs, dist, _, _ = self._observe(sense)
        self._potential = dist
        self._events.update(sense.contact, sense.s_min, sense.s_max)
        self._sense = sense
        return obs, self._info(sense)

    def set_state(self, qpos: Sequence[float], qvel: Sequence[float] | None = None) -> None:
        """Place the robot mid-episode: 9 generalized coordinates and rates.

        ``qpos`` = (root x m, root z m, torso pitch rad, six joints in leg order rad);
        ``qvel`` their rates (default zero). The walk distance, contact debounce and
        angle buffers carry on from the new state.
        """
        if self._physics is None:
            raise InputError("set_state before reset: call reset() first")
        qpos, qvel = self._check_state(qpos, qvel)
        self._physics.place(qpos, qvel, fresh=False)
        sense = self._read(forward_kinematics=True)
        self._potential = self._observe(sense)[1]
        sense.torques = np.zeros(6)
        self._sense = sense

    @staticmethod
    def _check_state(qpos, qvel) -> tuple[np.ndarray, np.ndarray]:
        if qpos is None:
            raise InputError("reset option 'qvel' needs 'qpos' as well: give the 9 coordinates")
        qpos = np.asarray(qpos, dtype=float).reshape(-1)
        qvel = np.zeros(9) if qvel is None else np.asarray(qvel, dtype=float).reshape(-1)
        if qpos.shape != (9,) or qvel.shape != (9,):
            raise InputError(
                f"qpos and qvel must have 9 values (x, z, pitch, 6 joints), got {qpos.shape[0]} and {qvel.shape[0]}"
            )
        if not (np.isfinite(qpos).all() and np.isfinite(qvel).all()):
            raise InputError("qpos and qvel must be finite")
        return qpos, qvel

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (6,):
            raise ValueError(f"action must have shape (6,), got {a.shape}")
        actions = a.tolist()
        if not math.isfinite(sum(actions)) or not all(map(math.isfinite, actions)):
            raise ValueError(f"action must be finite, got {actions}; the simulation was not stepped")
        if self._physics is None or self._sense is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        actions = policy_actions = [1.0 if x > 1.0 else (-1.0 if x < -1.0 else x) for x in actions]
        if self._pd_gains is not None:
            torque_list = []
            for x, angle, speed, (kp, kd, neutral, span, lower, upper, limit) in zip(
                    actions, self._sense.q, self._sense.qd, self._pd_gains):
                target = min(max(neutral + x * span, lower), upper)
                torque = kp * (target - angle) - kd * speed
                torque_list.append(limit if torque > limit else (-limit if torque < -limit else torque))
            # The effort terms read what the motors do: the torque as a share of its limit.
            actions = [torque / limit for torque, limit in zip(torque_list, self._torque_limit_list)]
        else:
            torque_list = [limit * x for limit, x in zip(self._torque_limit_list, actions)]
        if self._assist_gains is None:
            self._physics.step(torque_list)
        else:
            kp, kd = self._assist_gains
            scale = self._assist_scale
            self._physics.step(torque_list, -scale * (kp * self._sense.qpos[2] + kd * self._sense.qvel[2]))
        torques = np.array(torque_list)

        if self.clock_cycles_per_step is not None:
            self._clock_phase = (self._clock_phase + self.clock_cycles_per_step) % 1.0
        sense = self._read(forward_kinematics=False)
        sense.torques = torques
        obs, dist, n_joint, finite = self._observe(sense)
        terms = dict.fromkeys(_REWARD_KEYS, 0.0)
        if not finite:
            sense.elevation = np.full((2, 3), np.nan)
            self._physics_blown_up = True
            terms["reward_alive"] = -self._w["alive"]
            # A blow-up ends the episode as a fall does, so it costs what a fall costs.
            for key, term, scale in zip(self._term_keys, self._terms, self._term_scales):
                if isinstance(term, Fall):
                    terms[key] = term.charge() * scale
            if self._fall_escape is not None:
                terms["reward_fall"] += self._fall_escape(0.0, False)
            self._sense = sense
            info = self._info(sense, blowup=True)
            info.update(terms)
            return obs, terms["reward_alive"] + terms["reward_fall"], True, False, info

        pitch = sense.rpy[1]
        healthy = sense.torso_xyz[2] > self.healthy_z and abs(pitch) < self.healthy_pitch
        advance_m = self._potential - dist
        self._potential = dist
        self._step_index += 1
        events = self._events.update(sense.contact, sense.s_min, sense.s_max)
        touchdowns = [e for e in events if e.kind == "touchdown"] if self._clock_locks and events else ()
        if touchdowns:
            self._clock_phase = phase_after_touchdowns(self._clock_phase, touchdowns, self.clock_cycles_per_step,
                                                       self.clock_coupling)
            obs[-2:] = math.sin(2.0 * math.pi * self._clock_phase), math.cos(2.0 * math.pi * self._clock_phase)
        step = StepInput(self._step_index, actions, sense.qd, sense.elevation, pitch, healthy, advance_m, n_joint,
                         sense.contact, events, sense.points, sense.s_max, self._clock_phase, policy_actions)
        for key, term, scale in zip(self._term_keys, self._terms, self._term_scales):
            terms[key] = term(step) * scale

        reward = float(sum(terms.values()))
        if self._fall_escape is not None:
            charge = self._fall_escape(reward - terms["reward_fall"], healthy)
            terms["reward_fall"] += charge
            reward += charge
        if self._reward_floor is not None and reward < self._reward_floor:
            reward = self._reward_floor
        terminated = self.terminate_when_unhealthy and not healthy
        self._sense = sense
        info = self._info(sense, events, step.scores)
        info.update(terms)
        return obs, reward, terminated, False, info

    # ------------------------------------------------------------------ render
    def render(self):
        """A side view following the torso, ``(height, width, 3)`` uint8; None without ``rgb_array``."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; create the env with render_mode='rgb_array'")
            return None
        self._ensure_sim()
        x = self._sense.torso_xyz[0] if self._sense is not None else 0.0
        if not math.isfinite(x):
            x = 0.0
        return self._physics.render(x, self.width, self.height, self.camera_distance)

WalkerEnv.__doc__ = WalkerEnv.__doc__.replace("{reward_table}", textwrap.indent(term_table(), "    "))


def _argument_names() -> tuple[str, ...]:
    import inspect

    return tuple(
        name
        for name, parameter in inspect.signature(WalkerEnv.__init__).parameters.items()
        if name != "self" and parameter.kind is not inspect.Parameter.VAR_KEYWORD
    ) + walker_setting_names()
