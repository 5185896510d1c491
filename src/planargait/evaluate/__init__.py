"""Evaluation: deterministic rollouts of trained policies and their gait reports."""

from planargait.evaluate.aggregate import aggregate
from planargait.evaluate.rollout import Evaluation, evaluate, run_episode

__all__ = ["Evaluation", "aggregate", "evaluate", "run_episode"]
