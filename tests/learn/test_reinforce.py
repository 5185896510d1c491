import gymnasium as gym
import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from planargait.learn.config import ReinforceConfig
from planargait.learn.reinforce import Reinforce, discounted_returns, reinforce_losses
from planargait.learn.reinforce import Episode, collect_episodes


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


# -- issue 14: the learner's open choices, each a test that fails on the settings of planargait < 0.3 ------------


class ConstantReward(gym.Env):
    """Reward 1 every step, the same observation throughout, a time-out (truncation) after ``horizon`` steps."""

    observation_space = gym.spaces.Box(-1, 1, (22,), np.float32)
    action_space = gym.spaces.Box(-1, 1, (6,), np.float32)

    def __init__(self, horizon: int) -> None:
        self.horizon, self.t = horizon, 0

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.full(22, 0.1, np.float32), {}

    def step(self, action):
        self.t += 1
        return np.full(22, 0.1, np.float32), 1.0, False, self.t >= self.horizon, {}


def _advantages_near_the_time_out(config: ReinforceConfig) -> np.ndarray:
    """Advantages of the last 10 steps of a 50-step episode under a baseline that already knows V = 100."""
    learner = Reinforce(22, 6, config, seed=0)
    with torch.no_grad():  # V(s) = 100 everywhere: 1 / (1 - 0.99) for a reward of 1 per step
        learner.value.output_layer.weight.zero_()
        learner.value.output_layer.bias.fill_(100.0)
    episode = collect_episodes([ConstantReward(horizon=50)], learner, [0])[0]
    assert not episode.terminated and episode.final_obs is not None
    advantages = learner.episode_returns([episode]) - learner.state_values(episode.obs)
    return advantages[-10:]


def test_a_time_out_is_not_a_fall():
    # Every state is worth 100, the last ones too: G_t = 1 + 0.99 V(S_t+1) = 100, advantage 0.
    np.testing.assert_allclose(_advantages_near_the_time_out(ReinforceConfig(gamma=0.99)), 0.0, atol=1e-4)
    # Without the bootstrap (planargait < 0.3) G falls to 1 at the time-out: the last step looks 99 worse.
    advantages = _advantages_near_the_time_out(ReinforceConfig(gamma=0.99, bootstrap_truncation=False))
    assert advantages[-1] == pytest.approx(-99.0) and (advantages < -50).all()


def test_a_fall_is_not_bootstrapped():
    learner = Reinforce(3, 2, ReinforceConfig(policy_hidden=[8], value_hidden=[8]), seed=0)
    with torch.no_grad():
        learner.value.output_layer.bias.fill_(100.0)
    episode = collect_episodes([Bandit()], learner, [0])[0]
    assert episode.terminated and episode.final_obs is None
    np.testing.assert_allclose(learner.episode_returns([episode]), episode.rewards)


def test_discounted_returns_bootstrap_the_value_after_a_time_out():
    # G_2 = 1 + 0.5 * 8 = 5, G_1 = 1 + 0.5 * 5 = 3.5, G_0 = 1 + 0.5 * 3.5 = 2.75
    np.testing.assert_allclose(discounted_returns(np.ones(3), 0.5, bootstrap=8.0), [2.75, 3.5, 5.0])
    assert discounted_returns(np.array([]), 0.5, bootstrap=8.0).shape == (0,)


def test_the_value_net_reaches_a_return_of_100_within_a_few_hundred_updates():
    # The paper's 22-220-33-5-1 value net on one-step episodes whose return jumps from 10 to 100 (as the
    # returns grow when a walker learns). One Adam step at 1e-3 per update on raw targets (planargait < 0.3)
    # needs about 10,000 updates to reach 90.
    learner = Reinforce(22, 6, ReinforceConfig(), seed=0)
    obs = np.random.default_rng(0).normal(size=(1, 22)).astype(np.float32)

    def update(episode_return: float) -> None:
        learner.update([Episode(obs=obs, raw_obs=obs, actions=np.zeros((1, 6), np.float32), rewards=np.array([episode_return]),
                                terminated=True)])

    for _ in range(20):
        update(10.0)
    assert learner.state_values(obs)[0] == pytest.approx(10.0, rel=0.05)
    for _ in range(300):
        update(100.0)
    assert learner.state_values(obs)[0] == pytest.approx(100.0, rel=0.05)


