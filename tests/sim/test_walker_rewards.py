"""Reward terms and presets (SPEC 1.3, 3.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planargait.gait.pca import pca
from planargait.gait.plane import eps_in_unit, fit_plane, planar_reward
from planargait.sim import robot
from planargait.sim.rewards import DEFAULT_WEIGHTS, PRESET_TERMS, PRESETS, TERM_NAMES, resolve_reward

TOES_UP_HIGH = robot.pose_qpos(ankle_deg=20.0, hip_deg=10.0, knee_deg=-10.0, clearance_m=0.3)


def _terms(info):
    return np.array([info[f"reward_{name}"] for name in TERM_NAMES])


def _drop(env, steps=40, qpos=TOES_UP_HIGH, reset=True):
    """Drop the robot toes-up from 0.3 m; per step (elevation, reward, info)."""
    if reset:
        env.reset(options={"qpos": qpos})
    else:
        env.set_state(qpos)
    out = []
    for _ in range(steps):
        _, reward, terminated, _, info = env.step(np.zeros(6))
        out.append((info["elevation_deg"].copy(), reward, info))
        if terminated:
            break
    return out


@pytest.mark.parametrize("preset", PRESETS)
def test_reward_is_the_sum_of_the_terms(make_walker, rollout, preset):
    env = make_walker(reward=preset)
    steps = _drop(env)
    _, rewards, infos = rollout(env, 60, seed=3)
    pairs = [(r, i) for _, r, i in steps] + list(zip(rewards, infos[1:]))
    active = set(PRESET_TERMS[preset][0])
    for reward, info in pairs:
        assert reward == pytest.approx(_terms(info).sum(), abs=1e-12)
        for name in TERM_NAMES:
            if name not in active:
                assert info[f"reward_{name}"] == 0.0


def test_planar_pays_only_at_heel_strikes_the_paper_reward(make_walker):
    env = make_walker(reward="proposed")
    steps = _drop(env)
    paid = 0
    for index, (_, _, info) in enumerate(steps):
        heel = [e for e in info["events"] if e.heel_strike]
        if not heel:
            assert info["reward_planar"] == 0.0
            continue
        expected = 0.0
        for event in heel:
            # The cycle: every step before the strike (dated back by the delay).
            strike_row = index - event.delay_steps
            samples = np.array([steps[k][0][event.leg] for k in range(strike_row)])
            eps = eps_in_unit(fit_plane(samples).eps, "rad")
            expected += planar_reward(eps, 3.0)
        assert info["reward_planar"] == pytest.approx(expected, rel=1e-9)
        assert info["reward_planar"] > 0
        paid += 1
    assert paid >= 1


def test_planar_weight_unit_and_minimum_samples(make_walker):
    rad = sum(i["reward_planar"] for _, _, i in _drop(make_walker(reward="proposed")))
    heavier = sum(i["reward_planar"] for _, _, i in _drop(make_walker(reward_weights={"planar": 6.0})))
    deg = sum(i["reward_planar"] for _, _, i in _drop(make_walker(reward="planar_deg")))
    short = sum(i["reward_planar"] for _, _, i in _drop(make_walker(planar_min_samples=100)))
    assert heavier == pytest.approx(2 * rad)
    assert 0 < deg < rad and short == 0.0


def test_heel_bonus_pays_k_per_heel_strike(make_walker):
    env = make_walker(reward="heel_bonus")
    for _, _, info in _drop(env):
        strikes = sum(e.heel_strike for e in info["events"])
        assert info["reward_heel_bonus"] == pytest.approx(3.0 * strikes)
        assert info["reward_planar"] == 0.0


def test_pv3_pays_on_complete_cycles_only(make_walker):
    env = make_walker(reward="pv3")
    first = _drop(env)
    assert any(e.heel_strike for _, _, i in first for e in i["events"])
    assert all(i["reward_pv3"] == 0.0 for _, _, i in first)  # before the first heel strike: no cycle
    second = _drop(env, reset=False)  # lifted and dropped again: a whole cycle between strikes
    steps = first + second
    strikes = {0: [], 1: []}
    paid = 0
    for index, (_, _, info) in enumerate(steps):
        for event in info["events"]:
            if event.heel_strike:
                strikes[event.leg].append(index - event.delay_steps)
        scores = [s for term, _, s in info["cycle_scores"] if term == "pv3"]
        assert info["reward_pv3"] == pytest.approx(sum(3.0 * (1 - s.pv3 / 100) for s in scores))
        for term, leg, score in info["cycle_scores"]:
            start, end = strikes[leg][-2], strikes[leg][-1]
            samples = np.array([steps[k][0][leg] for k in range(start, end)])
            assert score.n == end - start
            assert score.pv3 == pytest.approx(pca(samples).pv[2])
            paid += 1
    assert paid >= 1


def test_comparative_costs(make_walker):
    env = make_walker(reward="comparative")
    env.reset(seed=0)
    action = np.array([0.5, -0.2, 0.1, -0.7, 0.3, 1.0])
    _, _, _, _, info = env.step(action)
    speeds = info["joint_speeds"]
    assert info["reward_electricity"] == pytest.approx(-2.0 * np.mean(np.abs(action * 0.1 * speeds)))
    assert info["reward_torque"] == pytest.approx(-0.1 * np.mean(action**2))
    assert info["reward_planar"] == 0.0


def test_alive_progress_and_joint_terms(make_walker):
    env = make_walker(reward="comparative")
    env.reset(seed=0)
    previous = env._potential
    _, _, terminated, _, info = env.step(np.zeros(6))
    assert info["reward_alive"] == 1.0 and not terminated
    assert info["reward_progress"] == pytest.approx(121.2 * (previous - env._potential))
    assert info["reward_joint"] in (0.0, -0.1, -0.2, -0.30000000000000004, -0.4, -0.5, -0.6)
    # A robot placed lying down is not alive, and the episode ends.
    env.reset(options={"qpos": robot.pose_qpos(pitch_rad=1.3, clearance_m=0.0)})
    _, reward, terminated, _, info = env.step(np.zeros(6))
    assert info["reward_alive"] == -1.0 and terminated
    kept = make_walker(terminate_when_unhealthy=False)
    kept.reset(options={"qpos": robot.pose_qpos(pitch_rad=1.3, clearance_m=0.0)})
    assert not kept.step(np.zeros(6))[2]


def test_weights_by_name():
    config = resolve_reward("proposed", {"electricity": 1.5, "alive": 0})
    assert config.weights["electricity"] == 1.5 and config.weights["alive"] == 0.0
    assert config.weights["planar"] == DEFAULT_WEIGHTS["planar"] and config.planar_unit == "rad"
    assert resolve_reward("planar_deg").planar_unit == "deg"
    assert resolve_reward("proposed", planar_unit="deg").planar_unit == "deg"
    assert set(resolve_reward("comparative").weights) == set(TERM_NAMES)


def test_target_speed_turns_progress_into_a_tent():
    import numpy as np
    import pytest

    from planargait.errors import InputError
    from planargait.sim.walker import WalkerEnv

    plain = WalkerEnv()
    capped = WalkerEnv(target_speed_mps=0.5)
    try:
        for env in (plain, capped):
            env.reset(seed=3)
        rewards = {"plain": [], "capped": []}
        for _ in range(40):
            action = np.zeros(6)
            _, _, _, _, a = plain.step(action)
            _, _, _, _, b = capped.step(action)
            rewards["plain"].append(a["reward_progress"])
            rewards["capped"].append(b["reward_progress"])
        cap = 121.2 * 0.5 * plain.dt
        for p, c in zip(rewards["plain"], rewards["capped"]):
            assert c == pytest.approx(min(p, 2 * cap - p))
        assert max(rewards["capped"]) <= cap + 1e-9
    finally:
        plain.close()
        capped.close()
    with pytest.raises(InputError, match="target_speed_mps"):
        WalkerEnv(target_speed_mps=-1.0)


# -- the gait-event terms (humanlike) ------------------------------------------------


def _event_terms_expected(info, weights):
    """foot_strike, toe_off and support of one step, recomputed from its events and contact."""
    foot = toe = 0.0
    for event in info["events"]:
        if event.kind == "touchdown":
            foot -= 0.0 if event.heel_strike else weights["foot_strike"]
        else:
            toe -= 0.0 if event.toe_off else weights["toe_off"]
    support = weights["support"] * (int(np.sum(info["contact"])) - 1)
    return foot, toe, support


def test_gait_event_terms_follow_the_events_and_contact(make_walker, rollout):
    """Recomputed from each step's events and contact; the terms never pay for an event."""
    weights = {"foot_strike": 7.0, "toe_off": 2.0, "support": 0.5}
    env = make_walker(reward="humanlike", reward_weights=weights)
    steps = _drop(env, steps=60)
    _, _, infos = rollout(env, 80, seed=5)
    touchdowns = 0
    for info in [i for _, _, i in steps] + infos[1:]:
        foot, toe, support = _event_terms_expected(info, weights)
        assert info["reward_foot_strike"] == pytest.approx(foot)
        assert info["reward_toe_off"] == pytest.approx(toe)
        assert info["reward_support"] == pytest.approx(support)
        assert info["reward_step_rhythm"] <= 0.0
        touchdowns += sum(e.kind == "touchdown" for e in info["events"])
    assert touchdowns >= 2


