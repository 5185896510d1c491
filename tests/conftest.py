import os

# MuJoCo picks its OpenGL at import: off-screen (EGL) unless a display is there.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import numpy as np
import pytest

from planargait.gait.synthetic import synthetic_trajectory


@pytest.fixture
def trajectory():
    """A regular synthetic gait: 1000 steps, heel strikes, planar loops."""
    return synthetic_trajectory()


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
