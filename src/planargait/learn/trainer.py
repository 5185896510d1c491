"""``planargait train``: start or resume a run with any learner.

The run folder is created only after the configuration and the environment
have been checked, so bad input leaves nothing behind; a resumed run continues
from its newest valid checkpoint with the same counters and random streams.
With ``starts`` > 1 the run first trains its starts, each a run folder of its own in
``RUN/starts/start-<k>``, and continues the one it keeps from that start's checkpoint.
"""

from __future__ import annotations

import copy
import csv
import json
import math
import shutil
import time
from pathlib import Path

import numpy as np
import torch

from planargait.atomic import atomic_write_bytes, atomic_write_text
from planargait.errors import InputError
from planargait.learn import artifacts
from planargait.learn.config import TrainConfig
from planargait.learn.environments import make_env
from planargait.learn.learner import Learner, TrainResult
from planargait.learn.runs import RunDir
from planargait.learn.session import TrainingSession


def train(config: TrainConfig, out: str | Path | None = None, resume: str | Path | None = None,
          quiet: bool = False) -> TrainResult:
    """Train a new run into ``out``, or continue the run in ``resume``."""
    torch.set_num_threads(config.torch_threads)
    if resume is not None:
        run = RunDir(resume)
        stored = run.load_config()
        checkpoint = _resume_checkpoint(run, stored, config)
    else:
        config.validate()
        run = RunDir(out or default_run_dir(config))
        checkpoint = None
    probe = make_env(config)  # fails on bad env arguments before anything is written
    obs_dim, act_dim = probe.observation_space.shape[0], probe.action_space.shape[0]
    probe.close()
    init = None
    if checkpoint is not None:
        _check_compatible(run, checkpoint, config, obs_dim, act_dim)
    else:
        init = _warm_start_policy(config, obs_dim, act_dim)
        if resume is None:
            run.create(config)
        if config.starts > 1:
            kept = _keep_a_start(config, run, init, obs_dim, act_dim)
            if isinstance(kept, TrainResult):  # stopped during a start; --resume goes on with it
                return TrainResult(run, False, kept.stopped_by, kept.counters, kept.checkpoint_s, kept.wall_time_s)
            checkpoint, init = kept, None
    return _train_learner(config, run, checkpoint, init, obs_dim, act_dim)


def _train_learner(config: TrainConfig, run: RunDir, checkpoint: dict | None, init, obs_dim: int, act_dim: int,
                   stop_at_steps: int | None = None) -> TrainResult:
    """Build the learner, continue it from ``checkpoint`` (if any), train it and write its policy."""
    learner = make_learner(config, obs_dim, act_dim, init, stop_at_steps)
    try:
        wall = 0.0
        if checkpoint is not None:
            learner.load_state_dict(checkpoint)
            run.truncate_metrics(checkpoint["metrics_rows"])
            wall = checkpoint["wall_time_s"]
        total = config.episodes if learner.unit == "episodes" else (stop_at_steps or config.steps)
        session = TrainingSession(run, config, total, _done(learner), learner.unit, wall,
                                  tb_step=learner.counters["env_steps"] if checkpoint is not None else None)
        try:
            with session.stop.installed():
                learner.learn(session)
            session.save_checkpoint(learner.state_dict(), learner.counters["env_steps"])
            artifacts.write_policy(run.policy_path, learner.policy_payload())
        finally:
            session.close()
    finally:
        learner.close()
    return TrainResult(run, learner.finished(), session.stop.signal_name, dict(learner.counters),
                       session.checkpoint_s, session.wall_time_s)


def start_config(config: TrainConfig, index: int) -> TrainConfig:
    """Start ``index`` of a run with ``starts`` > 1: the run's settings with its own seed (start 0 keeps the
    run's), as a plain run (its schedules over ``steps``; the trainer stops it at ``start_steps``)."""
    start = copy.deepcopy(config)
    if index:
        start.seed = int(np.random.SeedSequence([config.seed, index]).generate_state(1)[0] >> 1)
    start.starts, start.start_steps, start.start_distance_m, start.start_speed_mps = 1, 0, 0.0, 0.0
    plain = TrainConfig()
    start.start_waveform_rms_deg, start.start_pv3_percent = 0.0, 0.0
    start.start_gait_seed, start.start_gait_episodes = plain.start_gait_seed, plain.start_gait_episodes
    return start