def test_drop_charges_foot_strike_by_strike_kind_and_pays_double_support(make_walker):
    steps = _drop(make_walker(reward="humanlike"), steps=40)
    strikes = [e for _, _, i in steps for e in i["events"] if e.kind == "touchdown"]
    heel = sum(e.heel_strike for e in strikes)
    assert 0 < heel < len(strikes)  # this drop lands on the toes, then rocks onto a heel
    assert sum(i["reward_foot_strike"] for _, _, i in steps) == pytest.approx(-10.0 * (len(strikes) - heel))
    # In the air the support term costs 0.5 a step, standing on both feet pays 0.5.
    assert steps[0][2]["reward_support"] == -0.5 and steps[-1][2]["reward_support"] == 0.5


def test_step_unevenness_known_answer():
    from planargait.gait.events import LegEvent
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import StepRhythm

    term = StepRhythm(10.0, WalkerConfig(), "rad")

    def touchdown(leg, when, delay=2):
        return term.unevenness(LegEvent(leg, "touchdown", "heel", delay, 0.0, 0.1), when + delay)

    # L, R, L 20 steps apart: the first two have no previous step to compare with.
    assert [touchdown(0, 10), touchdown(1, 30), touchdown(0, 50)] == [0.0, 0.0, 0.0]
    assert touchdown(1, 60) == pytest.approx(1 - 10 / 20)  # a short step after a long one
    assert touchdown(1, 75) == 1.0  # the same leg again: a hop or a stutter
    assert touchdown(0, 90) == 0.0  # a repeat breaks the rhythm: start again
    assert touchdown(1, 120) == pytest.approx(1 - 15 / 30)
    term.reset()
    assert touchdown(1, 5) == 0.0  # reset forgets the last touchdown


def test_humanlike_weights_are_the_documented_defaults():
    config = resolve_reward("humanlike")
    assert {k: v for k, v in config.weights.items() if v} == {
        "alive": 1.0, "progress": 121.2, "joint": 0.1, "planar": 3.0,
        "foot_strike": 10.0, "toe_off": 5.0, "step_rhythm": 10.0, "support": 0.5,
    }
    assert resolve_reward("proposed").weights["foot_strike"] == 0.0


def test_swing_unevenness_known_answer():
    from planargait.gait.events import LegEvent
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import SwingRhythm

    term = SwingRhythm(10.0, WalkerConfig(), "rad")

    def event(kind, leg, when, delay=2):
        e = LegEvent(leg, kind, "heel" if kind == "touchdown" else "toe", delay, 0.0, 0.1)
        if kind == "liftoff":
            term.liftoff_step[leg] = when
            return None
        return term.unevenness(e, when + delay)

    assert event("touchdown", 0, 5) == 0.0  # no liftoff seen yet
    event("liftoff", 1, 10)
    assert event("touchdown", 1, 30) == 0.0  # a 20-step swing, nothing to compare with
    event("liftoff", 0, 35)
    assert event("touchdown", 0, 40) == pytest.approx(1 - 5 / 20)  # a 5-step shuffle
    event("liftoff", 1, 45)
    assert event("touchdown", 1, 65) == pytest.approx(1 - 5 / 20)
    term.reset()
    assert term.liftoff_step == [-1, -1] and term.swing_steps == [0, 0]


