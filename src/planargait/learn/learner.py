"""What the runner (:mod:`planargait.learn.trainer`) asks of a learning algorithm.

Kept apart as in rsl_rl: the runner owns the run folder, the session (metrics,
TensorBoard, checkpoint timing, stop signals) and the files; a learner owns its
networks, optimisers, environments and counters, and says what its checkpoints
and its policy file hold (data only, :mod:`planargait.learn.artifacts`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from planargait.learn.runs import RunDir
    from planargait.learn.session import TrainingSession


class Learner(Protocol):
    """A learning algorithm on the walker: REINFORCE (:class:`~planargait.learn.reinforce.ReinforceLearner`)
    or Stable-Baselines3 PPO/SAC (:class:`~planargait.learn.sb3.SB3Learner`)."""

    #: ``episodes`` (REINFORCE's budget) or ``steps`` (PPO/SAC's).
    unit: str
    #: ``env_steps``, ``episodes`` and ``updates`` so far.
    counters: dict[str, int]

    def learn(self, session: TrainingSession) -> None:
        """Train until the config's budget or a stop request, recording rows and periodic checkpoints
        through ``session``; raises :class:`~planargait.errors.TrainingDiverged` on NaN/Inf."""

    def finished(self) -> bool:
        """Whether the budget is spent (a stop request ends ``learn`` earlier)."""

    def state_dict(self) -> dict[str, Any]:
        """Everything a resume needs (``algo``, ``obs_dim``, ``act_dim``, ``counters`` and the learner's own)."""

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Continue from a checkpoint's state."""

    def policy_payload(self) -> dict[str, Any]:
        """What ``policy.safetensors`` holds (:func:`planargait.learn.artifacts.policy_payload`)."""

    def close(self) -> None:
        """Release the environments."""


@dataclass
class TrainResult:
    run: RunDir
    finished: bool
    stopped_by: str | None
    counters: dict[str, int]
    checkpoint_s: float
    wall_time_s: float
