"""The paper's learner: REINFORCE with a state-value baseline (SPEC 1.4).

Per episode, with Monte-Carlo returns ``G_t = sum_k gamma^(k-1) R_(t+k)``:

- policy loss ``-sum_t log pi(A_t | S_t) (G_t - V(S_t))`` (the baseline is
  detached), RMSprop;
- value loss ``sum_t (V(S_t) - G_t)^2``, Adam;
- both networks updated after every episode, or after a batch of ``envs``
  episodes collected side by side (their losses averaged).

The policy is a diagonal Gaussian whose mean and log standard deviation both
come from the state (heads on a shared trunk 22-220-114-60); the log std is
clamped to ``[log_std_min, log_std_max]``. The environment receives the sampled
action clipped to [-1, 1]; the log-probability is of the unclipped sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import torch
from stable_baselines3.common.running_mean_std import RunningMeanStd
from torch import nn

from planargait.errors import TrainingDiverged
from planargait.learn.config import ReinforceConfig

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
        nn.init.zeros_(self.log_std.weight)
        nn.init.constant_(self.log_std.bias, config.log_std_init)
        nn.init.uniform_(self.mean.weight, -1e-3, 1e-3)
        nn.init.zeros_(self.mean.bias)
        self.log_std_min = config.log_std_min
        self.log_std_max = config.log_std_max

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        hidden = self.trunk(obs)
        log_std = self.log_std(hidden).clamp(self.log_std_min, self.log_std_max)
        return self.mean(hidden), log_std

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

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.body(obs).squeeze(-1)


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
        self.sync()

    def sync(self) -> None:
        layers = []
        for module in self.policy.trunk:
            if isinstance(module, nn.Linear):
                layers.append([module.weight.detach().double().numpy().T.copy(), module.bias.detach().double().numpy().copy(), None])
            else:
                layers[-1][2] = self._NUMPY_ACTIVATIONS[type(module)]
        self.layers = layers
        self.mean = (self.policy.mean.weight.detach().double().numpy().T.copy(), self.policy.mean.bias.detach().double().numpy().copy())
        self.log_std = (self.policy.log_std.weight.detach().double().numpy().T.copy(), self.policy.log_std.bias.detach().double().numpy().copy())

    def __call__(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        hidden = np.asarray(obs, dtype=np.float64)
        for weight, bias, activation in self.layers:
            hidden = activation(hidden @ weight + bias)
        mean = hidden @ self.mean[0] + self.mean[1]
        log_std = np.clip(hidden @ self.log_std[0] + self.log_std[1], self.policy.log_std_min, self.policy.log_std_max)
        return mean, log_std


def discounted_returns(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """``G_t = R_(t+1) + gamma R_(t+2) + ...`` for one episode (rewards[t] = R_(t+1))."""
    returns = np.zeros(len(rewards), dtype=np.float64)
    running = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + gamma * running
        returns[t] = running
    return returns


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

    def per_episode(per_step: torch.Tensor) -> torch.Tensor:
        chunks = torch.split(per_step, lengths)
        reduce = torch.sum if reduction == "sum" else torch.mean
        return torch.stack([reduce(chunk) for chunk in chunks]).mean()

    return per_episode(-log_probs * advantages), per_episode((values - returns) ** 2)


@dataclass
class Episode:
    """One collected episode: observations (as seen by the policy), sampled actions, rewards."""

    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terms: dict[str, float] = field(default_factory=dict)
    terminated: bool = False
    raw_obs: np.ndarray | None = None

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
        self.policy_optimizer = torch.optim.RMSprop(self.policy.parameters(), lr=config.policy_lr)
        self.value_optimizer = torch.optim.Adam(self.value.parameters(), lr=config.value_lr)
        self.noise = np.random.default_rng(seed)
        self.obs_rms = RunningMeanStd(shape=(obs_dim,)) if config.normalize_obs else None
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

    # -- learning -------------------------------------------------------------

    def update(self, episodes: list[Episode]) -> dict[str, float]:
        """One gradient step of each network on a batch of whole episodes."""
        obs = torch.as_tensor(np.concatenate([e.obs for e in episodes]), dtype=torch.float32)
        actions = torch.as_tensor(np.concatenate([e.actions for e in episodes]), dtype=torch.float32)
        returns = torch.as_tensor(
            np.concatenate([discounted_returns(e.rewards, self.config.gamma) for e in episodes]), dtype=torch.float32
        )
        lengths = [e.length for e in episodes]
        values = self.value(obs)
        advantages = returns - values.detach()
        if self.config.normalize_advantages and advantages.numel() > 1:
            advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
        log_probs = self.policy.log_prob(obs, actions)
        policy_loss, value_loss = reinforce_losses(
            log_probs, values, advantages, returns, lengths, self.config.loss_reduction
        )
        # Nothing non-finite may reach the parameters: check before each step.
        _require_finite("observations", obs)
        _require_finite("returns", returns)
        _require_finite("policy loss", policy_loss)
        _require_finite("value loss", value_loss)
        self._step(self.policy_optimizer, policy_loss, self.policy, "policy")
        self._step(self.value_optimizer, value_loss, self.value, "value")
        self._actor.sync()
        if self.obs_rms is not None:
            self.obs_rms.update(np.concatenate([e.raw_obs for e in episodes]))
        return {"policy_loss": policy_loss.item(), "value_loss": value_loss.item()}

    def _step(self, optimizer: torch.optim.Optimizer, loss: torch.Tensor, module: nn.Module, name: str) -> None:
        optimizer.zero_grad()
        loss.backward()
        for parameter in module.parameters():
            if parameter.grad is not None:
                _require_finite(f"{name} gradient", parameter.grad)
        if self.config.max_grad_norm > 0:
            nn.utils.clip_grad_norm_(module.parameters(), self.config.max_grad_norm)
        optimizer.step()

    def parameters_finite(self) -> bool:
        return all(torch.isfinite(p).all() for net in (self.policy, self.value) for p in net.parameters())

    # -- state ------------------------------------------------------------------

    def state_dict(self) -> dict:
        return {
            "policy": self.policy.state_dict(),
            "value": self.value.state_dict(),
            "policy_optimizer": self.policy_optimizer.state_dict(),
            "value_optimizer": self.value_optimizer.state_dict(),
            "noise": self.noise.bit_generator.state,
            "obs_rms": None if self.obs_rms is None else _rms_state(self.obs_rms),
        }

    def load_state_dict(self, state: dict) -> None:
        self.policy.load_state_dict(state["policy"])
        self.value.load_state_dict(state["value"])
        self.policy_optimizer.load_state_dict(state["policy_optimizer"])
        self.value_optimizer.load_state_dict(state["value_optimizer"])
        self.noise.bit_generator.state = state["noise"]
        self._actor.sync()
        if self.obs_rms is not None and state.get("obs_rms") is not None:
            self.obs_rms.mean, self.obs_rms.var, self.obs_rms.count = (
                state["obs_rms"]["mean"], state["obs_rms"]["var"], state["obs_rms"]["count"])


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
            else:
                still.append(i)
        active = still
    return [
        Episode(obs=np.array(b["obs"], np.float32), actions=np.array(b["act"], np.float32),
                rewards=np.array(b["rew"]), terms=b["terms"], terminated=finished[i],
                raw_obs=np.array(b["raw"]))
        for i, b in enumerate(buffers)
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
        envs = [make_training_env(config) for _ in range(config.envs)]
        try:
            while counters["episodes"] < config.episodes and not session.stop.requested:
                batch = min(config.envs, config.episodes - counters["episodes"])
                seeds = [episode_seed(config.seed, counters["episodes"] + k) for k in range(batch)]
                episodes = collect_episodes(envs[:batch], self.algorithm, seeds)
                try:
                    losses = self.algorithm.update(episodes)
                except TrainingDiverged as error:
                    raise self._diverged(session, str(error)) from None
                counters["episodes"] += batch
                counters["updates"] += 1
                counters["env_steps"] += sum(e.length for e in episodes)
                session.record(_row(counters, episodes, losses), advance=batch)
                if session.checkpoint_due():
                    session.save_checkpoint(self.state_dict(), counters["env_steps"])
        finally:
            for env in envs:
                env.close()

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