def test_double_support_past_the_limit_costs_instead_of_paying(make_walker):
    limit_s = 0.03
    env = make_walker(reward="humanlike", max_double_support_s=limit_s)
    steps = _drop(env, steps=60)
    both = 0
    for _, _, info in steps:
        both = both + 1 if np.all(info["contact"]) else 0
        expected = -0.5 if both * env.dt > limit_s or not np.any(info["contact"]) else 0.5 * (int(np.sum(info["contact"])) - 1)
        assert info["reward_support"] == pytest.approx(expected)
    assert both * env.dt > limit_s  # the drop ends standing on both feet, charged


def test_double_support_limit_must_be_positive(make_walker):
    from planargait.errors import InputError

    with pytest.raises(InputError, match="max_double_support_s"):
        make_walker(max_double_support_s=0.0)


@pytest.mark.parametrize("knee_deg, expected_excess", [(-30.0, 0.0), (-120.0, 45.0)])
def test_knee_range_penalises_flexion_past_the_free_range(make_walker, knee_deg, expected_excess):
    env = make_walker(reward="proposed", reward_weights={"knee_range": 2.0}, knee_free_deg=75.0)
    env.reset(options={"qpos": robot.pose_qpos(knee_deg=(knee_deg, -10.0), clearance_m=0.3)})
    _, reward, _, _, info = env.step(np.zeros(6))
    thigh, shank = info["elevation_deg"][0, 0], info["elevation_deg"][0, 1]
    excess = max(0.0, thigh - shank - 75.0)  # the right knee (10 deg) is free
    assert excess == pytest.approx(expected_excess, abs=3.0)  # one control step of motion
    assert info["reward_knee_range"] == pytest.approx(-2.0 * excess / (2 * 65.0), abs=1e-9)
    assert reward == pytest.approx(_terms(info).sum(), abs=1e-12)


@pytest.mark.parametrize("pitch_rad", [-0.5, 0.05, 0.5])
def test_torso_lean_penalises_pitch_past_the_free_range(make_walker, pitch_rad):
    env = make_walker(reward="proposed", reward_weights={"torso_lean": 2.0}, torso_free_deg=5.0)
    env.reset(options={"qpos": robot.pose_qpos(pitch_rad=pitch_rad, clearance_m=0.3)})
    _, _, _, _, info = env.step(np.zeros(6))
    pitch_deg = np.degrees(info["torso_pitch"])
    assert np.sign(pitch_deg) == np.sign(pitch_rad) and pitch_deg == pytest.approx(np.degrees(pitch_rad), abs=1.0)
    expected = -2.0 * max(0.0, abs(pitch_deg) - 5.0) / (np.degrees(1.0) - 5.0)
    assert info["reward_torso_lean"] == pytest.approx(expected, abs=1e-9)
    assert (info["reward_torso_lean"] < 0) == (abs(pitch_rad) > 0.1)


def test_free_ranges_are_checked(make_walker):
    from planargait.errors import InputError

    with pytest.raises(InputError, match="knee_free_deg"):
        make_walker(knee_free_deg=150.0)
    with pytest.raises(InputError, match="torso_free_deg"):
        make_walker(torso_free_deg=80.0)
    with pytest.raises(InputError, match="cadence_min_spm and cadence_max_spm"):
        make_walker(cadence_min_spm=130.0, cadence_max_spm=95.0)
    with pytest.raises(InputError, match="knee_loading_free_deg"):
        make_walker(knee_loading_free_deg=-1.0)
    with pytest.raises(InputError, match="loading_s"):
        make_walker(loading_s=0.0)
    with pytest.raises(InputError, match="pv3_free_percent"):
        make_walker(pv3_free_percent=-1.0)


def test_the_reward_tables_are_generated_from_the_registry():
    from planargait.sim import rewards
    from planargait.sim.walker import WalkerEnv

    for doc in (rewards.__doc__, WalkerEnv.__doc__):
        lines = [line.strip() for line in doc.splitlines()]
        start = lines.index(next(line for line in lines if line.startswith("| term ")))
        table = lines[start + 2 : lines.index("", start)]
        names = [row.split("|")[1].strip() for row in table if row.split("|")[1].strip()]
        assert sorted(names) == sorted(TERM_NAMES)  # each term once, no stale row
        assert "{reward_table}" not in doc and "{term_table}" not in doc
    assert set(DEFAULT_WEIGHTS) == set(TERM_NAMES)
    for terms, _ in PRESET_TERMS.values():
        assert set(terms) <= set(TERM_NAMES)


def test_plane_normal_pays_per_complete_cycle_the_angle_from_the_human_normal(make_walker):
    from planargait.gait.kinematics import angle_between_normals_deg
    from planargait.gait.pca import pca
    from planargait.gait.reference import human_kinematic_reference

    from planargait.learn import load_policy

    env = make_walker(reward="proposed", reward_weights={"plane_normal": 3.0})
    policy = load_policy("humanlike-ppo")  # a walker: complete cycles on both legs
    obs, info = env.reset(seed=2)
    infos = [info]
    for _ in range(300):
        obs, _, terminated, _, info = env.step(policy.act(obs))
        infos.append(info)
        if terminated:
            break
    paid = [(info, s) for info in infos[1:] for s in info["cycle_scores"] if s[0] == "plane_normal"]
    assert len(paid) >= 4, "the walker closed too few cycles"
    human = human_kinematic_reference().u3
    for info, (_, leg, score) in paid:
        assert score.reward == pytest.approx(-3.0 * score.u3_angle_deg / 90.0)
        assert 0.0 <= score.u3_angle_deg <= 90.0
    assert sum(info["reward_plane_normal"] for info in infos[1:]) == pytest.approx(sum(s.reward for _, (_, _, s) in paid))
    # The measure itself: a loop on the human plane is 0 deg away from it.
    rng = np.random.default_rng(0)
    basis = np.linalg.svd(np.eye(3) - np.outer(human, human))[0][:, :2]
    loop = rng.normal(size=(200, 2)) @ basis.T * 20.0
    assert angle_between_normals_deg(pca(loop).u3, human) == pytest.approx(0.0, abs=1e-6)


