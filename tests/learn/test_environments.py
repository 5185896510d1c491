"""planargait.learn.environments: the training walker's time limit (train_episode_steps)."""

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.learn import TrainConfig
from planargait.learn.environments import make_env, make_training_env


def _steps_until_truncated(env, limit: int) -> int:
    env.reset(seed=3)
    for step in range(1, limit + 1):
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
        assert not terminated
        if truncated:
            return step
    return limit + 1


def test_train_episode_steps_cuts_the_training_episodes_and_not_the_evaluated_ones():
    config = TrainConfig(preset="humanlike", algo="ppo", train_episode_steps=4)
    training, evaluated = make_training_env(config), make_env(config)
    try:
        assert _steps_until_truncated(training, 10) == 4
        assert _steps_until_truncated(evaluated, 10) == 11  # the env's 1000
    finally:
        training.close()
        evaluated.close()


def test_train_episode_steps_below_zero_is_refused():
    with pytest.raises(InputError, match="train_episode_steps must be >= 0"):
        TrainConfig(train_episode_steps=-1).validate()


def test_a_ramp_gate_longer_than_the_training_episodes_is_refused():
    with pytest.raises(InputError, match="can never be reached"):
        TrainConfig(algo="ppo", train_episode_steps=250, ramp_after_episode_length=500, ramp_terms=["knee_range"],
                    ramp_steps=1000).validate()
    TrainConfig(algo="ppo", train_episode_steps=500, ramp_after_episode_length=500, ramp_terms=["knee_range"],
                ramp_steps=1000).validate()
