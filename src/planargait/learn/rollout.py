"""Deterministic episodes of a policy and their gait reports: what ``planargait evaluate`` writes, and what
the start gate of a run with ``starts`` > 1 reads (``start_waveform_rms_deg``, ``start_pv3_percent``)."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from planargait.gait.angles import SEGMENT_NAMES
from planargait.gait.report import GaitReport, gait_report
from planargait.gait.trajectory import load_trajectory, recording_from_trajectory
from planargait.learn.config import TrainConfig
from planargait.learn.environments import make_env
from planargait.learn.policy import LoadedPolicy


def run_episode(policy: LoadedPolicy, config: TrainConfig, seed: int, path: Path | None = None,
                render_steps: set[int] | None = None,
                width: int = 480, height: int = 360) -> dict[str, Any]:
    """One deterministic episode; optionally records it and renders chosen steps.

    Returns ``{"steps", "terminated", "return", "frames": {step: image}}``; step 0
    is the state after reset.
    """
    from planargait.sim import TrajectoryRecorder

    render = bool(render_steps)
    env = make_env(config, render_mode="rgb_array" if render else None, width=width, height=height)
    if path is not None:
        env = TrajectoryRecorder(env, path)
    frames: dict[int, np.ndarray] = {}
    total = 0.0
    steps = 0
    terminated = False
    try:
        obs, _ = env.reset(seed=seed)
        _maybe_render(env, 0, render_steps, frames)
        while True:
            obs, reward, terminated, truncated, _ = env.step(policy.act(obs, deterministic=True))
            steps += 1
            total += float(reward)
            _maybe_render(env, steps, render_steps, frames)
            if terminated or truncated:
                break
    finally:
        env.close()
    return {"steps": steps, "terminated": bool(terminated), "return": total, "frames": frames}


def _maybe_render(env, step: int, render_steps, frames: dict) -> None:
    if render_steps and step in render_steps:
        frames[step] = env.render()


def episode_report(policy: LoadedPolicy, config: TrainConfig, seed: int, path: Path,
                   source: str | None = None) -> tuple[dict[str, Any], GaitReport]:
    """One deterministic episode recorded to ``path`` (a trajectory.npz), and its gait report (named
    ``source``, by default the path)."""
    outcome = run_episode(policy, config, seed, path)
    recording = recording_from_trajectory(load_trajectory(path), source=str(source or path),
                                          min_hold_steps=config.env.min_hold_steps)
    return outcome, gait_report(recording, require_cycles=False)


def _worst_mean(reports: list[GaitReport], measures) -> float:
    """The largest, over legs and ``measures`` (each a leg report -> value or None), of the mean over the
    reports; a report without the value is left out; inf if none has it."""
    worst = 0.0
    for leg in ("left", "right"):
        for measure in measures:
            values = [value for report in reports
                      if (value := measure(report.legs[leg])) is not None and math.isfinite(value)]
            if not values:
                return math.inf
            worst = max(worst, float(np.mean(values)))
    return worst


def worst_waveform_rms_deg(reports: list[GaitReport]) -> float:
    """The largest, over legs and segments (thigh, shank, foot), of the mean over the reports of the
    cycle-mean waveform's RMS against the human reference (deg). As in the evaluation's means, a report
    whose leg has no waveform (an episode that fell before a whole cycle) is left out; inf if none has one."""
    return _worst_mean(reports, [lambda leg, segment=segment: (leg.waveform_rms_deg or {}).get(segment)
                                 for segment in SEGMENT_NAMES])


def worst_pv3_percent(reports: list[GaitReport]) -> float:
    """The larger, over legs, of the mean over the reports of PV3 (%, the third principal component's share of
    the elevation angles' variance); a report whose leg has no PV3 is left out; inf if none has one."""
    return _worst_mean(reports, [lambda leg: None if leg.pv is None else leg.pv[2]])


def thigh_at_60pct_deg(reports: list[GaitReport]) -> float:
    """The cycle-mean thigh elevation at 60 % of the cycle (deg), the mean over legs of the mean over the reports
    (the human's is -13: still behind the hip before toe off; a walker that swings early has it ahead); a report
    whose leg has no waveform is left out; nan if none has one."""
    means = []
    for leg in ("left", "right"):
        values = [report.legs[leg].waveform_deg["thigh"][60] for report in reports if report.legs[leg].waveform_deg]
        if values:
            means.append(float(np.mean(values)))
    return float(np.mean(means)) if means else math.nan


def gait_gate_measures(policy: LoadedPolicy, config: TrainConfig, seed: int, episodes: int) -> dict[str, float]:
    """:func:`worst_waveform_rms_deg` (``waveform_rms_deg``), :func:`worst_pv3_percent` (``pv3_percent``) and
    :func:`thigh_at_60pct_deg` of ``episodes`` deterministic episodes from reset seed ``seed``."""
    with tempfile.TemporaryDirectory(prefix="planargait-gate-") as folder:
        reports = [episode_report(policy, config, seed + i, Path(folder) / f"episode_{i}.npz")[1]
                   for i in range(episodes)]
    return {"waveform_rms_deg": worst_waveform_rms_deg(reports), "pv3_percent": worst_pv3_percent(reports),
            "thigh_at_60pct_deg": thigh_at_60pct_deg(reports)}