def start_travel(run: RunDir, start_steps: int, control_dt: float) -> tuple[float, float]:
    """The mean forward distance (m) and speed (m/s: the distance over the episode's time) of a start's
    training episodes over its last tenth of ``start_steps`` (-inf, -inf without a finished episode there).
    Rows past ``start_steps`` are left out, so a longer run is read as the start it was at that step."""
    with open(run.metrics_path, newline="") as handle:
        rows = [(float(row["episode_distance_m"]), float(row["episode_length"])) for row in csv.DictReader(handle)
                if row.get("episode_distance_m") and 0.9 * start_steps < float(row["env_steps"]) <= start_steps]
    if not rows:
        return -math.inf, -math.inf
    distances, lengths = np.array(rows).T
    return float(np.mean(distances)), float(np.mean(distances / (lengths * control_dt)))


def start_gait(run: RunDir, config: TrainConfig, seed: int, episodes: int) -> dict[str, float]:
    """The start gate's measures of a trained start (``config``: its settings): the worst mean waveform RMS
    (deg) and PV3 (%) of its newest checkpoint's policy over ``episodes`` deterministic episodes from reset
    seed ``seed`` (:func:`planargait.learn.rollout.gait_gate_measures`)."""
    from planargait.learn.policy import load_policy
    from planargait.learn.rollout import gait_gate_measures

    path, _ = run.latest_checkpoint()
    return gait_gate_measures(load_policy(path), config, seed, episodes)


def _keep_a_start(config: TrainConfig, run: RunDir, init, obs_dim: int, act_dim: int) -> dict | TrainResult:
    """Train the starts one after another (each resumable in ``starts/start-<k>``) until one goes
    ``start_distance_m`` forward at ``start_speed_mps`` (and, with a gait gate, ``start_waveform_rms_deg``
    and ``start_pv3_percent``, walks that near the human reference), keep it (or the furthest, or with a
    speed set the fastest, or with a gait gate the most human of those that travelled) as the run's first
    checkpoint and metrics."""
    starts, kept = [], None
    by_speed = config.start_speed_mps > 0.0
    by_gait = config.start_waveform_rms_deg > 0.0 or config.start_pv3_percent > 0.0
    for index in range(config.starts):
        folder, start = RunDir(run.layout.start(index)), start_config(config, index)
        trained = _train_start(start, folder, config.start_steps, init, obs_dim, act_dim)
        if isinstance(trained, TrainResult):
            return trained
        distance, speed = start_travel(folder, config.start_steps, config.env.control_dt)
        starts.append({"start": index, "seed": start.seed, "env_steps": trained, "distance_m": distance,
                       "speed_mps": speed})
        travelled = distance >= config.start_distance_m and speed >= config.start_speed_mps
        if by_gait and travelled:
            starts[-1].update(start_gait(folder, start, config.start_gait_seed, config.start_gait_episodes))
        if (config.start_distance_m or by_speed or by_gait) and travelled and _gait_passes(starts[-1], config):
            kept = index
            break
    judged = [i for i, s in enumerate(starts) if "waveform_rms_deg" in s]
    if kept is None and judged:
        kept = min(judged, key=lambda i: (starts[i]["waveform_rms_deg"], starts[i]["pv3_percent"]))
    if kept is None:
        kept = max(range(len(starts)), key=lambda i: starts[i]["speed_mps" if by_speed else "distance_m"])
    chosen = RunDir(run.layout.start(kept))
    path, checkpoint = chosen.latest_checkpoint()
    atomic_write_text(run.metrics_path, chosen.metrics_path.read_text())  # cut to the checkpoint's rows on load
    summary = {"kept": kept, "start_steps": config.start_steps, "start_distance_m": config.start_distance_m,
               "start_speed_mps": config.start_speed_mps}
    if by_gait:
        summary.update(start_waveform_rms_deg=config.start_waveform_rms_deg, start_pv3_percent=config.start_pv3_percent,
                       start_gait_seed=config.start_gait_seed, start_gait_episodes=config.start_gait_episodes)
    atomic_write_text(run.layout.starts_summary, json.dumps({
        **summary,
        "env_steps_dropped": sum(s["env_steps"] for s in starts if s["start"] != kept),
        "starts": [{k: (v if math.isfinite(v) else None) if isinstance(v, float) else v for k, v in s.items()}
                   for s in starts],
    }, indent=2) + "\n")
    # Last: a checkpoint in the run marks the choice made, and a resume continues from it.
    atomic_write_bytes(run.checkpoints_path / path.name, path.read_bytes())
    return checkpoint


def _gait_passes(start: dict, config: TrainConfig) -> bool:
    """Whether a start passes the gait gates that are on (a start not judged passes)."""
    if "waveform_rms_deg" not in start:
        return True
    return ((not config.start_waveform_rms_deg or start["waveform_rms_deg"] <= config.start_waveform_rms_deg)
            and (not config.start_pv3_percent or start["pv3_percent"] <= config.start_pv3_percent))