@given(scale=st.floats(1.0, 1e4), seed=st.integers(0, 2 ** 16))
@settings(max_examples=40, deadline=None)
def test_a_policy_can_never_pin_its_mean_past_the_action_bound(scale, seed):
    learner = Reinforce(22, 6, ReinforceConfig(), seed=seed)
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for parameter in learner.policy.parameters():
            parameter.copy_(scale * torch.randn(parameter.shape, generator=generator))
    learner._actor.sync()
    obs = scale * np.random.default_rng(seed).normal(size=(16, 22)).astype(np.float32)
    mean, log_std = learner._actor(obs)
    assert np.abs(mean).max() <= 1.0
    config = learner.config
    assert (config.log_std_min <= log_std).all() and (log_std <= config.log_std_max).all()
    with torch.no_grad():
        torch_mean, torch_log_std = learner.policy(torch.as_tensor(obs))
    assert torch_mean.abs().max() <= 1.0
    assert (torch_log_std >= config.log_std_min).all() and (torch_log_std <= config.log_std_max).all()


def test_log_std_keeps_a_gradient_at_its_bounds():
    # A clamp (planargait < 0.3) has zero gradient once log std reaches a bound: the state-dependent
    # variance can then never come back. The tanh rescale has a gradient everywhere.
    for config, has_gradient in ((ReinforceConfig(), True), (ReinforceConfig(log_std_bound="clamp"), False)):
        learner = Reinforce(22, 6, config, seed=0)
        with torch.no_grad():
            learner.policy.log_std.bias.fill_(config.log_std_min - 0.5 if config.log_std_bound == "clamp" else -4.0)
        _, log_std = learner.policy(torch.zeros(1, 22))
        log_std.sum().backward()
        assert (learner.policy.log_std.bias.grad.abs() > 0).all() == has_gradient


def test_the_initial_log_std_is_the_configured_one_under_either_bound():
    for bound in ("tanh", "clamp"):
        learner = Reinforce(22, 6, ReinforceConfig(log_std_bound=bound, log_std_init=-1.3), seed=0)
        assert learner._actor(np.zeros((1, 22)))[1] == pytest.approx(np.full((1, 6), -1.3))


def test_value_targets_follow_the_returns_without_moving_the_baseline():
    # PopArt: when the running mean and sd move, V(s) in return units stays where it was.
    learner = Reinforce(22, 6, ReinforceConfig(), seed=0)
    obs = np.random.default_rng(1).normal(size=(4, 22)).astype(np.float32)
    learner._rescale_returns(np.array([10.0, 20.0, 30.0]))  # the first update sets the scale
    assert (learner.return_scale.mean, learner.return_scale.sd) == pytest.approx((20.0, np.sqrt(200 / 3)))
    before = learner.state_values(obs)
    learner._rescale_returns(np.array([500.0, 700.0, 900.0]))
    np.testing.assert_allclose(learner.state_values(obs), before, rtol=1e-5, atol=1e-3)
    assert learner.return_scale.mean > 20.0 and learner.return_scale.sd > np.sqrt(200 / 3)


@pytest.mark.parametrize("centering", [True, False])
def test_advantage_scaling_keeps_the_sign_of_a_better_episode_without_centering(monkeypatch, centering):
    import planargait.learn.reinforce as reinforce_module
    seen = []

    def capture(log_probs, values, advantages, targets, lengths, reduction):
        seen.append(advantages.detach().clone())
        return reinforce_losses(log_probs, values, advantages, targets, lengths, reduction)

    monkeypatch.setattr(reinforce_module, "reinforce_losses", capture)
    config = ReinforceConfig(gamma=0.99, value_norm=False, normalize_advantages=True, advantage_centering=centering)
    learner = Reinforce(22, 6, config, seed=0)
    with torch.no_grad():  # V = 0 everywhere: every step of a reward-1 episode is better than expected
        learner.value.output_layer.weight.zero_()
        learner.value.output_layer.bias.zero_()
    learner.update(collect_episodes([ConstantReward(horizon=50)], learner, [0]))
    advantages = seen[0]
    assert advantages.std().item() == pytest.approx(1.0, rel=1e-3)
    if centering:  # the episode's surplus is removed: half its steps look worse than expected
        assert abs(advantages.mean().item()) < 1e-5 and (advantages < 0).any()
    else:
        assert (advantages > 0).all()
