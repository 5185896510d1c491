import os

# MuJoCo picks its OpenGL at import: off-screen (EGL) unless a display is there.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import numpy as np
import pytest
from hypothesis import settings

# The property tests check values, not speed: a machine busy with training is no failure of them.
settings.register_profile("planargait", deadline=None)
settings.load_profile("planargait")

from planargait.gait.synthetic import synthetic_trajectory


@pytest.fixture
def trajectory():
    """A regular synthetic gait: 1000 steps, heel strikes, planar loops."""
    return synthetic_trajectory()


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