def test_every_term_is_its_registry_class_and_resets_to_a_fresh_state(make_walker):
    """Replaying one walked episode's step inputs: each term's class gives the env's info value, a reset
    instance gives the same values again, and a fresh one the same as well."""
    import dataclasses

    from planargait.learn.policy import load_policy
    from planargait.learn.shipped import resolve_policy_source
    from planargait.sim.reward_terms import TermCompute
    from planargait.sim.rewards import TERMS

    weights = dict.fromkeys(TERM_NAMES, 1.0)
    env = make_walker(reward="humanlike", reward_weights=weights, target_speed_mps=1.3, max_double_support_s=0.25,
                      gait_clock_spm=110.0)
    assert [type(term) for term in env._terms] == [term.compute for term in TERMS]
    inputs, infos = [], []

    class Recorder(TermCompute):
        def __call__(self, step):
            inputs.append(dataclasses.replace(step, elevation_deg=step.elevation_deg.copy(), scores=[]))
            return 0.0

    env._terms.append(Recorder(0.0, env.config, "rad"))
    env._term_keys.append("recorded")
    env._term_scales.append(1.0)
    policy = load_policy(resolve_policy_source("humanlike-ppo"))
    obs, _ = env.reset(seed=0)
    for _ in range(400):
        obs, _, terminated, truncated, info = env.step(policy.act(obs[:22], deterministic=True))  # a clockless walker
        infos.append(info)
        if terminated or truncated:
            break
    assert len(inputs) == len(infos) >= 300
    for term in TERMS:
        fresh = term.compute(1.0, env.config, "rad")
        fresh.name = term.name
        first = [fresh(dataclasses.replace(s, scores=[])) for s in inputs]
        fresh.reset()
        again = [fresh(dataclasses.replace(s, scores=[])) for s in inputs]
        assert first == pytest.approx([i[f"reward_{term.name}"] for i in infos], abs=1e-12), term.name
        assert again == first, f"{term.name}: reset does not restore the fresh state"
    paid = {term.name for term in TERMS if any(i[f"reward_{term.name}"] != 0.0 for i in infos)}
    assert {"planar", "pv3", "plane_normal", "step_rhythm", "swing_rhythm", "support", "heel_bonus",
            "contact_schedule", "action_rate"} <= paid


def _step_input(step_index, events=(), contact=(False, False), points=None, s_max=(1.0, 1.0)):
    from planargait.sim.reward_terms import StepInput

    points = np.zeros((2, 5, 3)) if points is None else points
    s_max = [s if c else np.nan for s, c in zip(s_max, contact)]
    return StepInput(step_index, [0.0] * 6, [0.0] * 6, np.zeros((2, 3)), 0.0, True, 0.0, 0, contact, tuple(events),
                     points, s_max)


def test_short_swing_known_answer():
    from planargait.gait.events import LegEvent
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import ShortSwing

    config = WalkerConfig(min_swing_s=0.33)  # 20 control steps
    term = ShortSwing(10.0, config, "rad")
    lift = LegEvent(0, "liftoff", "toe", 2, 0.9, 1.0)
    land = LegEvent(0, "touchdown", "heel", 2, 0.0, 0.1)
    assert term(_step_input(5, [land])) == 0.0  # no liftoff seen yet
    assert term(_step_input(12, [lift])) == 0.0  # lifted at step 10
    assert term(_step_input(17, [land])) == pytest.approx(-10.0 * (1 - 5 / 20))  # landed at 15: a 5-step swing
    term(_step_input(32, [lift]))
    assert term(_step_input(57, [land])) == 0.0  # a 25-step swing is free
    term.reset()
    assert term(_step_input(70, [land])) == 0.0


def test_foot_slide_charges_a_dragged_foot_not_a_rolling_one():
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import FootSlide

    dt = WalkerConfig().control_dt
    term = FootSlide(0.5, WalkerConfig(), "rad")

    def feet(left_heel_x, left_toe_x):
        points = np.zeros((2, 5, 3))
        points[0, 3, 0], points[0, 4, 0] = left_heel_x, left_toe_x
        return points

    assert term(_step_input(1, contact=(True, True), points=feet(0.0, 0.2))) == 0.0  # nothing to compare with yet
    # Rolling over the heel: the toe comes down and moves, the heel stays: free.
    assert term(_step_input(2, contact=(True, True), points=feet(0.0, 0.21))) == 0.0
    # Dragged: both ends move 2 cm in one control step.
    assert term(_step_input(3, contact=(True, False), points=feet(0.02, 0.23))) == pytest.approx(-0.5 * 0.02 / dt)
    # In the air the foot may move as it likes.
    assert term(_step_input(4, contact=(False, False), points=feet(0.5, 0.7))) == 0.0
    # A jump of metres in one step (a glitch) costs at most the cap.
    assert term(_step_input(5, contact=(True, False), points=feet(5.0, 5.2))) == pytest.approx(-0.5 * 3.0)


def test_cadence_known_answer():
    import math

    from planargait.gait.events import LegEvent
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import Cadence

    config = WalkerConfig(control_dt=0.01, cadence_min_spm=100.0, cadence_max_spm=120.0)
    term = Cadence(10.0, config, "rad")
    left, right = (LegEvent(leg, "touchdown", "heel", 2, 0.0, 0.1) for leg in (0, 1))
    assert term(_step_input(12, [left])) == 0.0  # the first touchdown: no step yet
    assert term(_step_input(67, [right])) == 0.0  # 55 steps of 0.01 s: 109 steps/min, inside
    # 0.4 s: 150/min, charged for the 0.4 s it lasted
    assert term(_step_input(107, [left])) == pytest.approx(-10.0 * 4 * math.log(150 / 120) * 0.4)
    assert term(_step_input(207, [right])) == pytest.approx(-10.0 * 1.0)  # 1 s: 60/min, past the cap
    assert term(_step_input(227, [right])) == 0.0  # the same leg again is step_rhythm's
    assert term(_step_input(377, [left])) == pytest.approx(-10.0 * 1.5)  # 1.5 s: 40/min, w a second
    term.reset()
    assert term(_step_input(230, [left])) == 0.0


