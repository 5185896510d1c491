import gymnasium as gym
import numpy as np
import pytest
import torch

from planargait.learn.config import ReinforceConfig
from planargait.learn.reinforce import Reinforce, discounted_returns, reinforce_losses
from planargait.learn.reinforce import collect_episodes


def test_discounted_returns_of_a_4_step_episode():
    # G_3 = 4, G_2 = 3 + 0.5*4 = 5, G_1 = 2 + 0.5*5 = 4.5, G_0 = 1 + 0.5*4.5 = 3.25
    np.testing.assert_allclose(discounted_returns(np.array([1.0, 2, 3, 4]), 0.5), [3.25, 4.5, 5.0, 4.0])
    np.testing.assert_allclose(discounted_returns(np.array([1.0, 1, 1]), 1.0), [3, 2, 1])


def test_losses_against_hand_computed_values():
    log_probs = torch.tensor([-1.0, -2.0, -0.5, -1.5])
    values = torch.tensor([3.0, 4.0, 5.0, 3.0])
    returns = torch.tensor([3.25, 4.5, 5.0, 4.0])
    advantages = returns - values  # 0.25, 0.5, 0.0, 1.0
    policy, value = reinforce_losses(log_probs, values, advantages, returns, [4])
    # -sum log pi * A = -(-0.25 - 1.0 - 0 - 1.5) = 2.75; sum (V - G)^2 = 0.0625 + 0.25 + 0 + 1 = 1.3125
    assert policy.item() == pytest.approx(2.75)
    assert value.item() == pytest.approx(1.3125)
    # two episodes of two steps: per-episode sums averaged
    policy2, value2 = reinforce_losses(log_probs, values, advantages, returns, [2, 2])
    assert policy2.item() == pytest.approx((1.25 + 1.5) / 2)
    assert value2.item() == pytest.approx((0.3125 + 1.0) / 2)


class Bandit(gym.Env):
    """One-step continuous bandit: reward -(a - 0.6)^2 summed over the action's dimensions."""

    observation_space = gym.spaces.Box(-1, 1, (3,), np.float32)
    action_space = gym.spaces.Box(-1, 1, (2,), np.float32)

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(3, np.float32), {}

    def step(self, action):
        reward = -float(((np.asarray(action) - 0.6) ** 2).sum())
        return np.zeros(3, np.float32), reward, True, False, {}


def test_mean_action_moves_to_the_optimum():
    config = ReinforceConfig(policy_lr=3e-3, value_lr=1e-2, policy_hidden=[16], value_hidden=[16], log_std_init=-1.0)
    learner = Reinforce(3, 2, config, seed=0)
    envs = [Bandit() for _ in range(8)]
    start = learner.mean_action(np.zeros((1, 3), np.float32))[0]
    for update in range(60):  # 480 episodes
        learner.update(collect_episodes(envs, learner, list(range(update * 8, update * 8 + 8))))
    end = learner.mean_action(np.zeros((1, 3), np.float32))[0]
    assert np.abs(start - 0.6).max() > 0.5
    np.testing.assert_allclose(end, 0.6, atol=0.1)


def test_state_round_trip_restores_the_noise_stream():
    config = ReinforceConfig(policy_hidden=[8], value_hidden=[8], normalize_obs=True)
    a = Reinforce(3, 2, config, seed=1)
    a.update(collect_episodes([Bandit(), Bandit()], a, [0, 1]))
    b = Reinforce(3, 2, config, seed=99)
    b.load_state_dict(a.state_dict())
    obs = np.zeros((4, 3), np.float32)
    np.testing.assert_array_equal(a.sample(obs), b.sample(obs))
    np.testing.assert_array_equal(a.obs_rms.mean, b.obs_rms.mean)


@pytest.mark.parametrize("activation", ["tanh", "relu", "elu"])
def test_numpy_actor_equals_the_torch_policy(activation):
    config = ReinforceConfig(activation=activation)
    learner = Reinforce(22, 6, config, seed=3)
    obs = np.random.default_rng(0).normal(size=(5, 22)).astype(np.float32)
    with torch.no_grad():
        mean, log_std = learner.policy(torch.as_tensor(obs))
    np.testing.assert_allclose(learner.mean_action(obs), mean.numpy(), atol=1e-5)
    np.testing.assert_allclose(learner._actor(obs)[1], log_std.numpy(), atol=1e-5)


def test_written_out_log_prob_equals_torch_distributions():
    learner = Reinforce(22, 6, ReinforceConfig(), seed=4)
    obs = torch.randn(7, 22)
    actions = torch.randn(7, 6)
    expected = learner.policy.distribution(obs).log_prob(actions).sum(-1)
    torch.testing.assert_close(learner.policy.log_prob(obs, actions), expected)
