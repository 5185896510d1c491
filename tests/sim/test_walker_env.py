"""Gymnasium interface, registration, determinism, bad input (issue 3)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import warnings

import gymnasium as gym
import numpy as np
import pytest

from planargait.errors import InputError
from planargait.sim import ENV_ID, robot
from planargait.sim.rewards import PRESETS


@pytest.mark.parametrize("kwargs", [{}, {"render_mode": "rgb_array", "width": 64, "height": 48}, {"action_mode": "pd"}])
def test_check_env_without_warnings(kwargs):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(ENV_ID, **kwargs).unwrapped  # with its spec, as check_env wants
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env, skip_render_check="render_mode" not in kwargs)
    finally:
        env.close()


def test_registered_with_time_limit():
    env = gym.make(ENV_ID, reward="comparative")
    try:
        assert env.spec.max_episode_steps == 1000
        assert env.unwrapped.reward_config.preset == "comparative"
        obs, _ = env.reset(seed=0)
        assert obs.shape == (22,) and obs.dtype == np.float32
    finally:
        env.close()


def test_module_prefix_form_and_no_eager_pybullet():
    code = textwrap.dedent(
        """
        import sys
        import planargait.sim
        planargait.sim.register_envs()
        assert "pybullet" not in sys.modules, "importing planargait.sim imported pybullet"
        import gymnasium as gym
        env = gym.make("planargait:planargait/Walker2D-v0")
        assert "pybullet" not in sys.modules, "constructing the env started pybullet"
        env.reset(seed=0)
        assert "pybullet" in sys.modules
        env.close()
        print("ok")
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("ok")


def test_spaces_and_observation_layout(make_walker):
    env = make_walker()
    obs, info = env.reset(options={"qpos": robot.pose_qpos(hip_deg=(30, 0), clearance_m=0.3)})
    assert env.observation_space.contains(obs) and env.action_space.shape == (6,)
    assert obs[0] == 0.0 and obs[1] == pytest.approx(0.0, abs=1e-6) and obs[2] == pytest.approx(1.0)
    left_hip = (np.radians(30) - np.radians(57.5)) / np.radians(77.5)
    assert obs[8] == pytest.approx(left_hip, abs=1e-5)
    np.testing.assert_allclose(obs[8:20:2], (info["joint_angles"] - env._joint_mid) * env._joint_inv_half, atol=1e-6)
    np.testing.assert_array_equal(obs[20:], [0.0, 0.0])  # in the air
    obs, _, _, _, info = env.step(np.zeros(6))
    np.testing.assert_allclose(obs[9:20:2], 0.1 * info["joint_speeds"], atol=1e-6)


def test_same_seed_same_trajectory_in_two_instances_and_after_history(make_walker, rollout):
    first, rewards_first, _ = rollout(make_walker(), 200, seed=7)
    second_env = make_walker()
    rollout(second_env, 50, seed=99, action_seed=5)  # some history first
    second, rewards_second, _ = rollout(second_env, 200, seed=7)
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(rewards_first, rewards_second)
    other, _, _ = rollout(make_walker(), 200, seed=8)
    assert not np.array_equal(first[:5], other[:5])


