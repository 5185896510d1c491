"""The MuJoCo backend: the same robot, sensing and events as on PyBullet (issue 16's parity tests)."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from planargait.errors import InputError
from planargait.gait.events import StreamingContactEvents
from planargait.sim import robot


def _random_poses(count, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield robot.pose_qpos(hip_deg=tuple(rng.uniform(-20, 100, 2)), knee_deg=tuple(rng.uniform(-130, 0, 2)),
                              ankle_deg=tuple(rng.uniform(-40, 20, 2)), pitch_rad=float(rng.uniform(-0.5, 0.5)),
                              clearance_m=0.3, x_m=float(rng.uniform(-1, 1)))


def test_the_same_qpos_gives_the_same_points_and_angles_on_both_engines(make_walker):
    bullet, mujoco = make_walker(backend="pybullet"), make_walker(backend="mujoco")
    for qpos in _random_poses(12):
        _, a = bullet.reset(options={"qpos": qpos})
        _, b = mujoco.reset(options={"qpos": qpos})
        np.testing.assert_allclose(b["points"], a["points"], atol=1e-6)
        np.testing.assert_allclose(b["elevation_deg"], a["elevation_deg"], atol=1e-4)
        np.testing.assert_allclose(b["torso_xyz"], a["torso_xyz"], atol=1e-6)
        assert b["torso_pitch"] == pytest.approx(a["torso_pitch"], abs=1e-9)
        np.testing.assert_allclose(b["qpos"], qpos, atol=1e-12)
    assert mujoco.mass_kg == pytest.approx(bullet.mass_kg, rel=1e-6)


def _first_touchdown(env, qpos):
    env.reset(options={"qpos": qpos})
    events = StreamingContactEvents(n_legs=2, min_hold_steps=3)
    for step in range(80):
        _, _, _, _, info = env.step(np.zeros(6))
        for event in events.update(info["contact"], info["contact_s_min"], info["contact_s_max"]):
            if event.kind == "touchdown":
                return step, event.strike
    raise AssertionError("the foot never touched down")


@pytest.mark.parametrize("ankle_deg, strike", [(20.0, "heel"), (0.0, "flat"), (-30.0, "toe")])
def test_dropped_feet_land_the_same_way_on_both_engines(make_walker, ankle_deg, strike):
    qpos = robot.pose_qpos(ankle_deg=ankle_deg, hip_deg=10.0, knee_deg=-10.0, clearance_m=0.05)
    steps = {}
    for backend in ("pybullet", "mujoco"):
        steps[backend], found = _first_touchdown(make_walker(backend=backend), qpos)
        assert found == strike, backend
    assert abs(steps["mujoco"] - steps["pybullet"]) <= 2  # soft contact: a step later at most 2


def test_check_env_and_same_seed_determinism_on_mujoco(make_walker, rollout):
    env = make_walker(backend="mujoco", reward="humanlike")
    check_env(env, skip_render_check=True)
    first = rollout(env, 200, seed=4)
    second = rollout(make_walker(backend="mujoco", reward="humanlike"), 200, seed=4)
    np.testing.assert_array_equal(np.array(first[0]), np.array(second[0]))
    np.testing.assert_array_equal(np.array(first[1]), np.array(second[1]))


def test_pybullet_handles_are_refused_on_mujoco_and_render_is_an_image_or_one_line(make_walker):
    env = make_walker(backend="mujoco", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    with pytest.raises(InputError, match="runs on mujoco"):
        _ = env.client
    try:
        image = env.render()
    except InputError as error:  # no OpenGL context on this machine
        assert "MUJOCO_GL" in str(error) and "\n" not in str(error)
    else:
        assert image.shape == (48, 64, 3) and image.dtype == np.uint8 and image.std() > 0
    with pytest.raises(InputError, match="unknown physics backend 'ode'"):
        make_walker(backend="ode")
