"""The paper's learner: REINFORCE with a state-value baseline (SPEC 1.4).

Per episode, with Monte-Carlo returns ``G_t = sum_k gamma^(k-1) R_(t+k)``:

- policy loss ``-sum_t log pi(A_t | S_t) (G_t - V(S_t))`` (the baseline is
  detached), RMSprop (the paper's Eq. 13);
- value loss ``sum_t (V(S_t) - G_t)^2``, Adam (Eq. 15);
- both networks updated after every episode, or after a batch of ``envs``
  episodes collected side by side (their losses averaged).

What the paper leaves open is set so that the learner learns (issue 14), each a
field of :class:`~planargait.learn.config.ReinforceConfig`:

- a time-out is not a fall: at truncation the return is bootstrapped,
  ``G_T = V(S_T)`` (``bootstrap_truncation``);
- the value net learns standardised targets ``(G - mu) / sd``, with mu and sd
  running over the returns; when they move, its last layer is rescaled so that
  its outputs in return units stay the same (PopArt), and it takes
  ``value_steps`` Adam steps per update;
- the policy is a diagonal Gaussian whose mean and log standard deviation both
  come from the state (heads on a shared trunk 22-220-114-60). The mean passes
  through tanh (``mean_squash``), so it cannot sit past the action bound where
  the clipped action no longer depends on it; log std is a tanh rescale into
  ``[log_std_min, log_std_max]`` (``log_std_bound``), which has a gradient
  everywhere, unlike a clamp.

The environment receives the sampled action clipped to [-1, 1]; the
log-probability is of the unclipped sample.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import torch
from scipy.signal import lfilter
from stable_baselines3.common.running_mean_std import RunningMeanStd
from torch import nn

from planargait.errors import TrainingDiverged
from planargait.learn.config import ReinforceConfig

if TYPE_CHECKING:
    from planargait.learn.vecenv import EnvPool, EpisodeEnd

_ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}
_HALF_LOG_2PI = 0.5 * math.log(2.0 * math.pi)


def mlp(sizes: list[int], activation: str) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(a, b), _ACTIVATIONS[activation]()]
    return nn.Sequential(*layers)


class GaussianPolicy(nn.Module):
    """Diagonal Gaussian policy with state-dependent mean and log std."""

    def __init__(self, obs_dim: int, act_dim: int, config: ReinforceConfig) -> None:
        super().__init__()
        self.trunk = mlp([obs_dim, *config.policy_hidden], config.activation)
        width = config.policy_hidden[-1]
        self.mean = nn.Linear(width, act_dim)
        self.log_std = nn.Linear(width, act_dim)
        self.log_std_min = config.log_std_min
        self.log_std_max = config.log_std_max
        self.log_std_bound = config.log_std_bound
        self.mean_squash = config.mean_squash
        nn.init.zeros_(self.log_std.weight)
        nn.init.constant_(self.log_std.bias, self.raw_log_std(config.log_std_init))
        nn.init.uniform_(self.mean.weight, -1e-3, 1e-3)
        nn.init.zeros_(self.mean.bias)

    def raw_log_std(self, log_std: float) -> float:
        """The head's output that gives ``log_std`` (the inverse of :meth:`bounded_log_std`)."""
        if self.log_std_bound == "clamp":
            return log_std
        return math.atanh(2.0 * (log_std - self.log_std_min) / (self.log_std_max - self.log_std_min) - 1.0)

    def bounded_log_std(self, raw):
        """``raw`` (a tensor or an array) kept in ``[log_std_min, log_std_max]``."""
        if self.log_std_bound == "clamp":
            return raw.clamp(self.log_std_min, self.log_std_max) if isinstance(raw, torch.Tensor) \
                else np.clip(raw, self.log_std_min, self.log_std_max)
        tanh = torch.tanh if isinstance(raw, torch.Tensor) else np.tanh
        return self.log_std_min + 0.5 * (self.log_std_max - self.log_std_min) * (tanh(raw) + 1.0)

    def squashed_mean(self, raw):
        if self.mean_squash == "none":
            return raw
        return torch.tanh(raw) if isinstance(raw, torch.Tensor) else np.tanh(raw)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        hidden = self.trunk(obs)
        return self.squashed_mean(self.mean(hidden)), self.bounded_log_std(self.log_std(hidden))

    def distribution(self, obs: torch.Tensor) -> torch.distributions.Normal:
        mean, log_std = self(obs)
        return torch.distributions.Normal(mean, log_std.exp())

    def log_prob(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Sum over action dimensions of the Gaussian log-density (written out: much
        faster than ``torch.distributions`` on the small batches of one episode)."""
        mean, log_std = self(obs)
        z = (actions - mean) * torch.exp(-log_std)
        return (-0.5 * z * z - log_std - _HALF_LOG_2PI).sum(-1)


class ValueNet(nn.Module):
    def __init__(self, obs_dim: int, config: ReinforceConfig) -> None:
        super().__init__()
        self.body = nn.Sequential(mlp([obs_dim, *config.value_hidden], config.activation),
                                  nn.Linear(config.value_hidden[-1], 1))

    @property
    def output_layer(self) -> nn.Linear:
        return self.body[-1]

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.body(obs).squeeze(-1)


class ReturnScale:
    """Running mean and sd of the returns, for standardised value targets (PopArt's statistics).

    Exponential averages of the first and second moment, each update's returns weighted
    by ``rate`` and debiased while few updates have been seen, so that the scale follows
    the returns as the policy improves. Before the first update: mean 0, sd 1. The sd
    is at least 1 % of the mean's size, so that near-constant returns do not blow up
    the standardised targets.
    """

    MIN_SD_FRACTION = 0.01

    def __init__(self, rate: float) -> None:
        self.rate = rate
        self.moments = np.zeros(2)
        self.weight = 0.0

    @property
    def mean(self) -> float:
        return float(self.moments[0] / self.weight) if self.weight > 0 else 0.0

    @property
    def sd(self) -> float:
        if self.weight == 0:
            return 1.0
        floor = self.MIN_SD_FRACTION * max(abs(self.mean), 1.0)
        return max(math.sqrt(max(self.moments[1] / self.weight - self.mean ** 2, 0.0)), floor)

    def update(self, returns: np.ndarray) -> None:
        batch = np.array([returns.mean(), np.square(returns).mean()])
        self.moments = (1.0 - self.rate) * self.moments + self.rate * batch
        self.weight = (1.0 - self.rate) * self.weight + self.rate

    def state_dict(self) -> dict:
        return {"moments": self.moments.copy(), "weight": float(self.weight)}

    def load_state_dict(self, state: dict) -> None:
        self.moments = np.asarray(state["moments"], dtype=np.float64).copy()
        self.weight = float(state["weight"])


class NumpyActor:
    """The policy's forward pass in NumPy, for acting one step at a time.

    Torch's per-call overhead is larger than the whole forward pass of these small
    MLPs; the weights are copied here after every update (:meth:`sync`). Computed
    in float64; equal to the torch forward pass to float32 precision (tested).
    """

    _NUMPY_ACTIVATIONS = {
        nn.Tanh: np.tanh,
        nn.ReLU: lambda x: np.maximum(x, 0.0),
        nn.ELU: lambda x: np.where(x > 0, x, np.expm1(np.minimum(x, 0.0))),
    }

    def __init__(self, policy: GaussianPolicy) -> None:
        self.policy = policy
        trunk = list(policy.trunk)
        self._linears = [m for m in trunk if isinstance(m, nn.Linear)] + [policy.mean, policy.log_std]
        self._activations = [self._NUMPY_ACTIVATIONS[type(m)] for m in trunk if not isinstance(m, nn.Linear)]
        self._weights = [np.empty(tuple(m.weight.shape[::-1])) for m in self._linears]
        self._biases = [np.empty(tuple(m.bias.shape)) for m in self._linears]
        self.sync()

    def sync(self) -> None:
        for module, weight, bias in zip(self._linears, self._weights, self._biases):
            np.copyto(weight, module.weight.detach().numpy().T)
            np.copyto(bias, module.bias.detach().numpy())

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        hidden = np.asarray(obs, dtype=np.float64)
        for weight, bias, activation in zip(self._weights, self._biases, self._activations):
            hidden = activation(hidden @ weight + bias)
        mean = hidden @ self._weights[-2] + self._biases[-2]
        log_std = hidden @ self._weights[-1] + self._biases[-1]
        return self.policy.squashed_mean(mean), self.policy.bounded_log_std(log_std)


def discounted_returns(rewards: np.ndarray, gamma: float, bootstrap: float = 0.0) -> np.ndarray:
    """``G_t = R_(t+1) + gamma R_(t+2) + ... + gamma^(T-t) bootstrap`` for one episode
    (rewards[t] = R_(t+1); ``bootstrap`` = V(S_T) after a time-out, 0 after a fall)."""
    rewards = np.asarray(rewards, dtype=np.float64)
    if rewards.size == 0:
        return rewards.copy()
    backwards, _ = lfilter([1.0], [1.0, -gamma], rewards[::-1], zi=[gamma * bootstrap])
    return backwards[::-1].copy()


def _finite(module: nn.Module) -> bool:
    return all(torch.isfinite(p).all() for p in module.parameters())


def _require_finite(what: str, tensor: torch.Tensor) -> None:
    if not torch.isfinite(tensor).all():
        raise TrainingDiverged(f"non-finite {what}")


def reinforce_losses(
    log_probs: torch.Tensor,
    values: torch.Tensor,
    advantages: torch.Tensor,
    returns: torch.Tensor,
    lengths: list[int],
    reduction: str = "sum",
) -> tuple[torch.Tensor, torch.Tensor]:
    """Policy loss ``-sum_t log pi (G_t - V)`` and value loss ``sum_t (V - G_t)^2``.

    Per episode (sum over its steps, or mean with ``reduction="mean"``), then
    averaged over the episodes of the batch. ``advantages`` must not carry a
    gradient into the value network (pass ``returns - values.detach()``).
    """
    return _per_episode(-log_probs * advantages, lengths, reduction), \
        _per_episode((values - returns) ** 2, lengths, reduction)


def _per_episode(per_step: torch.Tensor, lengths: list[int], reduction: str) -> torch.Tensor:
    if len(lengths) == 1:
        total = per_step.sum()
        return total if reduction == "sum" else total / lengths[0]
    index = torch.repeat_interleave(torch.arange(len(lengths)), torch.as_tensor(lengths))
    sums = torch.zeros(len(lengths), dtype=per_step.dtype).index_add_(0, index, per_step)
    if reduction == "mean":
        sums = sums / torch.as_tensor(lengths, dtype=per_step.dtype)
    return sums.mean()


@dataclass
class Episode:
    """One collected episode: observations (as seen by the policy), sampled actions, rewards.

    ``final_obs`` is the observation after the last step (as seen by the policy) of an
    episode that ended by a time-out, for the bootstrap ``G_T = V(S_T)``; None after a fall.
    """

    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terms: dict[str, float] = field(default_factory=dict)
    terminated: bool = False
    raw_obs: np.ndarray | None = None
    final_obs: np.ndarray | None = None

    @property
    def length(self) -> int:
        return int(self.rewards.shape[0])


class Reinforce:
    """Networks, optimisers, observation normaliser and action-noise generator of one learner."""

    def __init__(self, obs_dim: int, act_dim: int, config: ReinforceConfig, seed: int) -> None:
        self.config = config
        self.obs_dim, self.act_dim = obs_dim, act_dim
        torch.manual_seed(seed)
        self.policy = GaussianPolicy(obs_dim, act_dim, config)
        self.value = ValueNet(obs_dim, config)
        self.policy_optimizer = torch.optim.RMSprop(self.policy.parameters(), lr=config.policy_lr, foreach=True)
        self.value_optimizer = torch.optim.Adam(self.value.parameters(), lr=config.value_lr, fused=True)
        self.noise = np.random.default_rng(seed)
        self.obs_rms = RunningMeanStd(shape=(obs_dim,)) if config.normalize_obs else None
        self.return_scale = ReturnScale(config.value_norm_rate) if config.value_norm else None
        self._actor = NumpyActor(self.policy)

    # -- acting ---------------------------------------------------------------

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_rms is None:
            return np.asarray(obs, dtype=np.float32)
        return ((obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + 1e-8)).clip(-10, 10).astype(np.float32)

    def sample(self, obs_norm: np.ndarray) -> np.ndarray:
        """Sampled actions ``(N, act_dim)`` for ``(N, obs_dim)`` observations (float32)."""
        mean, log_std = self._actor(obs_norm)
        return (mean + np.exp(log_std) * self.noise.standard_normal(mean.shape)).astype(np.float32)

    def mean_action(self, obs_norm: np.ndarray) -> np.ndarray:
        return self._actor(obs_norm)[0].astype(np.float32)

    # -- the baseline in return units -----------------------------------------

    def _scale(self) -> tuple[float, float]:
        return (0.0, 1.0) if self.return_scale is None else (self.return_scale.mean, self.return_scale.sd)

    def state_values(self, obs_norm: np.ndarray) -> np.ndarray:
        """V(s) in return units for ``(N, obs_dim)`` observations as seen by the policy."""
        mean, sd = self._scale()
        with torch.no_grad():
            return mean + sd * self.value(torch.as_tensor(obs_norm, dtype=torch.float32)).double().numpy()

    def _rescale_returns(self, returns: np.ndarray) -> None:
        """Move the running mean and sd to the new returns, keeping V(s) in return units as it was
        (except at the first update: the untrained net's outputs are not worth keeping)."""
        first = self.return_scale.weight == 0
        old_mean, old_sd = self._scale()
        self.return_scale.update(returns)
        if first:
            return
        new_mean, new_sd = self._scale()
        layer = self.value.output_layer
        with torch.no_grad():
            layer.weight.mul_(old_sd / new_sd)
            layer.bias.mul_(old_sd).add_(old_mean - new_mean).div_(new_sd)

    # -- learning -------------------------------------------------------------

    def episode_returns(self, episodes: list[Episode]) -> np.ndarray:
        """G_t of every step of the batch, bootstrapped at time-outs when configured."""
        bootstraps = np.zeros(len(episodes))
        timed_out = [i for i, e in enumerate(episodes) if e.final_obs is not None and not e.terminated]
        if self.config.bootstrap_truncation and timed_out:
            bootstraps[timed_out] = self.state_values(np.stack([episodes[i].final_obs for i in timed_out]))
        return np.concatenate([discounted_returns(e.rewards, self.config.gamma, b)
                               for e, b in zip(episodes, bootstraps)])

    def update(self, episodes: list[Episode]) -> dict[str, float]:
        """One gradient step of the policy and ``value_steps`` of the value net on a batch of whole episodes."""
        config = self.config
        obs = torch.as_tensor(np.concatenate([e.obs for e in episodes]), dtype=torch.float32)
        actions = torch.as_tensor(np.concatenate([e.actions for e in episodes]), dtype=torch.float32)
        returns_np = self.episode_returns(episodes)
        returns = torch.as_tensor(returns_np, dtype=torch.float32)
        lengths = [e.length for e in episodes]
        # Nothing non-finite may reach the parameters: check before each step.
        _require_finite("observations", obs)
        _require_finite("returns", returns)
        if self.return_scale is not None:
            self._rescale_returns(returns_np)
        scale_mean, scale_sd = self._scale()
        targets = (returns - scale_mean) / scale_sd
        scaled_values = self.value(obs)
        advantages = returns - (scale_mean + scale_sd * scaled_values.detach())
        if config.normalize_advantages and advantages.numel() > 1:
            if config.advantage_centering:
                advantages = advantages - advantages.mean()
            advantages = advantages / (advantages.std() + 1e-8)
        log_probs = self.policy.log_prob(obs, actions)
        policy_loss, value_loss = reinforce_losses(log_probs, scaled_values, advantages, targets, lengths,
                                                   config.loss_reduction)
        _require_finite("policy loss", policy_loss)
        _require_finite("value loss", value_loss)
        self.policy_optimizer.zero_grad()
        self.value_optimizer.zero_grad()
        # The networks share no parameters: one backward pass gives each its own gradient.
        (policy_loss + value_loss).backward()
        self._clip_and_check(self.policy, "policy")
        self._clip_and_check(self.value, "value")
        self.policy_optimizer.step()
        self.value_optimizer.step()
        for _ in range(config.value_steps - 1):
            loss = _per_episode((self.value(obs) - targets) ** 2, lengths, config.loss_reduction)
            _require_finite("value loss", loss)
            self.value_optimizer.zero_grad()
            loss.backward()
            if config.max_grad_norm > 0:
                torch.nn.utils.clip_grad_norm_(self.value.parameters(), config.max_grad_norm)
            self.value_optimizer.step()
        # The extra value steps are checked once, on the parameters they leave (the first step of
        # each net checked its gradient before it moved anything).
        if config.value_steps > 1 and not _finite(self.value):
            raise TrainingDiverged("non-finite value parameters after its extra steps")
        self._actor.sync()
        if self.obs_rms is not None:
            self.obs_rms.update(np.concatenate([e.raw_obs for e in episodes]))
        # In return units, whatever the target scale: comparable across settings.
        return {"policy_loss": policy_loss.item(), "value_loss": value_loss.item() * scale_sd ** 2}

    def _clip_and_check(self, module: nn.Module, name: str) -> None:
        grads = [p.grad for p in module.parameters() if p.grad is not None]
        norm = torch.nn.utils.get_total_norm(grads)
        if not torch.isfinite(norm):
            raise TrainingDiverged(f"non-finite {name} gradient")
        if self.config.max_grad_norm > 0:
            torch.nn.utils.clip_grads_with_norm_(module.parameters(), self.config.max_grad_norm, norm)

    def parameters_finite(self) -> bool:
        return _finite(self.policy) and _finite(self.value)

    # -- state ------------------------------------------------------------------

    def state_dict(self) -> dict:
        return {
            "policy": self.policy.state_dict(),
            "value": self.value.state_dict(),
            "policy_optimizer": self.policy_optimizer.state_dict(),
            "value_optimizer": self.value_optimizer.state_dict(),
            "noise": self.noise.bit_generator.state,
            "obs_rms": None if self.obs_rms is None else _rms_state(self.obs_rms),
            "return_scale": None if self.return_scale is None else self.return_scale.state_dict(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.policy.load_state_dict(state["policy"])
        self.value.load_state_dict(state["value"])
        self.policy_optimizer.load_state_dict(state["policy_optimizer"])
        self.value_optimizer.load_state_dict(state["value_optimizer"])
        # Checkpoints of planargait < 0.3 stored neither (the per-tensor loop, 2-3x slower here).
        for group in self.policy_optimizer.param_groups:
            group["foreach"] = True
        for group in self.value_optimizer.param_groups:
            group["foreach"], group["fused"] = False, True
        self.noise.bit_generator.state = state["noise"]
        self._actor.sync()
        if self.obs_rms is not None and state.get("obs_rms") is not None:
            self.obs_rms.mean, self.obs_rms.var, self.obs_rms.count = (
                state["obs_rms"]["mean"], state["obs_rms"]["var"], state["obs_rms"]["count"])
        if self.return_scale is not None and state.get("return_scale") is not None:
            self.return_scale.load_state_dict(state["return_scale"])


def _rms_state(rms: RunningMeanStd) -> dict:
    return {"mean": rms.mean.copy(), "var": rms.var.copy(), "count": float(rms.count)}


# -- the learner on the walker -----------------------------------------------------------


def collect_episodes(envs: list, learner: Reinforce, seeds: list[int]) -> list[Episode]:
    """Run one episode in each env side by side, batching the policy over the active ones."""
    from planargait.sim.rewards import TERM_NAMES

    raw = [env.reset(seed=seed)[0] for env, seed in zip(envs, seeds)]
    buffers = [{"raw": [], "obs": [], "act": [], "rew": [], "terms": dict.fromkeys(TERM_NAMES, 0.0)} for _ in envs]
    active = list(range(len(envs)))
    finished: dict[int, bool] = {}
    final: dict[int, np.ndarray] = {}
    while active:
        obs_raw = np.stack([raw[i] for i in active])
        obs_norm = learner.normalize(obs_raw)
        actions = learner.sample(obs_norm)
        still = []
        for row, i in enumerate(active):
            next_obs, reward, terminated, truncated, info = envs[i].step(np.clip(actions[row], -1.0, 1.0))
            buffer = buffers[i]
            buffer["raw"].append(obs_raw[row])
            buffer["obs"].append(obs_norm[row])
            buffer["act"].append(actions[row])
            buffer["rew"].append(float(reward))
            for term in TERM_NAMES:
                buffer["terms"][term] += float(info.get(f"reward_{term}", 0.0))
            raw[i] = next_obs
            if terminated or truncated:
                finished[i] = bool(terminated)
                if not terminated:
                    final[i] = learner.normalize(next_obs[None])[0]
            else:
                still.append(i)
        active = still
    return [
        Episode(obs=np.array(b["obs"], np.float32), actions=np.array(b["act"], np.float32),
                rewards=np.array(b["rew"]), terms=b["terms"], terminated=finished[i],
                raw_obs=np.array(b["raw"]), final_obs=final.get(i))
        for i, b in enumerate(buffers)
    ]


def collect_episodes_pool(pool: EnvPool, learner: Reinforce, seeds: Sequence[int]) -> list[Episode]:
    """REINFORCE's ``collect_episodes`` on a pool: one episode in each of the first ``len(seeds)`` envs.

    The same episodes as :func:`collect_episodes` with the
    same seeds and learner state (the policy samples the active envs in the same
    order, in this process); the envs step in the pool's lanes, and the reward
    terms are summed there.
    """
    from planargait.learn.vecenv import SUM_PREFIX
    from planargait.sim.rewards import TERM_NAMES

    n = len(seeds)
    if n > pool.n_envs:
        raise ValueError(f"{n} episodes at once, the pool has {pool.n_envs} envs")
    pool.set_auto_reset(False)
    pool.reset([*seeds, *([None] * (pool.n_envs - n))])
    act_dim = int(np.prod(pool.action_space.shape))
    active = np.zeros(pool.n_envs, dtype=bool)
    active[:n] = True
    actions = np.zeros((pool.n_envs, act_dim), dtype=np.float32)
    raw: list[list[np.ndarray]] = [[] for _ in range(n)]
    normed: list[list[np.ndarray]] = [[] for _ in range(n)]
    taken: list[list[np.ndarray]] = [[] for _ in range(n)]
    rewards: list[list[float]] = [[] for _ in range(n)]
    ends: dict[int, EpisodeEnd] = {}
    while active.any():
        rows = np.flatnonzero(active)
        obs_raw = pool.obs[rows].copy()
        obs_norm = learner.normalize(obs_raw)
        sampled = learner.sample(obs_norm)
        actions[rows] = np.clip(sampled, -1.0, 1.0)
        for end in pool.step(actions, active=active):
            ends[end.env] = end
            active[end.env] = False
        step_rewards = pool.rewards[rows]
        for row, i in enumerate(rows):
            raw[i].append(obs_raw[row])
            normed[i].append(obs_norm[row])
            taken[i].append(sampled[row])
            rewards[i].append(float(step_rewards[row]))
    return [
        Episode(obs=np.array(normed[i], np.float32), actions=np.array(taken[i], np.float32),
                rewards=np.array(rewards[i]),
                terms={t: float(ends[i].info.get(f"{SUM_PREFIX}{t}", 0.0)) for t in TERM_NAMES},
                terminated=ends[i].terminated, raw_obs=np.array(raw[i]),
                final_obs=None if ends[i].terminated else learner.normalize(ends[i].terminal_obs[None])[0])
        for i in range(n)
    ]


class ReinforceLearner:
    """The paper's REINFORCE on the walker (a :class:`~planargait.learn.learner.Learner`): batches of
    ``config.envs`` episodes collected side by side, one update per batch, budget in episodes."""

    unit = "episodes"

    def __init__(self, config, obs_dim: int, act_dim: int) -> None:
        self.config, self.obs_dim, self.act_dim = config, obs_dim, act_dim
        self.algorithm = Reinforce(obs_dim, act_dim, config.reinforce, config.seed)
        self.counters = {"env_steps": 0, "episodes": 0, "updates": 0}

    def learn(self, session) -> None:
        from planargait.learn.environments import episode_seed, make_training_env

        config, counters = self.config, self.counters
        if config.vec_env == "shared":
            from planargait.learn.environments import TrainingEnvFactory
            from planargait.learn.vecenv import EnvPool

            pool = EnvPool([TrainingEnvFactory(config) for _ in range(config.envs)], n_workers=config.vec_workers,
                           main_envs=config.vec_main_envs or None, torch_threads=config.torch_threads)
            closers = [pool]

            def collect(seeds: list[int]) -> list[Episode]:
                return collect_episodes_pool(pool, self.algorithm, seeds)
        else:
            envs = [make_training_env(config) for _ in range(config.envs)]
            closers = envs

            def collect(seeds: list[int]) -> list[Episode]:
                return collect_episodes(envs[:len(seeds)], self.algorithm, seeds)
        try:
            while not self.finished() and not session.stop.requested:
                batch = min(config.envs, config.episodes - counters["episodes"])
                seeds = [episode_seed(config.seed, counters["episodes"] + k) for k in range(batch)]
                episodes = collect(seeds)
                try:
                    losses = self.algorithm.update(episodes)
                except TrainingDiverged as error:
                    raise self._diverged(session, str(error)) from None
                counters["episodes"] += batch
                counters["updates"] += 1
                counters["env_steps"] += sum(e.length for e in episodes)
                session.record(_row(counters, episodes, losses), advance=batch)
                if session.checkpoint_due(counters["env_steps"]):
                    session.save_checkpoint(self.state_dict(), counters["env_steps"])
        finally:
            for closer in closers:
                closer.close()

    def finished(self) -> bool:
        cap = self.config.reinforce.max_env_steps
        return self.counters["episodes"] >= self.config.episodes or (
            cap is not None and self.counters["env_steps"] >= cap)

    def _diverged(self, session, what: str) -> TrainingDiverged:
        """Write a final checkpoint if the learner is still valid, and say where to resume from."""
        if self.algorithm.parameters_finite():
            session.save_checkpoint(self.state_dict(), self.counters["env_steps"])
        run = session.run
        last = run.checkpoints()[-1] if run.checkpoints() else None
        where = f"the last valid checkpoint is {last}" if last else "no checkpoint was written yet"
        return TrainingDiverged(
            f"training stopped: {what} at update {self.counters['updates'] + 1} (after {self.counters['episodes']} "
            f"episodes); {where}; lower the learning rates (e.g. --set reinforce.policy_lr=...) and resume with "
            f"--resume {run.path}"
        )

    def state_dict(self) -> dict:
        return {"algo": "reinforce", "obs_dim": self.obs_dim, "act_dim": self.act_dim,
                "counters": dict(self.counters), "learner": self.algorithm.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.algorithm.load_state_dict(state["learner"])
        self.counters = {key: int(value) for key, value in state["counters"].items()}

    def policy_payload(self) -> dict:
        from planargait.learn import artifacts

        obs_rms = None if self.algorithm.obs_rms is None else self.algorithm.state_dict()["obs_rms"]
        return artifacts.policy_payload("reinforce", self.obs_dim, self.act_dim, self.config.to_dict(),
                                        self.algorithm.policy.state_dict(), obs_rms)

    def close(self) -> None:
        pass


def _row(counters: dict[str, int], episodes: list[Episode], losses: dict[str, float]) -> dict:
    from planargait.sim.rewards import TERM_NAMES

    row: dict = dict(counters)
    row["return"] = float(np.mean([e.rewards.sum() for e in episodes]))
    row["episode_length"] = float(np.mean([e.length for e in episodes]))
    row.update(losses)
    for term in TERM_NAMES:
        row[f"reward_{term}"] = float(np.mean([e.terms[term] for e in episodes]))
    return row
