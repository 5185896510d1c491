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


TINY_STAGE = """algo = "ppo"
steps = 256
envs = 2
log_every_steps = 64
checkpoint_every_s = 1e9
checkpoint_every_steps = 128
keep_checkpoints = 10
[ppo]
n_steps = 64
batch_size = 64
n_epochs = 1
net_arch = [16]
[env]
max_episode_steps = 40
"""
TINY_CHOICE = """
[choose]
seed = 500
episodes = 1
targets = "walk"
"""


@pytest.fixture
def tiny_recipe():
    """A factory: FOLDER/recipe.toml of two tiny PPO stages (FOLDER/first.toml, second.toml) and a choice."""
    def make(folder, choose=TINY_CHOICE, second='extends = "first.toml"\n[ppo]\nlearning_rate = 0.0001\n'):
        (folder / "first.toml").write_text(TINY_STAGE)
        (folder / "second.toml").write_text(second)
        path = folder / "recipe.toml"
        path.write_text('[[stage]]\nname = "first"\nconfig = "first.toml"\n'
                        '[[stage]]\nname = "second"\nconfig = "second.toml"\n' + choose)
        return path
    make.choice = TINY_CHOICE
    return make
