"""``planargait evaluate``: deterministic rollouts of a trained policy, with gait reports.

For each episode (reset seed ``seed + i``) a ``trajectory.npz`` (SPEC 4) and its
``gait.json``; over all episodes an aggregate ``gait.json`` (means, with
``spread`` = standard deviations), ``episodes.csv`` and ``evaluation.json``.
Everything is staged in a hidden folder and moved into place at the end.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
from dataclasses import dataclass
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from planargait import __version__
from planargait.atomic import atomic_write_text, staged_folder
from planargait.errors import InputError
from planargait.evaluate.aggregate import aggregate
from planargait.gait.report import GaitReport
from planargait.layout import EvaluationLayout, RunLayout
from planargait.learn.config import TrainConfig
from planargait.learn.policy import LoadedPolicy, load_policy
from planargait.learn.environments import make_env
from planargait.learn.rollout import episode_report


@dataclass
class EpisodeResult:
    index: int
    seed: int
    trajectory: Path
    report: GaitReport
    steps: int
    terminated: bool
    episode_return: float


@dataclass
class Evaluation:
    out: Path
    policy: LoadedPolicy
    config: TrainConfig
    episodes: list[EpisodeResult]
    summary: dict[str, Any]


EVALUATION_OVERRIDES = ("env.", "reward_weights.")  # what an evaluation may change: the world and the reward


def evaluation_config(policy: LoadedPolicy, preset: str | None, backend: str | None = None,
                      overrides: Sequence[str] = ()) -> TrainConfig:
    """The policy's training config, with another reward preset or physics engine if asked (same observation),
    and ``overrides`` (``env.KEY=VALUE`` or ``reward_weights.KEY=VALUE``, as ``--set``) applied."""
    from planargait.learn.config import apply_overrides

    config = policy.config
    if preset is not None:
        config = dataclasses.replace(config, preset=preset)
    if backend is not None:
        config = dataclasses.replace(config, env=config.env.updated({"backend": backend}, source="--backend"))
    for item in overrides:
        if not item.strip().startswith(EVALUATION_OVERRIDES):
            raise InputError(f"--set {item!r}: an evaluation changes only env.* and reward_weights.* settings "
                             "(the policy was trained with the rest); e.g. --set env.clock_coupling=0.3")
    if overrides:
        config = apply_overrides(config, list(overrides))
    return config.validate()


def check_observation_size(policy: LoadedPolicy, config: TrainConfig) -> None:
    env = make_env(config)
    size = env.observation_space.shape[0]
    env.close()
    if size != policy.obs_dim:
        raise InputError(
            f"{policy.source}: the policy expects observations of size {policy.obs_dim}, "
            f"preset {config.preset!r} gives {size}; evaluate it with the preset it was trained on"
        )


def render_states(config: TrainConfig, qpos: np.ndarray, qvel: np.ndarray, steps: list[int],
                  width: int = 480, height: int = 360) -> dict[int, np.ndarray]:
    """Images of recorded steps, placing the robot at each step's ``qpos``/``qvel`` (no replay)."""
    env = make_env(config, render_mode="rgb_array", width=width, height=height)
    frames = {}
    try:
        for step in steps:
            env.reset(options={"qpos": qpos[step], "qvel": qvel[step]})
            frames[step] = env.render()
    finally:
        env.close()
    return frames


def evaluate_policy(policy_or_run: str | Path, out: str | Path | None = None, episodes: int = 5, seed: int = 0,
                    preset: str | None = None, progress=None, backend: str | None = None,
                    extras: Callable[[Evaluation, Path, Path | None], Any] | None = None,
                    overrides: Sequence[str] = ()) -> Evaluation:
    """Evaluate a policy (file, run folder or checkpoint) and write the numbers into ``out``.

    ``extras(evaluation, staging_folder, run_folder)`` adds files (figures, videos) before the
    folder moves into place, so a failure there leaves nothing half-written either.
    :func:`planargait.pipelines.evaluate` passes the figures.
    """
    if episodes < 1:
        raise InputError(f"--episodes must be >= 1, got {episodes}")
    from planargait.learn.shipped import resolve_policy_source

    source = resolve_policy_source(policy_or_run)
    policy = load_policy(source)
    config = evaluation_config(policy, preset, backend, overrides)
    check_observation_size(policy, config)
    out = Path(out) if out is not None else default_out(source)
    final = EvaluationLayout(out)
    with staged_folder(out, replace=True) as staging_path:
        staging = EvaluationLayout(staging_path)
        results = []
        for index in range(episodes):
            episode_seed = seed + index
            staging.episode(index).mkdir()
            outcome, report = episode_report(policy, config, episode_seed, staging.trajectory(index),
                                             source=str(final.trajectory(index)))
            report.save(staging.episode_gait(index))
            results.append(EpisodeResult(index, episode_seed, final.trajectory(index), report,
                                         outcome["steps"], outcome["terminated"], outcome["return"]))
            if progress:
                progress(index + 1, episodes)
        summary = aggregate([r.report.to_dict() for r in results], source=str(source))
        summary["policy"] = {"source": str(source), "algo": policy.algo, "trained_preset": policy.config.preset}
        summary["preset"] = config.preset
        summary["engine"] = config.env.backend
        if overrides:
            summary["overrides"] = list(overrides)
        summary["seeds"] = [r.seed for r in results]
        summary["return_mean"] = float(np.mean([r.episode_return for r in results]))
        atomic_write_text(staging.gait, json.dumps(summary, indent=2, allow_nan=False) + "\n")
        atomic_write_text(staging.episodes_csv, _episodes_csv(results))
        meta = {"planargait": __version__, "policy": str(source), "algo": policy.algo, "preset": config.preset,
                "episodes": episodes, "seed": seed, "config": config.to_dict()}
        atomic_write_text(staging.meta, json.dumps(meta, indent=2) + "\n")
        evaluation = Evaluation(out, policy, config, results, summary)
        if extras is not None:
            run = RunLayout.of_source(source)
            extras(evaluation, staging_path, None if run is None else run.path)
    return evaluation


def default_out(source: Path) -> Path:
    from planargait.learn.shipped import shipped_root

    if source.is_dir() and source.parent != shipped_root():
        return RunLayout(source).evaluation.path
    return Path.cwd() / f"{source.name if source.is_dir() else source.stem}_evaluation"


def _episodes_csv(results: list[EpisodeResult]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    columns = ["episode", "seed", "steps", "fell", "return", "speed_mps", "distance_m", "cadence_spm",
               "duty_factor", "pv3_left", "pv3_right", "pv1_diff", "heel_strike_ratio_left",
               "heel_strike_ratio_right", "toe_off_ratio_left", "toe_off_ratio_right", "cost_of_transport"]
    writer.writerow(columns)
    for r in results:
        g = r.report
        writer.writerow([
            r.index, r.seed, r.steps, r.terminated, f"{r.episode_return:.6g}", _f(g.speed_mps), _f(g.distance_m),
            _f(g.cadence_spm), _f(g.duty_factor), _f(g.legs["left"].pv[2]), _f(g.legs["right"].pv[2]),
            _f(g.symmetry.pv1_diff), _f(g.legs["left"].heel_strike_ratio), _f(g.legs["right"].heel_strike_ratio),
            _f(g.legs["left"].toe_off_ratio), _f(g.legs["right"].toe_off_ratio), _f(g.cost_of_transport),
        ])
    return buffer.getvalue()


def _f(value) -> str:
    return "" if value is None else f"{value:.6g}"
