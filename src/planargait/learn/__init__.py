"""Learning: the paper's REINFORCE with baseline, and PPO/SAC from Stable-Baselines3.

- :class:`TrainConfig` (and the per-learner configs): every setting, documented.
- :func:`train`: start or resume a run folder (SPEC 4).
- :func:`load_policy`: a trained policy from any learner, ``act(obs)``.

The names load on first use, so that reading a config (``planargait.learn.config``, as every
command does) does not import torch.
"""

from planargait.lazy import lazy_exports

_HOMES = {
    "PPOConfig": "config", "ReinforceConfig": "config", "SACConfig": "config", "TrainConfig": "config",
    "Learner": "learner", "TrainResult": "learner", "LoadedPolicy": "policy", "load_policy": "policy",
    "train": "trainer",
}

__all__ = sorted(_HOMES)


__getattr__, __dir__ = lazy_exports(__name__, globals(), _HOMES)
