"""The simulated walker: a Gymnasium environment on PyBullet (SPEC 1.1-1.3, 2, 4).

``planargait/Walker2D-v0`` is :class:`planargait.sim.walker.WalkerEnv` with a
1000-step time limit. Importing this package does not import PyBullet: the
environment, the recorder and the reward tables load on first use.

    >>> import gymnasium as gym, planargait
    >>> env = gym.make("planargait/Walker2D-v0", reward="comparative")
"""

from __future__ import annotations

ENV_ID = "planargait/Walker2D-v0"
ENTRY_POINT = "planargait.sim.walker:WalkerEnv"
MAX_EPISODE_STEPS = 1000

__all__ = [
    "ENV_ID",
    "PRESETS",
    "TERM_NAMES",
    "TrajectoryRecorder",
    "WalkerEnv",
    "make_env",
    "pose_qpos",
    "register_envs",
]

_LAZY = {
    "WalkerEnv": ("planargait.sim.walker", "WalkerEnv"),
    "TrajectoryRecorder": ("planargait.sim.recorder", "TrajectoryRecorder"),
    "PRESETS": ("planargait.sim.rewards", "PRESETS"),
    "TERM_NAMES": ("planargait.sim.rewards", "TERM_NAMES"),
    "pose_qpos": ("planargait.sim.robot", "pose_qpos"),
}


def register_envs() -> None:
    """Register ``planargait/Walker2D-v0`` with Gymnasium (idempotent, imports no simulator)."""
    import gymnasium

    if ENV_ID in gymnasium.envs.registry:
        return
    gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT, max_episode_steps=MAX_EPISODE_STEPS)


def make_env(**kwargs):
    """``gymnasium.make(ENV_ID, **kwargs)`` after :func:`register_envs`."""
    import gymnasium

    register_envs()
    return gymnasium.make(ENV_ID, **kwargs)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        module, attribute = _LAZY[name]
        return getattr(importlib.import_module(module), attribute)
    raise AttributeError(f"module 'planargait.sim' has no attribute {name!r}")
