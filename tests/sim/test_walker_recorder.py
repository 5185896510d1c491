"""TrajectoryRecorder writes the SPEC 4 trajectory.npz."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from planargait.errors import InputError
from planargait.gait.angles import elevation_angles_deg
from planargait.gait.events import detect_contact_events
from planargait.gait.trajectory import TRAJECTORY_SHAPES, load_trajectory, recording_from_trajectory
from planargait.sim import ENV_ID, robot
from planargait.sim.recorder import TrajectoryRecorder
from planargait.sim.rewards import TERM_NAMES


def _record(tmp_path, steps=300, seed=5, reward="proposed", scale=0.4):
    env = TrajectoryRecorder(gym.make(ENV_ID, reward=reward), tmp_path / "trajectory.npz")
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    rewards = []
    for _ in range(steps):
        _, reward, terminated, truncated, _ = env.step(scale * rng.uniform(-1, 1, 6))
        rewards.append(reward)
        if terminated or truncated:
            break
    env.close()
    return load_trajectory(tmp_path / "trajectory.npz"), np.array(rewards), terminated


def test_trajectory_has_every_spec_key_with_its_shape(tmp_path):
    data, rewards, terminated = _record(tmp_path)
    steps = data["t"].shape[0]
    assert steps == len(rewards) + 1  # row 0 is the reset state
    for key, shape in TRAJECTORY_SHAPES.items():
        assert key in data, key
        expected = tuple(steps if s == "T" else (len(TERM_NAMES) if s == "K" else s) for s in shape)
        assert data[key].shape == expected, key
    np.testing.assert_allclose(np.diff(data["t"]), 0.0165)
    assert data["dt"] == pytest.approx(0.0165) and data["mass_kg"] == pytest.approx(23.68, abs=0.05)
    assert bool(data["terminated"]) == terminated
    assert list(data["reward_names"]) == list(TERM_NAMES)
    np.testing.assert_allclose(data["reward_terms"][1:].sum(axis=1), rewards, atol=1e-9)
    assert np.all(np.abs(data["actions"]) <= 1)


def test_recorded_elevation_equals_the_gait_core_on_recorded_points(tmp_path):
    data, _, _ = _record(tmp_path)
    np.testing.assert_allclose(data["elevation"], elevation_angles_deg(data["points"]), atol=1e-9)


def test_recorded_events_equal_offline_detection_of_recorded_contact(tmp_path):
    data, _, _ = _record(tmp_path, steps=400, scale=0.3)
    contact = data["contact"]
    assert np.all(np.isnan(data["contact_s_min"][~contact])) and np.all(np.isfinite(data["contact_s_min"][contact]))
    offline = detect_contact_events(contact, data["contact_s_min"], data["contact_s_max"], 3)
    # Events still pending at the episode's end were never confirmed.
    last = data["t"].shape[0] - 2
    for key in ("touchdown", "liftoff", "heel_strike", "toe_off"):
        np.testing.assert_array_equal(data[key][:last], getattr(offline, key)[:last], err_msg=key)
    assert data["touchdown"].any()


def test_recording_is_analysable(tmp_path):
    data, _, _ = _record(tmp_path)
    recording = recording_from_trajectory(data)
    assert recording.elevation_deg.shape == data["elevation"].shape


def test_episode_template_and_close_writes_an_unfinished_episode(tmp_path):
    env = TrajectoryRecorder(gym.make(ENV_ID), tmp_path / "ep_{episode:02d}.npz")
    for episode in range(2):
        env.reset(options={"qpos": robot.pose_qpos(clearance_m=0.05)})
        for _ in range(5):
            env.step(np.zeros(6))
    env.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ep_00.npz", "ep_01.npz"]
    data = load_trajectory(tmp_path / "ep_01.npz")
    assert data["t"].shape == (6,) and not bool(data["terminated"])


def test_recorder_needs_the_walker():
    env = TrajectoryRecorder(gym.make("CartPole-v1"), "unused.npz")
    with pytest.raises(InputError, match="WalkerEnv"):
        env.reset(seed=0)
