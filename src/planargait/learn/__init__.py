"""Learning: the paper's REINFORCE with baseline, and PPO/SAC from Stable-Baselines3.

- :class:`TrainConfig` (and the per-learner configs): every setting, documented.
- :func:`train`: start or resume a run folder (SPEC 4).
- :func:`load_policy`: a trained policy from any learner, ``act(obs)``.

The names load on first use, so that reading a config (``planargait.learn.config``, as every
command does) does not import torch.
"""

from importlib import import_module

_HOMES = {
    "PPOConfig": "config", "ReinforceConfig": "config", "SACConfig": "config", "TrainConfig": "config",
    "Learner": "learner", "TrainResult": "learner", "LoadedPolicy": "policy", "load_policy": "policy",
    "train": "trainer",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    if name not in _HOMES:
        raise AttributeError(f"module 'planargait.learn' has no attribute {name!r}")
    value = getattr(import_module(f"planargait.learn.{_HOMES[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_HOMES])
