"""Shared helpers of the walker tests."""

from __future__ import annotations

import numpy as np
import pytest

from planargait.sim import register_envs


@pytest.fixture(autouse=True, scope="session")
def _registered():
    register_envs()


@pytest.fixture
def make_walker():
    """``make_walker(**kwargs)`` -> a WalkerEnv closed after the test."""
    from planargait.sim.walker import WalkerEnv

    made = []

    def make(**kwargs):
        env = WalkerEnv(**kwargs)
        made.append(env)
        return env

    yield make
    for env in made:
        env.close()


@pytest.fixture
def rollout():
    """``rollout(env, steps, seed, action_seed=0)`` -> observations, rewards, infos."""
    return _rollout


def _rollout(env, steps: int, seed: int, action_seed: int = 0):
    """Observations, rewards and infos of ``steps`` random-action steps (stops at termination)."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    observations, rewards, infos = [obs], [], [info]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 6))
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards), infos
