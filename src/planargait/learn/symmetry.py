"""Left-right mirror symmetry of the walker's policy (PPO option ``ppo.mirror_policy``).

The planar walker's two legs are identical, so swapping them maps a state to a
state: :func:`mirror_obs` swaps the leg blocks of the observation (and negates
its lateral numbers, zero in the plane), :func:`mirror_action` swaps the legs'
torques. A mirror-equivariant policy, ``pi(mirror_obs(s)) = mirror_action(pi(s))``,
cannot prefer one leg, and a gait it settles into is its own mirror image half a
cycle later; reward terms alone (step_rhythm) left PPO walkers limping on one leg.

The actor is one leg network ``g`` applied twice: left torques ``g(s)``, right
torques ``g(mirror_obs(s))`` (Abdolhosseini et al. 2019, "On Learning Symmetric
Locomotion", network architecture approach). The critic is a plain MLP. With
observation normalisation the running statistics are made mirror-symmetric too
(:class:`MirrorRunningMeanStd`), so that the mirror commutes with normalising.
"""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.running_mean_std import RunningMeanStd
from torch import nn

from planargait.sim.walker import CLOCK_OBS_SIZE, OBS_SIZE

# Observation layout of planargait.sim.walker (22 numbers): 0-7 torso, 8-13 left
# hip/knee/ankle (position, speed), 14-19 the same for the right leg, 20-21 contact;
# with a gait clock, 22-23 sin and cos of the left leg's phase.
OBS_MIRROR_INDEX = np.array([0, 1, 2, 3, 4, 5, 6, 7, *range(14, 20), *range(8, 14), 21, 20])
OBS_MIRROR_SIGN = np.ones(OBS_SIZE, dtype=np.float32)
OBS_MIRROR_SIGN[[1, 4, 6]] = -1.0  # sin(angle to target), lateral velocity, roll
# The right leg runs half a cycle behind the left, so the swapped legs' clock is the
# phase plus one half: sin and cos change sign.
CLOCK_OBS_MIRROR_INDEX = np.concatenate([OBS_MIRROR_INDEX, [OBS_SIZE, OBS_SIZE + 1]])
CLOCK_OBS_MIRROR_SIGN = np.concatenate([OBS_MIRROR_SIGN, np.float32([-1.0, -1.0])])
ACTION_MIRROR_INDEX = np.array([3, 4, 5, 0, 1, 2])


def obs_mirror_layout(n_obs: int) -> tuple[np.ndarray, np.ndarray]:
    """Index and sign of the mirrored observation of ``n_obs`` numbers (22, or 24 with a gait clock)."""
    if n_obs == OBS_SIZE:
        return OBS_MIRROR_INDEX, OBS_MIRROR_SIGN
    if n_obs == CLOCK_OBS_SIZE:
        return CLOCK_OBS_MIRROR_INDEX, CLOCK_OBS_MIRROR_SIGN
    raise ValueError(f"the mirror knows observations of {OBS_SIZE} or {CLOCK_OBS_SIZE} numbers, got {n_obs}")


def mirror_obs(obs):
    """The observation of the mirrored robot (legs swapped), numpy or torch, any leading shape."""
    index, sign = obs_mirror_layout(obs.shape[-1])
    if isinstance(obs, torch.Tensor):
        sign = torch.as_tensor(sign, dtype=obs.dtype, device=obs.device)
        return obs[..., torch.as_tensor(index, device=obs.device)] * sign
    return np.asarray(obs)[..., index] * sign


def mirror_action(action):
    """Actions with the legs swapped."""
    if isinstance(action, torch.Tensor):
        return action[..., torch.as_tensor(ACTION_MIRROR_INDEX, device=action.device)]
    return np.asarray(action)[..., ACTION_MIRROR_INDEX]


def _mlp(sizes: list[int], activation: type[nn.Module]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2:
            layers.append(activation())
    return nn.Sequential(*layers)


class MirrorExtractor(nn.Module):
    """SB3 ``mlp_extractor``: the actor's latent is already the 6 mean torques."""

    def __init__(self, feature_dim: int, net_arch, activation_fn: type[nn.Module]) -> None:
        super().__init__()
        hidden = list(net_arch["pi"] if isinstance(net_arch, dict) else net_arch)
        value_hidden = list(net_arch["vf"] if isinstance(net_arch, dict) else net_arch)
        self.leg = _mlp([feature_dim, *hidden, 3], activation_fn)
        self.value = nn.Sequential(_mlp([feature_dim, *value_hidden], activation_fn), activation_fn())
        self.latent_dim_pi = 6
        self.latent_dim_vf = value_hidden[-1]

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        return torch.cat([self.leg(features), self.leg(mirror_obs(features))], dim=-1)

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        return self.value(features)


class MirrorActorCriticPolicy(ActorCriticPolicy):
    """ActorCriticPolicy whose mean action is mirror-equivariant (Gaussian noise, no gSDE)."""

    def _build_mlp_extractor(self) -> None:
        self.mlp_extractor = MirrorExtractor(self.features_dim, self.net_arch, self.activation_fn)

    def _build(self, lr_schedule) -> None:
        super()._build(lr_schedule)
        if self.use_sde:
            raise ValueError("the mirror policy needs ppo.use_sde = false (its noise is per action)")
        # The mean is the leg network's output itself; a 6x6 layer would mix the legs.
        self.action_net = nn.Identity()
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)


class MirrorRunningMeanStd(RunningMeanStd):
    """Running observation statistics kept equal for the two legs (and zero-mean laterally)."""

    def update(self, arr: np.ndarray) -> None:
        super().update(arr)
        self.mean = 0.5 * (self.mean + mirror_obs(self.mean))
        self.var = 0.5 * (self.var + self.var[obs_mirror_layout(self.var.shape[-1])[0]])