def _train_start(config: TrainConfig, folder: RunDir, start_steps: int, init, obs_dim: int,
                 act_dim: int) -> int | TrainResult:
    """The env steps of a start trained to ``start_steps`` (resumed, or begun again if it has no
    checkpoint), or the result of a session stopped before."""
    checkpoint = None
    if folder.is_run():
        found = folder.latest_checkpoint()
        if found is None:
            shutil.rmtree(folder.path)
        elif found[1]["counters"]["env_steps"] >= start_steps:
            return int(found[1]["counters"]["env_steps"])
        else:
            checkpoint = found[1]
    if checkpoint is None:
        folder.create(config)
    result = _train_learner(config, folder, checkpoint, init if checkpoint is None else None, obs_dim, act_dim,
                            stop_at_steps=start_steps)
    return int(result.counters["env_steps"]) if result.finished else result


def make_learner(config: TrainConfig, obs_dim: int, act_dim: int, init=None,
                 stop_at_steps: int | None = None) -> Learner:
    """The learner of ``config.algo``, fresh (a warm start from ``init`` for PPO/SAC; a PPO/SAC start
    stops at ``stop_at_steps``)."""
    if config.algo == "reinforce":
        from planargait.learn.reinforce import ReinforceLearner

        return ReinforceLearner(config, obs_dim, act_dim)
    from planargait.learn.sb3 import SB3Learner

    return SB3Learner(config, obs_dim, act_dim, init=init, stop_at_steps=stop_at_steps)


def _done(learner: Learner) -> int:
    return learner.counters["episodes" if learner.unit == "episodes" else "env_steps"]


def _warm_start_policy(config: TrainConfig, obs_dim: int, act_dim: int):
    """The policy named by ``config.init_from`` (None without), checked to fit this run."""
    if not config.init_from:
        return None
    from planargait.learn.policy import load_policy

    policy = load_policy(config.init_from)
    if policy.algo != config.algo:
        raise InputError(f"init_from {config.init_from}: a {policy.algo} policy cannot start a {config.algo} run; "
                         f"use --algo {policy.algo} or another policy")
    if (policy.obs_dim, policy.act_dim) != (obs_dim, act_dim):
        raise InputError(f"init_from {config.init_from}: the policy takes {policy.obs_dim} observations and gives "
                         f"{policy.act_dim} actions, the environment has {obs_dim} and {act_dim}")
    stored = getattr(policy.config, config.algo).net_arch
    if stored != getattr(config, config.algo).net_arch:
        raise InputError(f"init_from {config.init_from}: its network is {stored}, this run's is "
                         f"{getattr(config, config.algo).net_arch}; set --set {config.algo}.net_arch={stored}")
    return policy


def default_run_dir(config: TrainConfig) -> Path:
    return Path("runs") / f"{config.preset}-{config.algo}-s{config.seed}-{time.strftime('%Y%m%d-%H%M%S')}"


def _resume_checkpoint(run: RunDir, stored: TrainConfig, config: TrainConfig) -> dict | None:
    for name in ("algo", "preset", "seed", "reward_weights", "env", "starts", "start_steps", "start_distance_m",
                 "start_speed_mps", "start_waveform_rms_deg", "start_pv3_percent", "start_gait_seed",
                 "start_gait_episodes"):
        if getattr(stored, name) != getattr(config, name):
            raise InputError(
                f"--resume {run.path}: {name} is {getattr(stored, name)!r} in the run, not {getattr(config, name)!r}; "
                "a resumed run keeps its settings (only the budget may grow)"
            )
    found = run.latest_checkpoint()
    if found is None and config.starts > 1 and not run.checkpoints():
        return None  # no start kept yet: the starts go on
    if found is None:
        raise InputError(
            f"--resume {run.path}: no valid checkpoint in {run.checkpoints_path}; start a new run with --out"
        )
    return found[1]


def _check_compatible(run: RunDir, checkpoint: dict, config: TrainConfig, obs_dim: int, act_dim: int) -> None:
    if checkpoint.get("algo") != config.algo:
        raise InputError(f"{run.path}: checkpoint is of {checkpoint.get('algo')!r}, not {config.algo!r}")
    if (checkpoint.get("obs_dim"), checkpoint.get("act_dim")) != (obs_dim, act_dim):
        raise InputError(
            f"{run.path}: checkpoint expects observations of size {checkpoint.get('obs_dim')} and actions of "
            f"size {checkpoint.get('act_dim')}, the environment has {obs_dim} and {act_dim}"
        )
