"""The MuJoCo model is the PyBullet MJCF converted by MuJoCo 2.3.3 (scripts/convert_mjcf_for_mujoco.py)."""

import json
from importlib import resources

import mujoco
import numpy as np
import pytest

MJCF = resources.files("planargait") / "data" / "mjcf"


def test_the_converted_model_has_the_frames_and_masses_of_the_stock_one():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
    from convert_mjcf_for_mujoco import frames

    with resources.as_file(MJCF / "walker2d_mujoco.xml") as path:
        model = mujoco.MjModel.from_xml_path(str(path))
    expected = json.loads((MJCF / "walker2d_mujoco.check.json").read_text())
    assert expected["mujoco"] == "2.3.3" and mujoco.__version__ != "2.3.3"
    found = frames(model)
    for pose_found, pose_expected in zip(found["poses"], expected["poses"], strict=True):
        np.testing.assert_allclose(pose_found["qpos"], pose_expected["qpos"])
        for key in ("xpos", "xquat", "geom_xpos", "geom_xmat"):
            np.testing.assert_allclose(pose_found[key], pose_expected[key], atol=1e-9)
    for key in ("body_mass", "body_inertia", "geom_size"):
        np.testing.assert_allclose(found[key], expected[key], rtol=1e-9, atol=1e-12)
    assert [model.body(i).name for i in range(model.nbody)] == [
        "world", "torso", "thigh", "leg", "foot", "thigh_left", "leg_left", "foot_left"]


def test_current_mujoco_refuses_the_stock_file():
    with resources.as_file(MJCF / "walker2d.xml") as path, pytest.raises(ValueError, match="global coordinates"):
        mujoco.MjModel.from_xml_path(str(path))