def test_same_seed_same_trajectory_in_a_subprocess(make_walker, rollout):
    code = textwrap.dedent(
        """
        import sys
        import numpy as np
        from planargait.sim.walker import WalkerEnv
        env = WalkerEnv()
        obs, _ = env.reset(seed=7)
        rng = np.random.default_rng(0)
        out = [obs]
        for _ in range(200):
            obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 6))
            out.append(obs)
            if terminated:
                break
        print("RESULT " + np.array(out).tobytes().hex())
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    local, _, _ = rollout(make_walker(), 200, seed=7)
    line = next(line for line in result.stdout.splitlines() if line.startswith("RESULT "))
    remote = np.frombuffer(bytes.fromhex(line.split()[1]), dtype=np.float32).reshape(-1, 22)
    np.testing.assert_array_equal(local, remote)


def test_close_is_safe_twice_and_env_restarts(make_walker):
    env = make_walker()
    env.close()  # before any reset
    env.reset(seed=0)
    env.close()
    env.close()
    obs, _ = env.reset(seed=0)
    assert obs.shape == (22,)


def test_non_finite_actions_raise_and_leave_the_simulation_alone(make_walker):
    env = make_walker()
    env.reset(seed=0)
    before = env.client.getJointStates(env.body, list(robot.JOINT_LINKS))
    for bad in ([np.nan, 0, 0, 0, 0, 0], [0, 0, np.inf, 0, 0, 0], [0, 0, 0, 0, 0, -np.inf]):
        with pytest.raises(ValueError, match="finite"):
            env.step(np.array(bad))
    assert env.client.getJointStates(env.body, list(robot.JOINT_LINKS)) == before
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(5))


def test_out_of_range_actions_are_clipped(make_walker):
    env = make_walker(reward="comparative")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([5.0, -3.0, 2.0, 0.5, -1.5, 1.0]))
    np.testing.assert_allclose(info["torques"], [40, -40, 12, 20, -40, 12])
    assert info["reward_torque"] == pytest.approx(-0.1 * (1 + 1 + 1 + 0.25 + 1 + 1) / 6)


@pytest.mark.parametrize("span_deg", [None, (30.0, 50.0, 20.0)])
def test_pd_actions_set_joint_targets_and_the_costs_read_the_torque(make_walker, span_deg):
    env = make_walker(reward="comparative", action_mode="pd", pd_kp=(50.0, 60.0, 10.0), pd_kd=(1.0, 2.0, 0.5),
                      pd_span_deg=span_deg)
    _, info = env.reset(seed=3)
    angles, speeds = info["joint_angles"], info["joint_speeds"]
    action = np.array([1.0, 1.0, 0.5, 0.2, -0.3, -1.0])
    lower, upper = env.joint_lower_rad, env.joint_upper_rad
    neutral = np.radians([0.0, -15.0, 0.0] * 2)
    span = (upper - lower) / 2.0 if span_deg is None else np.radians(span_deg * 2)
    target = np.clip(neutral + action * span, lower, upper)
    assert target[1] == upper[1] and 0.0 < target[0] < upper[0]  # the knee's target held at its limit
    if span_deg is not None:
        assert target[4] == pytest.approx(np.radians(-15.0 - 0.3 * 50.0), abs=1e-12)
    kp, kd = np.array([50.0, 60.0, 10.0] * 2), np.array([1.0, 2.0, 0.5] * 2)
    expected = np.clip(kp * (target - angles) - kd * speeds, -env.torque_limits, env.torque_limits)
    _, _, _, _, info = env.step(action)
    np.testing.assert_allclose(info["torques"], expected, rtol=1e-12)
    if span_deg is None:  # the full span drives some joints into their torque limits
        assert (np.abs(expected) == env.torque_limits).any() and (np.abs(expected) < env.torque_limits).any()
    share = expected / env.torque_limits
    assert info["reward_torque"] == pytest.approx(-0.1 * np.mean(share ** 2))


def test_pd_actions_hold_a_pose_without_gravity(make_walker):
    env = make_walker(action_mode="pd", gravity=0.0, terminate_when_unhealthy=False)
    env.reset(seed=0)
    action = np.array([0.3, -0.2, 0.1, 0.1, -0.5, -0.3])
    lower, upper = env.joint_lower_rad, env.joint_upper_rad
    target = np.radians([0.0, -15.0, 0.0] * 2) + action * (upper - lower) / 2.0
    assert ((lower < target) & (target < upper)).all()
    errors = []
    for _ in range(240):
        _, _, _, _, info = env.step(action)
        errors.append(np.degrees(np.abs(info["joint_angles"] - target)).max())
    assert errors[0] > 20.0 and max(errors[-30:]) < 3.0


def test_step_before_reset_is_an_error(make_walker):
    with pytest.raises(gym.error.ResetNeeded):
        make_walker().step(np.zeros(6))


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(reward="nope"), ["reward preset", "proposed", "comparative", "planar_deg", "heel_bonus", "pv3"]),
        (dict(reward_weights={"speed": 1.0}), ["reward term", "alive", "electricity", "pv3"]),
        (dict(planar_unit="grad"), ["angle unit", "rad", "deg"]),
        (dict(joint_ranges="human"), ["joint range preset", "table2", "stock"]),
        (dict(joint_ranges={"toe": (0, 1)}), ["joint", "hip", "knee", "ankle"]),
        (dict(rewrd="proposed"), ["WalkerEnv argument", "rewrd", "reward_weights", "joint_ranges"]),
        (dict(render_mode="human"), ["render mode", "rgb_array"]),
        (dict(action_mode="position"), ["action mode", "torque", "pd"]),
        (dict(action_mode="pd", pd_kp=(80.0, 80.0)), ["pd_kp", "hip, knee, ankle"]),
        (dict(action_mode="pd", pd_kd=(4.0, -1.0, 0.5)), ["pd_kd", ">= 0"]),
        (dict(action_mode="pd", pd_span_deg=(40.0, 0.0, 30.0)), ["pd_span_deg", "> 0", "none"]),
    ],
)
def test_bad_names_list_the_valid_ones(make_walker, kwargs, words):
    with pytest.raises(InputError) as caught:
        make_walker(**kwargs)
    for word in words:
        assert word in str(caught.value)


def test_bad_reset_options(make_walker):
    env = make_walker()
    with pytest.raises(InputError, match="qpos"):
        env.reset(options={"pose": [0] * 9})
    with pytest.raises(InputError, match="9 values"):
        env.reset(options={"qpos": [0, 1.3, 0]})
    with pytest.raises(InputError, match="finite"):
        env.reset(options={"qpos": [0, np.nan, 0, 0, 0, 0, 0, 0, 0]})


def test_set_state_places_the_robot(make_walker):
    env = make_walker()
    env.reset(seed=0)
    qpos = robot.pose_qpos(hip_deg=20, knee_deg=-30, clearance_m=0.2, x_m=1.0)
    env.set_state(qpos)
    states = env.client.getJointStates(env.body, list(robot.JOINT_LINKS))
    np.testing.assert_allclose([s[0] for s in states], qpos[3:], atol=1e-12)
    _, _, _, _, info = env.step(np.zeros(6))
    assert info["x_position"] == pytest.approx(1.0, abs=0.01)


def test_physics_blow_up_terminates_with_a_flag(make_walker):
    env = make_walker()
    env.reset(seed=0)
    env.client.resetJointState(env.body, robot.JOINT_LINKS[1], float("nan"), 0.0)  # corrupt the state
    obs, reward, terminated, truncated, info = env.step(np.zeros(6))
    assert terminated and not truncated and info["physics_blowup"]
    assert np.isfinite(obs).all() and env.observation_space.contains(obs)
    assert reward == -1.0 == info["reward_alive"]
    obs, _ = env.reset(seed=0)  # a reset recovers
    assert np.isfinite(obs).all()


def test_a_seeded_episode_after_a_physics_blow_up_is_that_of_a_fresh_env(make_walker):
    def rewards(env):
        env.reset(seed=0)
        return [env.step(np.full(6, 0.3))[1] for _ in range(30)]

    env = make_walker()
    first = rewards(env)
    env.client.resetJointState(env.body, robot.JOINT_LINKS[1], float("nan"), 0.0)
    assert env.step(np.zeros(6))[4]["physics_blowup"]
    assert rewards(env) == first


def test_physics_blow_up_costs_what_a_fall_costs(make_walker):
    # The knee's charge outweighs the pay, so that the escape charge is not 0.
    env = make_walker(reward="humanlike", reward_weights={"fall": 25.0, "knee_range": 400.0}, action_mode="pd",
                      knee_free_deg=0.0, fall_escape_gamma=0.9)
    for _ in range(2):  # the fall term and the escape charge are reset with the episode
        env.reset(seed=0)
        steps = [env.step(np.zeros(6)) for _ in range(20)]
        assert not any(terminated for _, _, terminated, _, _ in steps)
        paid = [reward for _, reward, _, _, _ in steps]
        assert np.mean(paid) < -0.1
        env.client.resetJointState(env.body, robot.JOINT_LINKS[1], float("nan"), 0.0)
        _, reward, terminated, _, info = env.step(np.zeros(6))
        assert terminated and info["physics_blowup"]
        expected_fall = -25.0 + min(0.0, float(np.mean(paid))) * 0.9 / 0.1
        assert info["reward_fall"] == pytest.approx(expected_fall, rel=1e-9)
        assert reward == pytest.approx(info["reward_alive"] + expected_fall, rel=1e-9)


@pytest.mark.parametrize("preset", PRESETS)
def test_random_episode_of_every_preset_runs_to_termination(preset):
    env = gym.make(ENV_ID, reward=preset)
    try:
        env.reset(seed=11)
        rng = np.random.default_rng(11)
        for step in range(1000):
            obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
            assert np.isfinite(reward) and env.observation_space.contains(obs)
            if terminated or truncated:
                break
        assert terminated or truncated
    finally:
        env.close()


def test_render_side_view_with_red_left_leg(make_walker):
    env = make_walker(render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    image = env.render()
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    red = (image[..., 0] > 150) & (image[..., 1] < 80) & (image[..., 2] < 80)
    assert red.sum() > 20
    # The camera follows the torso: the robot stays in the picture after moving.
    env.set_state(robot.pose_qpos(x_m=5.0))
    moved = env.render()
    red_moved = (moved[..., 0] > 150) & (moved[..., 1] < 80) & (moved[..., 2] < 80)
    assert red_moved.sum() > 20
    big = make_walker(render_mode="rgb_array", width=320, height=200)
    big.reset(seed=0)
    assert big.render().shape == (200, 320, 3)


def test_subprocess_vector_env_matches_sync():
    """Each worker starts its own simulator (the client is created lazily where the env steps)."""
    fns = [lambda: gym.make(ENV_ID, reward="comparative") for _ in range(2)]
    actions = np.random.default_rng(0).uniform(-1, 1, (10, 2, 6)).astype(np.float32)
    results = []
    for vector in (gym.vector.AsyncVectorEnv, gym.vector.SyncVectorEnv):
        envs = vector(fns)
        try:
            obs, _ = envs.reset(seed=[1, 2])
            out = [obs]
            for action in actions:
                out.append(envs.step(action)[0])
            results.append(np.array(out))
        finally:
            envs.close()
    np.testing.assert_array_equal(results[0], results[1])


def test_pickled_env_restarts_its_own_simulator(make_walker):
    import pickle

    env = make_walker()
    first, _ = env.reset(seed=3)
    copy = pickle.loads(pickle.dumps(env))
    try:
        with pytest.raises(gym.error.ResetNeeded):
            copy.step(np.zeros(6))
        again, _ = copy.reset(seed=3)
        np.testing.assert_array_equal(first, again)
    finally:
        copy.close()


def test_lean_info_keeps_rewards_and_events(make_walker):
    full, lean = make_walker(), make_walker(gait_info=False)
    obs_full, _ = full.reset(seed=2)
    obs_lean, info = lean.reset(seed=2)
    np.testing.assert_array_equal(obs_full, obs_lean)
    assert "elevation_deg" not in info
    _, reward, _, _, info = lean.step(np.zeros(6))
    assert reward == full.step(np.zeros(6))[1]
    assert {"events", "reward_planar", "reward_alive", "physics_blowup"} <= set(info)


def test_gait_clock_adds_its_phase_to_the_observation(make_walker):
    plain = make_walker()
    clocked = make_walker(gait_clock_spm=120.0)  # one cycle per second
    assert clocked.observation_space.shape == (24,)
    obs_plain, _ = plain.reset(seed=3)
    obs, _ = clocked.reset(seed=3)
    np.testing.assert_array_equal(obs[:22], obs_plain)  # the same pose: the phase is drawn after the noise
    phase0 = np.arctan2(obs[22], obs[23]) / (2 * np.pi) % 1.0
    for _ in range(10):
        obs, *_ = clocked.step(np.zeros(6))
    expected = (phase0 + 10 * clocked.control_dt) % 1.0
    np.testing.assert_allclose(obs[22:], [np.sin(2 * np.pi * expected), np.cos(2 * np.pi * expected)], atol=1e-6)
    obs, _ = clocked.reset(options={"qpos": robot.pose_qpos(clearance_m=0.0)})
    np.testing.assert_array_equal(obs[22:], [0.0, 1.0])  # a placed robot starts its clock at 0


def test_check_env_with_a_gait_clock():
    from gymnasium.utils.env_checker import check_env

    env = gym.make(ENV_ID, reward="humanlike", gait_clock_spm=110.0, reward_weights={"contact_schedule": 1.0}).unwrapped
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env, skip_render_check=True)
    finally:
        env.close()


@pytest.mark.parametrize("backend", ["pybullet", "mujoco"])
def test_the_assistance_holds_the_torso_up_only_at_the_scale_a_trainer_sets(make_walker, backend):
    from planargait.sim.config import WalkerConfig

    def stand(env, steps=300):
        env.reset(seed=0)
        pitches = []
        for _ in range(steps):
            _, _, terminated, _, info = env.step(np.zeros(6))
            pitches.append(info["qpos"][2])
            if terminated:
                break
        return np.array(pitches)

    plain = stand(make_walker(backend=backend, action_mode="pd"))
    aided = make_walker(backend=backend, action_mode="pd", assist_pitch_gains=(150.0, 3.0))
    np.testing.assert_array_equal(stand(aided), plain)  # never told: no aid, as in evaluation
    aided.set_assist_scale(1.0)
    held = stand(aided)
    assert len(plain) < 300 and abs(plain[-1]) > 0.5  # a zero action falls
    assert len(held) == 300 and np.abs(held).max() < 0.25
    with pytest.raises(InputError, match="assistance scale must lie in"):
        aided.set_assist_scale(1.5)
    with pytest.raises(InputError, match="assist_pitch_gains must give"):
        WalkerConfig(assist_pitch_gains=(150.0, -1.0))
