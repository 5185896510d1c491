"""``planargait evaluate``: the rollouts and gait reports, with every figure and an optional video."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from planargait.evaluate.rollout import Evaluation, evaluate_policy
from planargait.report.evaluation_figures import VIDEO_EVERY, write_evaluation_figures


def evaluate(policy_or_run: str | Path, out: str | Path | None = None, episodes: int = 5, seed: int = 0,
             preset: str | None = None, video: bool = False, figures: bool = True,
             human_loop: bool = False, progress=None, video_every: int = VIDEO_EVERY,
             video_size: tuple[int, int] = (480, 360), backend: str | None = None,
             overrides: Sequence[str] = ()) -> Evaluation:
    """Evaluate a policy (file, run folder, checkpoint or shipped name) into ``out``, figures included.

    The numbers come from :func:`planargait.evaluate.evaluate_policy` (reset seeds ``seed`` ..
    ``seed + episodes - 1``); the figures show the longest episode, and ``video`` renders it.
    """

    def extras(evaluation: Evaluation, staging: Path, run: Path | None) -> None:
        write_evaluation_figures(evaluation, staging, source_run=run, video=video, figures=figures,
                                 human_loop=human_loop, video_every=video_every, video_size=video_size)

    return evaluate_policy(policy_or_run, out=out, episodes=episodes, seed=seed, preset=preset, progress=progress,
                           backend=backend, extras=extras if figures or video else None, overrides=overrides)
