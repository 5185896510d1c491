"""The shared-memory vector env gives what DummyVecEnv gives, with lean infos."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from planargait.learn import TrainConfig
from planargait.learn.runs import TERM_NAMES
from planargait.learn.environments import TrainingEnvFactory
from planargait.learn.vecenv import EnvPool, SharedMemoryVecEnv


def _factories(n: int) -> list[TrainingEnvFactory]:
    return [TrainingEnvFactory(TrainConfig(algo="ppo"), monitor=True) for _ in range(n)]


@pytest.mark.parametrize(("n_workers", "main_block"), [(1, True), (2, False), (0, True)])
def test_same_rollout_as_dummy_vec_env(n_workers, main_block):
    n_envs, steps = 5, 400
    dummy = DummyVecEnv(_factories(n_envs))
    shared = SharedMemoryVecEnv(_factories(n_envs), n_workers=n_workers, main_block=main_block)
    try:
        assert shared.env_is_wrapped(Monitor) == [True] * n_envs
        dummy.seed(3)
        shared.seed(3)
        np.testing.assert_array_equal(dummy.reset(), shared.reset())
        rng = np.random.default_rng(0)
        sums = np.zeros((n_envs, len(TERM_NAMES)))
        ends = 0
        for _ in range(steps):
            actions = rng.uniform(-1, 1, (n_envs, 6)).astype(np.float32)
            obs_d, rew_d, done_d, info_d = dummy.step(actions)
            obs_s, rew_s, done_s, info_s = shared.step(actions)
            np.testing.assert_array_equal(obs_d, obs_s)
            np.testing.assert_allclose(rew_d, rew_s, rtol=1e-6)
            np.testing.assert_array_equal(done_d, done_s)
            for i in range(n_envs):
                sums[i] += [info_d[i].get(f"reward_{t}", 0.0) for t in TERM_NAMES]
                if not done_d[i]:
                    assert info_s[i] == {}
                    continue
                ends += 1
                np.testing.assert_array_equal(info_d[i]["terminal_observation"], info_s[i]["terminal_observation"])
                assert info_d[i]["TimeLimit.truncated"] == info_s[i]["TimeLimit.truncated"]
                assert info_d[i]["episode"]["r"] == pytest.approx(info_s[i]["episode"]["r"])
                assert info_d[i]["episode"]["l"] == info_s[i]["episode"]["l"]
                got = [info_s[i].get(f"reward_{t}", 0.0) for t in TERM_NAMES]
                np.testing.assert_allclose(got, sums[i], rtol=1e-9, atol=1e-12)
                sums[i] = 0.0
        assert ends > 0  # random actions fall within 400 steps
        assert shared.get_attr("gait_info") == [False] * n_envs
    finally:
        dummy.close()
        shared.close()


def test_pool_steps_only_active_envs_without_auto_reset():
    pool = EnvPool(_factories(3), n_workers=1)
    try:
        pool.set_auto_reset(False)
        pool.reset([0, 1, 2])
        before = pool.obs.copy()
        active = np.array([True, False, True])
        pool.step(np.zeros((3, 6), np.float32), active=active)
        np.testing.assert_array_equal(pool.obs[1], before[1])
        assert not np.array_equal(pool.obs[0], before[0])
        assert not np.array_equal(pool.obs[2], before[2])
        assert pool.get_attr("gait_info", [2, 0]) == [False, False]
        with pytest.raises(RuntimeError, match="worker failed"):
            pool.env_method("no_such_method", (), {}, [2])
    finally:
        pool.close()


def test_reinforce_collection_on_a_pool_gives_the_same_episodes():
    from planargait.learn.reinforce import Reinforce
    from planargait.learn.environments import make_training_env
    from planargait.learn.reinforce import collect_episodes
    from planargait.learn.reinforce import collect_episodes_pool

    # Episodes of at most 18 steps, so that time-outs (with a final observation to bootstrap from) come too:
    # with a longer limit these seeds fall after 20, 16 and 17 steps.
    config = TrainConfig(algo="reinforce", envs=3, env={"max_episode_steps": 18})
    seeds = [11, 12, 13]
    envs = [make_training_env(config) for _ in seeds]
    pool = EnvPool([TrainingEnvFactory(config) for _ in range(4)], n_workers=1)
    try:
        expected = collect_episodes(envs, Reinforce(22, 6, config.reinforce, seed=5), seeds)
        got = collect_episodes_pool(pool, Reinforce(22, 6, config.reinforce, seed=5), seeds)
    finally:
        pool.close()
        for env in envs:
            env.close()
    for a, b in zip(expected, got):
        np.testing.assert_array_equal(a.obs, b.obs)
        np.testing.assert_array_equal(a.raw_obs, b.raw_obs)
        np.testing.assert_array_equal(a.actions, b.actions)
        np.testing.assert_array_equal(a.rewards, b.rewards)
        assert a.terminated == b.terminated
        if a.terminated:
            assert a.final_obs is None and b.final_obs is None
        else:
            np.testing.assert_array_equal(a.final_obs, b.final_obs)
        assert a.terms == pytest.approx(b.terms, rel=1e-12, abs=1e-12)
    assert {e.terminated for e in expected} == {True, False}
