"""Robot geometry and sign conventions (SPEC 1.1, 2.1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planargait.gait.angles import elevation_angles_deg
from planargait.sim import robot


def _placed(env, **pose):
    _, info = env.reset(options={"qpos": robot.pose_qpos(**pose)})
    return info


def test_hip_flexion_puts_the_knee_ahead_of_the_hip(make_walker):
    info = _placed(make_walker(), hip_deg=30)
    hip, knee = info["points"][:, 0], info["points"][:, 1]
    assert np.all(knee[:, 0] > hip[:, 0] + 0.2)
    np.testing.assert_allclose(info["elevation_deg"][:, 0], 30.0, atol=1e-4)
    np.testing.assert_allclose(info["joint_angles"][[0, 3]], math.radians(30), atol=1e-9)


def test_knee_flexion_is_negative(make_walker):
    # Knee flexion swings the shank back: the ankle behind the knee.
    info = _placed(make_walker(), knee_deg=-40)
    knee, ankle = info["points"][:, 1], info["points"][:, 2]
    assert np.all(ankle[:, 0] < knee[:, 0] - 0.2)
    np.testing.assert_allclose(info["elevation_deg"][:, 1], -40.0, atol=1e-4)
    lower, upper = robot.TABLE2_RANGES_DEG["knee"]
    assert lower < 0 and upper == 0


def test_dorsiflexion_raises_the_toe(make_walker):
    info = _placed(make_walker(), ankle_deg=20)
    heel, toe = info["points"][:, 3], info["points"][:, 4]
    assert np.all(toe[:, 2] > heel[:, 2] + 0.05)
    np.testing.assert_allclose(info["elevation_deg"][:, 2], 110.0, atol=1e-4)
    info = _placed(make_walker(), ankle_deg=-30)
    assert np.all(info["points"][:, 4, 2] < info["points"][:, 3, 2] - 0.05)


def test_standing_pose_has_flat_feet_and_vertical_legs(make_walker):
    info = _placed(make_walker())
    np.testing.assert_allclose(info["elevation_deg"], [[0, 0, 90], [0, 0, 90]], atol=1e-4)
    points = info["points"]
    np.testing.assert_allclose(points[:, 4] - points[:, 3], [[0.2, 0, 0]] * 2, atol=1e-6)
    assert abs(points[:, 3:, 2].min() - robot.FOOT_RADIUS_M - 0.02) < 1e-6  # clearance of pose_qpos


def test_leg_order_left_first(make_walker):
    info = _placed(make_walker(), hip_deg=(30, -10))
    np.testing.assert_allclose(info["elevation_deg"][:, 0], [30, -10], atol=1e-4)
    env = make_walker()
    env.reset(seed=0)
    client, body = env.client, env.body
    names = [client.getJointInfo(body, j)[1].decode() for j in robot.JOINT_LINKS]
    assert names == ["thigh_left_joint", "leg_left_joint", "foot_left_joint", "thigh_joint", "leg_joint", "foot_joint"]


@pytest.mark.parametrize("preset, expected", [("table2", robot.TABLE2_RANGES_DEG), ("stock", robot.STOCK_RANGES_DEG)])
def test_joint_limits_read_back_from_pybullet(make_walker, preset, expected):
    env = make_walker(joint_ranges=preset)
    env.reset(seed=0)
    for joint, kind in zip(robot.JOINT_LINKS, robot.JOINT_KINDS * 2):
        info = env.client.getJointInfo(env.body, joint)
        np.testing.assert_allclose(np.degrees(info[8:10]), expected[kind], atol=1e-4)


def test_table2_values():
    assert robot.TABLE2_RANGES_DEG == {"hip": (-20.0, 135.0), "knee": (-140.0, 0.0), "ankle": (-45.0, 25.0)}


def test_custom_ranges_and_observation_scaling(make_walker):
    env = make_walker(joint_ranges={"ankle": (-30, 30)})
    obs, _ = env.reset(options={"qpos": robot.pose_qpos(ankle_deg=15)})
    assert env.client.getJointInfo(env.body, robot.JOINT_LINKS[2])[9] == pytest.approx(math.radians(30), abs=1e-6)
    assert obs[12] == pytest.approx(0.5, abs=1e-5)  # left ankle position scaled to -1..1
    assert obs[8] == pytest.approx(2 * (0 - 57.5) / 155, abs=1e-5)  # hip 0 in -20..135


def test_body_position_and_velocity_match_pybullet(make_walker):
    """The shortcut for Gymperium's body position (mean of the 16 links) is exact."""
    env = make_walker()
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(15):
        env.step(rng.uniform(-1, 1, 6))
        sense = env._sense
        links = env.client.getLinkStates(env.body, list(range(robot.N_LINKS)))
        mean = np.mean([link[0] for link in links], axis=0)
        np.testing.assert_allclose(sense.body_xy, mean[:2], atol=1e-6)
        torso = env.client.getLinkState(env.body, robot.TORSO_LINK, computeLinkVelocity=1)
        np.testing.assert_allclose(sense.vel, torso[6])


def test_elevation_angles_equal_the_gait_core(make_walker):
    env = make_walker()
    env.reset(seed=2)
    rng = np.random.default_rng(1)
    for _ in range(25):
        _, _, terminated, _, info = env.step(rng.uniform(-1, 1, 6))
        np.testing.assert_allclose(info["elevation_deg"], elevation_angles_deg(info["points"]), atol=1e-9)
        if terminated:
            break


def test_mass_and_torque_limits(make_walker):
    env = make_walker()
    assert env.mass_kg == pytest.approx(23.68, abs=0.05)
    np.testing.assert_allclose(env.torque_limits, [40, 40, 12, 40, 40, 12])