def test_knee_loading_charges_a_bent_knee_only_early_in_stance():
    from planargait.sim.config import KNEE_LIMIT_DEG, WalkerConfig
    from planargait.sim.reward_terms import KneeLoading

    config = WalkerConfig(control_dt=0.05, loading_s=0.1, knee_loading_free_deg=20.0)  # 2 control steps
    term = KneeLoading(4.0, config, "rad")

    def bent(step_index, contact, left_knee_deg):
        step = _step_input(step_index, contact=contact)
        step.elevation_deg[0] = (left_knee_deg, 0.0, 0.0)  # knee = thigh - shank elevation
        step.elevation_deg[1] = (60.0, 0.0, 0.0)  # the right knee, bent, but its foot never touches
        return term(step)

    per_deg = -4.0 / (2.0 * (KNEE_LIMIT_DEG - 20.0))
    assert bent(1, (False, False), 50.0) == 0.0  # in the air
    assert bent(2, (True, False), 50.0) == pytest.approx(30.0 * per_deg)  # just landed, 30 deg past the free 20
    assert bent(3, (True, False), 15.0) == 0.0  # straight enough
    assert bent(4, (True, False), 50.0) == 0.0  # past loading_s: mid-stance is not watched
    assert bent(5, (False, False), 50.0) == 0.0
    assert bent(6, (True, False), 35.0) == pytest.approx(15.0 * per_deg)  # the next touchdown
    term.reset()
    assert bent(7, (True, False), 35.0) == pytest.approx(15.0 * per_deg)


def test_term_scales_multiply_what_a_term_pays(make_walker):
    from planargait.errors import InputError

    env = make_walker(reward="humanlike")
    env.reset(seed=0)
    _, _, _, _, full = env.step(np.zeros(6))
    env.reset(seed=0)
    env.set_term_scales({"alive": 0.25, "planar": 0.0})
    _, reward, _, _, scaled = env.step(np.zeros(6))
    assert scaled["reward_alive"] == pytest.approx(0.25 * full["reward_alive"]) and full["reward_alive"] != 0
    assert scaled["reward_progress"] == full["reward_progress"]
    assert reward == pytest.approx(sum(v for k, v in scaled.items() if k.startswith("reward_")))
    with pytest.raises(InputError, match="reward term"):
        env.set_term_scales({"nope": 1.0})


def test_support_flicker_steps_close_the_shuffle_loophole():
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import Support

    both, flicker = (True, True), (True, False)
    shuffle = [both, both, both, flicker, both, both, both, flicker, both, both]

    def paid(flicker_steps):
        config = WalkerConfig(control_dt=0.1, max_double_support_s=0.35, support_flicker_steps=flicker_steps)
        term = Support(1.0, config, "rad")
        return [term(_step_input(i, contact=c)) for i, c in enumerate(shuffle)]

    # Raw contact (the old behaviour): each one-step lift restarts the clock, so the shuffle is paid.
    assert paid(1) == [1, 1, 1, 0, 1, 1, 1, 0, 1, 1]
    # Debounced: a lift shorter than 3 steps does not end double support; past 0.35 s it costs w.
    assert paid(3) == [1, 1, 1, -1, -1, -1, -1, -1, -1, -1]


def test_heel_rock_charges_a_stance_on_the_heel_after_loading():
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import HeelRock

    term = HeelRock(2.0, WalkerConfig(control_dt=0.05, loading_s=0.1), "rad")  # 2 steps free
    heel, flat = 0.2, 0.9
    stance = [((True, False), (heel, 1.0)), ((True, False), (heel, 1.0)), ((True, False), (heel, 1.0)),
              ((True, True), (flat, heel)), ((False, True), (1.0, heel)), ((False, True), (1.0, heel)),
              ((False, True), (1.0, heel))]
    paid = [term(_step_input(i, contact=c, s_max=s)) for i, (c, s) in enumerate(stance)]
    # Left: on its heel for steps 0-2, charged from its third step of contact; then flat. Right lands
    # at step 3 and rests on its heel: free for 2 steps, then charged.
    assert paid == [0.0, 0.0, -2.0, 0.0, 0.0, -2.0, -2.0]
    term.reset()
    assert term(_step_input(9, contact=(True, True), s_max=(heel, heel))) == 0.0


def test_late_heel_off_charges_a_trailing_foot_still_flat_at_the_other_touchdown():
    import dataclasses

    from planargait.errors import InputError
    from planargait.gait.events import LegEvent
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import LateHeelOff

    term = LateHeelOff(4.0, WalkerConfig(heel_off_max_deg=80.0), "rad")

    def step(index, right_foot_deg, right_contact=True, events=()):
        elevation = np.array([[0.0, 0.0, 100.0], [0.0, 0.0, right_foot_deg]])
        return dataclasses.replace(_step_input(index, events, contact=(False, right_contact)), elevation_deg=elevation)

    land_left = LegEvent(0, "touchdown", "heel", 2, 0.0, 0.1)  # confirmed 2 steps after it happened
    assert [term(step(0, 90.0)), term(step(1, 88.0))] == [0.0, 0.0]
    # The left heel struck at step 1, when the right foot was at 88 deg: 8 of 10 deg past the free 80.
    assert term(step(2, 70.0)) == 0.0 and term(step(3, 60.0, events=[land_left])) == pytest.approx(-4.0 * 0.8)
    assert term(step(4, 95.0, events=[LegEvent(0, "touchdown", "heel", 0, 0.0, 0.1)])) == -4.0  # capped at w
    assert term(step(5, 95.0, right_contact=False, events=[LegEvent(0, "touchdown", "heel", 0, 0.0, 0.1)])) == 0.0
    assert term(step(6, 75.0, events=[LegEvent(0, "touchdown", "toe", 0, 0.8, 1.0)])) == 0.0  # heel up: free
    assert term(step(7, 90.0, events=[LegEvent(1, "touchdown", "heel", 0, 0.0, 0.1)])) == 0.0  # left foot swings
    term.reset()
    assert term(step(0, 90.0, events=[LegEvent(0, "touchdown", "heel", 5, 0.0, 0.1)])) == -4.0  # oldest kept
    with pytest.raises(InputError, match="heel_off_max_deg"):
        WalkerConfig(heel_off_max_deg=0.0)


