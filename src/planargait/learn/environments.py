"""The walker a training config describes, and the reset seeds of its episodes."""

from __future__ import annotations

from typing import Any

import numpy as np

from planargait.learn.config import TrainConfig


def make_env(config: TrainConfig, **extra: Any):
    """The walker for a config (reward preset, weights and env arguments)."""
    from planargait.sim import make_env as make_walker

    weights = {term: float(weight) for term, weight in config.reward_weights.items()}
    limit = {} if config.env.max_episode_steps is None else {"max_episode_steps": config.env.max_episode_steps}
    return make_walker(reward=config.preset, reward_weights=weights, config=config.env, **{**limit, **extra})


def make_training_env(config: TrainConfig):
    """The walker for training: without the gait sensing in ``info`` (faster) unless asked for, and with
    ``train_episode_steps``' time limit where it has one."""
    extra = {} if config.env.gait_info is not None else {"gait_info": False}
    if config.train_episode_steps:
        extra["max_episode_steps"] = config.train_episode_steps
    return make_env(config, **extra)


class TrainingEnvFactory:
    """Picklable constructor of the training walker, for worker processes (each builds its own
    PyBullet client); ``monitor`` wraps it in SB3's Monitor (episode returns in ``info``)."""

    def __init__(self, config: TrainConfig, monitor: bool = False) -> None:
        self.config, self.monitor = config, monitor

    def __call__(self):
        env = make_training_env(self.config)
        if self.monitor:
            from stable_baselines3.common.monitor import Monitor

            env = Monitor(env)
        return env


def episode_seed(seed: int, episode: int) -> int:
    """The reset seed of episode ``episode``: a function of the counters, so resume repeats it."""
    return int(np.random.SeedSequence([seed, episode]).generate_state(1)[0])
