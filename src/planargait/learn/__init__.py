"""Learning: the paper's REINFORCE with baseline, and PPO/SAC from Stable-Baselines3.

- :class:`TrainConfig` (and the per-learner configs): every setting, documented.
- :func:`train`: start or resume a run folder (SPEC 4).
- :func:`load_policy`: a trained policy from any learner, ``act(obs)``.
"""

from planargait.learn.config import PPOConfig, ReinforceConfig, SACConfig, TrainConfig
from planargait.learn.learner import Learner, TrainResult
from planargait.learn.policy import LoadedPolicy, load_policy
from planargait.learn.trainer import train

__all__ = ["Learner", "LoadedPolicy", "PPOConfig", "ReinforceConfig", "SACConfig", "TrainConfig", "TrainResult",
           "load_policy", "train"]