@pytest.mark.parametrize("ankle_deg, thigh_deg, expected", [
    ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0)),            # inside both free ranges
    ((-35.0, 0.0), (35.0, 0.0), (-0.5, -0.5)),       # one leg 10 deg past each range: half of w / 2 legs
    ((-45.0, 20.0), (-50.0, 60.0), (-1.5, -2.0)),    # 20 and 10 deg past; 30 and 35 deg past (capped at 1)
])
def test_ankle_and_thigh_range_charge_the_excess_past_the_free_range(ankle_deg, thigh_deg, expected):
    import dataclasses

    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import AnkleRange, ThighRange

    config = WalkerConfig(ankle_free_deg=(-25.0, 10.0), thigh_free_deg=(-20.0, 25.0))
    ankle, thigh = AnkleRange(2.0, config, "rad"), ThighRange(2.0, config, "rad")
    shank_deg = (-10.0, 5.0)
    elevation = np.array([[thigh_deg[leg], shank_deg[leg], shank_deg[leg] + 90.0 + ankle_deg[leg]] for leg in (0, 1)])
    step = dataclasses.replace(_step_input(0), elevation_deg=elevation)
    assert (ankle(step), thigh(step)) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("contact, expected", [
    ((False, False), -1.5),  # left 10 deg past 5 (0.5), right 40 past -30 (capped at 1): w x 1.5 / 2 legs
    ((True, False), -1.0),    # the left foot on the ground is free
    ((True, True), 0.0),
])
def test_swing_ankle_charges_only_a_foot_off_the_ground(contact, expected):
    import dataclasses

    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import SwingAnkle

    term = SwingAnkle(2.0, WalkerConfig(swing_ankle_free_deg=(-30.0, 5.0)), "rad")
    ankle_deg, shank_deg = (15.0, -70.0), (-30.0, 10.0)
    elevation = np.array([[0.0, shank_deg[leg], shank_deg[leg] + 90.0 + ankle_deg[leg]] for leg in (0, 1)])
    step = dataclasses.replace(_step_input(0, contact=contact), elevation_deg=elevation)
    assert term(step) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("contact, expected", [
    ((True, True), -1.5),    # left knee 50: 10 deg past 40 (0.5), right -40: 30 past -10 (capped at 1)
    ((False, True), -1.0),   # the left foot in the air is free
    ((False, False), 0.0),
])
def test_stance_knee_charges_only_a_foot_on_the_ground(contact, expected):
    import dataclasses

    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import StanceKnee

    term = StanceKnee(2.0, WalkerConfig(stance_knee_free_deg=(-10.0, 40.0)), "rad")
    knee_deg, shank_deg = (50.0, -40.0), (-30.0, 10.0)
    elevation = np.array([[shank_deg[leg] + knee_deg[leg], shank_deg[leg], 90.0] for leg in (0, 1)])
    step = dataclasses.replace(_step_input(0, contact=contact), elevation_deg=elevation)
    assert term(step) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("contact, left_ankle_x_m, expected", [
    ((True, True), -0.2, -0.5),   # the left leg trails: its thigh 10 deg past 0 (0.5) x w 2 / 2 legs
    ((True, True), 0.2, -1.0),    # the right leg trails: 25 deg past 0 (capped at 1)
    ((True, False), -0.2, 0.0),   # single support is free
    ((False, False), -0.2, 0.0),
])
def test_trailing_thigh_charges_only_the_trailing_leg_in_double_support(contact, left_ankle_x_m, expected):
    import dataclasses

    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import TrailingThigh

    term = TrailingThigh(2.0, WalkerConfig(trailing_thigh_free_deg=(-45.0, 0.0)), "rad")
    elevation = np.array([[10.0, -10.0, 90.0], [25.0, -10.0, 90.0]])
    points = np.zeros((2, 5, 3))
    points[0, :, 0] = left_ankle_x_m
    step = dataclasses.replace(_step_input(0, contact=contact), elevation_deg=elevation, points=points)
    assert term(step) == pytest.approx(expected, abs=1e-12)


def test_thigh_speed_charges_the_excess_past_its_free_speed():
    import dataclasses

    from planargait.errors import InputError
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import ThighSpeed

    config = WalkerConfig(thigh_speed_free_dps=180.0, control_dt=0.02)
    term = ThighSpeed(2.0, config, "rad")

    def step(left_deg, right_deg):
        elevation = np.array([[left_deg, -10.0, 90.0], [right_deg, -10.0, 90.0]])
        return dataclasses.replace(_step_input(0), elevation_deg=elevation)

    for _ in range(2):  # a reset forgets the last thigh angles
        assert term(step(0.0, 0.0)) == 0.0  # no speed on the first step
        # left 5 deg in 0.02 s = 250 deg/s, 70 past 180; right -10 deg = 500 deg/s backwards (capped at 1)
        assert term(step(5.0, -10.0)) == pytest.approx(-2.0 * (0.7 + 1.0) / 2.0, abs=1e-12)
        assert term(step(8.0, -10.0)) == 0.0  # 150 and 0 deg/s: free
        term.reset()
    with pytest.raises(InputError, match="thigh_speed_free_dps"):
        WalkerConfig(thigh_speed_free_dps=0.0)


def test_ankle_range_in_the_env_reads_the_posed_ankle(make_walker):
    env = make_walker(reward="proposed", reward_weights={"ankle_range": 2.0}, ankle_free_deg=(-25.0, 10.0))
    env.reset(options={"qpos": robot.pose_qpos(ankle_deg=(-40.0, 0.0), clearance_m=0.3)})
    _, reward, _, _, info = env.step(np.zeros(6))
    elevation = info["elevation_deg"][0]
    excess = -25.0 - (elevation[2] - elevation[1] - 90.0)
    assert excess == pytest.approx(15.0, abs=3.0)  # one control step of motion
    assert info["reward_ankle_range"] == pytest.approx(-2.0 * excess / 20.0 / 2.0, abs=1e-9)
    assert reward == pytest.approx(_terms(info).sum(), abs=1e-12)


@pytest.mark.parametrize("field", ["ankle_free_deg", "swing_ankle_free_deg", "stance_knee_free_deg",
                                   "trailing_thigh_free_deg", "thigh_free_deg"])
def test_a_free_range_must_be_low_then_high(field):
    from planargait.errors import InputError
    from planargait.sim.config import WalkerConfig

    with pytest.raises(InputError, match=f"{field} must be"):
        WalkerConfig(**{field: (10.0, -10.0)})


def test_set_support_flicker_steps_reaches_the_support_term(make_walker):
    from planargait.errors import InputError
    from planargait.sim.reward_terms import Support

    env = make_walker(reward="humanlike", max_double_support_s=0.25)
    env.reset(seed=0)
    env.set_support_flicker_steps(3)
    assert [term.flicker_steps for term in env._terms if isinstance(term, Support)] == [3]
    with pytest.raises(InputError, match="support_flicker_steps must be >= 1"):
        env.set_support_flicker_steps(0)


