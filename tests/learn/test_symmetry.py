"""The mirror-equivariant PPO policy (ppo.mirror_policy)."""

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from planargait.errors import InputError
from planargait.learn import TrainConfig, load_policy, train
from planargait.learn.config import apply_overrides
from planargait.learn.symmetry import MirrorRunningMeanStd, mirror_action, mirror_obs

MIRROR = ["ppo.mirror_policy=true", "ppo.use_sde=false", "ppo.n_steps=64", "ppo.batch_size=64",
          "ppo.n_epochs=2", "ppo.net_arch=[32, 32]"]
finite = st.floats(-5, 5, width=32)


@given(arrays(np.float32, (3, 22), elements=finite))
def test_mirroring_twice_is_the_identity(obs):
    np.testing.assert_array_equal(mirror_obs(mirror_obs(obs)), obs)
    np.testing.assert_array_equal(mirror_obs(torch.as_tensor(obs)).numpy(), mirror_obs(obs))


def test_mirror_swaps_the_legs_known_answer():
    obs = np.arange(22, dtype=np.float32)
    mirrored = mirror_obs(obs)
    assert list(mirrored[8:14]) == list(range(14, 20)) and list(mirrored[14:20]) == list(range(8, 14))
    assert list(mirrored[20:]) == [21, 20] and mirrored[1] == -1 and mirrored[4] == -4 and mirrored[7] == 7
    assert list(mirror_action(np.arange(6))) == [3, 4, 5, 0, 1, 2]


def test_mirror_of_a_clocked_observation_moves_the_clock_half_a_cycle():
    obs = np.arange(24, dtype=np.float32)
    mirrored = mirror_obs(obs)
    np.testing.assert_array_equal(mirrored[:22], mirror_obs(obs[:22]))
    assert list(mirrored[22:]) == [-22, -23]  # sin and cos of the phase plus one half
    np.testing.assert_array_equal(mirror_obs(mirrored), obs)
    with pytest.raises(ValueError, match="22 or 24"):
        mirror_obs(np.zeros(23))


def test_a_clocked_mirror_policy_is_equivariant(tmp_path):
    config = apply_overrides(TrainConfig(algo="ppo", preset="humanlike", steps=128, envs=2, log_every_steps=64),
                             [*MIRROR, "env.gait_clock_spm=110", "reward_weights.contact_schedule=1"])
    result = train(config, out=tmp_path / "run")
    policy = load_policy(result.run.path)
    obs = np.random.default_rng(0).uniform(-3, 3, (8, 24))
    np.testing.assert_allclose(mirror_action(policy.act(obs)), policy.act(mirror_obs(obs)), atol=1e-5)
    np.testing.assert_allclose(policy.obs_stats["mean"], mirror_obs(policy.obs_stats["mean"]), atol=1e-12)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    config = apply_overrides(TrainConfig(algo="ppo", preset="humanlike", steps=256, envs=2, log_every_steps=64), MIRROR)
    return train(config, out=tmp_path_factory.mktemp("mirror") / "run")


@settings(max_examples=25, deadline=None)
@given(arrays(np.float64, (4, 22), elements=st.floats(-3, 3)))
def test_trained_policy_is_mirror_equivariant(trained, obs):
    policy = load_policy(trained.run.path)
    np.testing.assert_allclose(mirror_action(policy.act(obs)), policy.act(mirror_obs(obs)), atol=1e-5)


def test_training_changed_the_leg_network_and_the_statistics_stay_symmetric(trained):
    policy = load_policy(trained.run.path)
    stats = policy.obs_stats
    np.testing.assert_allclose(stats["mean"], mirror_obs(stats["mean"]), atol=1e-12)
    np.testing.assert_allclose(stats["var"], stats["var"][[*range(8), *range(14, 20), *range(8, 14), 21, 20]])
    assert np.any(stats["mean"] != 0)


def test_running_statistics_symmetrise_a_lopsided_batch():
    rms = MirrorRunningMeanStd(shape=(22,))
    batch = np.zeros((10, 22))
    batch[:, 8] = 2.0  # only the left hip moves
    batch[:, 4] = 1.0  # sideways drift
    rms.update(batch)
    assert rms.mean[8] == pytest.approx(rms.mean[14]) and rms.mean[4] == 0.0


def test_mirror_policy_with_gsde_is_refused_before_writing(tmp_path):
    config = TrainConfig(algo="ppo", steps=64)
    config.ppo.mirror_policy = True
    with pytest.raises(InputError, match="use_sde=false"):
        train(config, out=tmp_path / "run")
    with pytest.raises(InputError, match="use_sde=false"):
        apply_overrides(TrainConfig(algo="ppo"), ["ppo.mirror_policy=true"])
    assert not (tmp_path / "run").exists()
