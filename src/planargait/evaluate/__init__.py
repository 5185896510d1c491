"""Evaluation: deterministic rollouts of trained policies and their gait reports.

With figures: :func:`planargait.pipelines.evaluate`.
"""

from planargait.evaluate.aggregate import aggregate
from planargait.evaluate.rollout import Evaluation, evaluate_policy
from planargait.learn.rollout import run_episode

__all__ = ["Evaluation", "aggregate", "evaluate_policy", "run_episode"]