def test_contact_schedule_known_answer():
    import dataclasses

    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import ContactSchedule

    term = ContactSchedule(2.0, WalkerConfig(gait_clock_spm=110.0, clock_duty_factor=0.6, clock_slack=0.05), "rad")

    def cost(phase, contact):
        return term(dataclasses.replace(_step_input(1, contact=contact), clock_phase=phase))

    # Phase 0.3: the left leg mid-stance, the right (at 0.8) mid-swing.
    assert cost(0.3, (True, False)) == 0.0
    assert cost(0.3, (True, True)) == -1.0
    assert cost(0.3, (False, True)) == -2.0
    # Phase 0.02: the left leg's touchdown is within the slack, the right (0.52) is in stance.
    assert cost(0.02, (False, False)) == -1.0
    assert cost(0.02, (False, True)) == 0.0
    # Phase 0.57: the left leg's liftoff (at 0.6) is within the slack; the right (0.07) stands.
    assert cost(0.57, (False, True)) == cost(0.57, (True, True)) == 0.0


def test_contact_schedule_needs_a_clock(make_walker):
    from planargait.errors import InputError

    with pytest.raises(InputError, match="needs a gait clock: set env.gait_clock_spm"):
        make_walker(reward="humanlike", reward_weights={"contact_schedule": 1.0})


@pytest.mark.parametrize("settings, message", [
    ({"gait_clock_spm": -110.0}, "gait_clock_spm must be"),
    ({"clock_duty_factor": 1.0}, "clock_duty_factor must lie"),
    ({"clock_duty_factor": 0.6, "clock_slack": 0.25}, "clock_slack must lie"),
    ({"clock_coupling": 1.5}, "clock_coupling must lie"),
])
def test_clock_settings_are_checked(settings, message):
    from planargait.errors import InputError
    from planargait.sim.config import WalkerConfig

    with pytest.raises(InputError, match=message):
        WalkerConfig(**settings)


def test_pv3_excess_charges_the_pv3_of_each_complete_cycle_past_the_free_share():
    import dataclasses

    from planargait.gait.events import LegEvent
    from planargait.sim.config import WalkerConfig
    from planargait.sim.reward_terms import PlaneVarianceExcess

    phase = np.linspace(0.0, 2.0 * np.pi, 60, endpoint=False)
    thigh, shank = 20 * np.sin(phase), 30 * np.sin(phase - 1.0)

    def cycle(off_plane_deg):
        foot = 0.5 * thigh + 1.2 * shank + 90.0 + off_plane_deg * np.cos(3 * phase)
        return np.stack([thigh, shank, foot], axis=1)

    def closed_cycles(term, loops):
        """(value, scores) at each heel strike; the k-th ends loop k - 1."""
        land = LegEvent(0, "touchdown", "heel", 0, 0.0, 0.1)
        closed, step_index = [], 0
        for loop in loops:
            for row, angles in enumerate(loop):
                step = dataclasses.replace(_step_input(step_index, [land] if row == 0 else []),
                                           elevation_deg=np.stack([angles, angles]))
                value = term(step)
                if row == 0:
                    closed.append((value, [score for _, _, score in step.scores]))
                step_index += 1
        return closed

    pv3 = pca(cycle(18.0)).pv[2]
    assert 2.0 < pv3 < 7.0
    term = PlaneVarianceExcess(10.0, WalkerConfig(pv3_free_percent=2.0), "rad")
    closed = closed_cycles(term, [cycle(0.0), cycle(0.0), cycle(18.0), cycle(0.0)[:1]])
    # The first heel strike closes no cycle; a planar loop is free; off the plane a cycle costs its PV3 past
    # 2 % over a 5-point span.
    assert closed[0] == (0.0, [])
    assert closed[1][0] == 0.0 and closed[1][1][0].pv3 == pytest.approx(0.0, abs=1e-9)
    assert closed[3][1][0].pv3 == pytest.approx(pv3)
    assert closed[3][0] == pytest.approx(-10.0 * (pv3 - 2.0) / 5.0)
    assert closed[3][1][0].reward == closed[3][0]
    term.reset()
    assert closed_cycles(term, [cycle(18.0)[:1]]) == [(0.0, [])]  # a reset forgets the cycle under way
    # Past free + 5 points the cost stops at w.
    assert pca(cycle(25.0)).pv[2] > 5.0
    strict = PlaneVarianceExcess(10.0, WalkerConfig(pv3_free_percent=0.0), "rad")
    assert closed_cycles(strict, [cycle(0.0), cycle(25.0), cycle(0.0)[:1]])[2][0] == -10.0


@pytest.mark.parametrize("action_mode", ["torque", "pd"])
def test_action_rate_charges_the_change_of_the_policy_action(make_walker, action_mode):
    env = make_walker(reward="comparative", reward_weights={"action_rate": 2.0}, action_mode=action_mode)
    first, second = np.array([0.5, -0.2, 1.0, 0.0, 0.3, -1.0]), np.array([0.1, 0.4, 3.0, 0.0, -0.3, -1.0])
    for _ in range(2):  # a reset forgets the last episode's action
        env.reset(seed=1)
        _, _, _, _, info = env.step(first)
        assert info["reward_action_rate"] == 0.0
        _, _, _, _, info = env.step(second)
        moved = np.clip(second, -1.0, 1.0) - first  # the clipped action, not the pd torque
        assert info["reward_action_rate"] == pytest.approx(-2.0 * np.mean((moved / 2.0) ** 2), rel=1e-12)


@pytest.mark.parametrize("terminate", [True, False])
def test_fall_charges_the_first_unhealthy_step_once(make_walker, terminate):
    plain = make_walker(reward="humanlike", action_mode="pd", terminate_when_unhealthy=terminate)
    charged = make_walker(reward="humanlike", reward_weights={"fall": 50.0}, action_mode="pd",
                          terminate_when_unhealthy=terminate)
    for _ in range(2):  # a reset forgets the last episode's fall
        falls, differences, steps = [], [], 0
        for env in (plain, charged):
            env.reset(seed=0)
        while steps < 300:
            _, plain_reward, terminated, _, _ = plain.step(np.zeros(6))
            _, reward, charged_terminated, _, info = charged.step(np.zeros(6))
            assert charged_terminated == terminated
            falls.append(info["reward_fall"])
            differences.append(reward - plain_reward)
            steps += 1
            if terminated:
                break
        fell_at = next(i for i, value in enumerate(falls) if value != 0.0)
        assert fell_at < 150 and falls[fell_at] == -50.0  # a zero action falls (reset seed 0: 106 steps)
        assert falls.count(-50.0) == 1 and set(falls) == {0.0, -50.0}
        assert differences == pytest.approx([-50.0 if i == fell_at else 0.0 for i in range(len(falls))], abs=1e-9)
        assert terminate == (fell_at == len(falls) - 1)


@pytest.mark.parametrize("knee_weight, charged", [(0.0, False), (400.0, True)])
def test_fall_escape_charges_a_negative_mean_reward_over_the_discounted_steps_it_ends(make_walker, knee_weight,
                                                                                       charged):
    from planargait.errors import InputError
    from planargait.sim.config import WalkerConfig

    weights = {"fall": 25.0, "knee_range": knee_weight}
    plain = make_walker(reward="humanlike", reward_weights=weights, action_mode="pd", knee_free_deg=0.0)
    escaped = make_walker(reward="humanlike", reward_weights=weights, action_mode="pd", knee_free_deg=0.0,
                          fall_escape_gamma=0.9)
    for _ in range(2):  # a reset forgets the last episode's rewards
        for env in (plain, escaped):
            env.reset(seed=0)
        rewards, differences = [], []
        for _ in range(300):
            _, plain_reward, terminated, _, info = plain.step(np.zeros(6))
            _, reward, _, _, escaped_info = escaped.step(np.zeros(6))
            rewards.append(plain_reward - info["reward_fall"])
            differences.append(reward - plain_reward)
            if terminated:
                break
        assert terminated and 20 < len(rewards) < 300  # a zero action falls (reset seed 0: 106 steps)
        mean = np.mean(rewards[:-1])
        assert (mean < -0.1) if charged else (mean > 0.1)  # the knee's charge outweighs the pay, or not
        expected = min(0.0, mean) * 0.9 / 0.1
        assert differences[-1] == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert escaped_info["reward_fall"] == pytest.approx(-25.0 + expected, rel=1e-9)
        assert differences[:-1] == pytest.approx([0.0] * (len(rewards) - 1), abs=1e-9)

    lying = robot.pose_qpos(pitch_rad=1.3, clearance_m=0.0)
    escaped.reset(options={"qpos": lying})  # unhealthy on the first step: no mean to charge
    assert escaped.step(np.zeros(6))[4]["reward_fall"] == -25.0
    with pytest.raises(InputError, match="fall_escape_gamma must lie in"):
        WalkerConfig(fall_escape_gamma=1.0)
    with pytest.raises(InputError, match="charges through the fall term"):
        make_walker(reward="humanlike", fall_escape_gamma=0.99)


def test_fall_escape_forgets_an_episode_at_reset_and_charges_once():
    from planargait.sim.reward_terms import FallEscape

    escape = FallEscape(0.75)  # a horizon of 3 steps
    for alive, knee, charge in [(1.0, -2.0, -3.0), (1.0, -4.0, -9.0), (1.0, 0.5, 0.0)]:  # mean -1, -3, +1.5
        escape.reset()
        for _ in range(4):
            assert escape(alive + knee, True) == 0.0
        assert escape(-1.0 - 50.0, False) == pytest.approx(charge, abs=1e-12)  # the fall's own step is not in it
        assert escape(-1.0 - 50.0, False) == 0.0


def test_fall_escape_refuses_a_fall_that_ends_nothing_and_a_reward_floor():
    from planargait.errors import InputError
    from planargait.sim.config import WalkerConfig

    with pytest.raises(InputError, match="terminate_when_unhealthy off"):
        WalkerConfig(fall_escape_gamma=0.99, terminate_when_unhealthy=False)
    with pytest.raises(InputError, match="reward_floor"):
        WalkerConfig(fall_escape_gamma=0.99, reward_floor=0.0)


def test_reward_floor_holds_a_step_at_or_above_it_and_keeps_each_term(make_walker):
    from planargait.errors import InputError
    from planargait.sim.config import WalkerConfig

    lying = robot.pose_qpos(pitch_rad=1.3, clearance_m=0.0)
    plain, floored = make_walker(), make_walker(reward_floor=0.0)
    rewards, infos = [], []
    for env in (plain, floored):
        env.reset(options={"qpos": lying})
        _, reward, terminated, _, info = env.step(np.zeros(6))
        assert terminated
        rewards.append(reward)
        infos.append(_terms(info))
    np.testing.assert_array_equal(infos[0], infos[1])
    assert rewards[0] == pytest.approx(infos[0].sum()) and rewards[0] < 0.0
    assert rewards[1] == 0.0
    for env in (plain, floored):
        env.reset(seed=0)
    upright = [env.step(np.zeros(6))[1] for env in (plain, floored)]
    assert upright[0] > 0.0 and upright[1] == upright[0]
    with pytest.raises(InputError, match="reward_floor must be a finite number"):
        WalkerConfig(reward_floor=float("nan"))


def test_a_target_speed_set_in_the_env_is_the_speed_progress_pays_best_for(make_walker):
    from dataclasses import replace

    from planargait.errors import InputError
    from planargait.sim.reward_terms import Progress

    env = make_walker(reward="humanlike", target_speed_mps=1.2)
    dt = env.config.control_dt
    progress = next(term for term in env._terms if isinstance(term, Progress))

    def paid(speed_mps):
        return progress(replace(_step_input(1), advance_m=speed_mps * dt))

    assert max((0.4, 0.8, 1.2, 1.6), key=paid) == 1.2
    env.set_target_speed_mps(0.8)
    assert max((0.4, 0.8, 1.2, 1.6), key=paid) == 0.8
    assert paid(1.6) == pytest.approx(0.0, abs=1e-12)  # twice the target: paid nothing
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(InputError, match="target speed must be > 0"):
            env.set_target_speed_mps(bad)
    with pytest.raises(InputError, match="in an env made with target_speed_mps"):
        make_walker(reward="humanlike").set_target_speed_mps(1.0)
