"""``planargait train``: start or resume a run with any learner.

The run folder is created only after the configuration and the environment
have been checked, so bad input leaves nothing behind; a resumed run continues
from its newest valid checkpoint with the same counters and random streams.
"""

from __future__ import annotations

import time
from pathlib import Path

import torch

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
        run.create(config)
    learner = make_learner(config, obs_dim, act_dim, init)
    try:
        wall = 0.0
        if checkpoint is not None:
            learner.load_state_dict(checkpoint)
            run.truncate_metrics(checkpoint["metrics_rows"])
            wall = checkpoint["wall_time_s"]
        total = config.episodes if learner.unit == "episodes" else config.steps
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


def make_learner(config: TrainConfig, obs_dim: int, act_dim: int, init=None) -> Learner:
    """The learner of ``config.algo``, fresh (a warm start from ``init`` for PPO/SAC)."""
    if config.algo == "reinforce":
        from planargait.learn.reinforce import ReinforceLearner

        return ReinforceLearner(config, obs_dim, act_dim)
    from planargait.learn.sb3 import SB3Learner

    return SB3Learner(config, obs_dim, act_dim, init=init)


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


def _resume_checkpoint(run: RunDir, stored: TrainConfig, config: TrainConfig) -> dict:
    for name in ("algo", "preset", "seed", "reward_weights", "env"):
        if getattr(stored, name) != getattr(config, name):
            raise InputError(
                f"--resume {run.path}: {name} is {getattr(stored, name)!r} in the run, not {getattr(config, name)!r}; "
                "a resumed run keeps its settings (only the budget may grow)"
            )
    found = run.latest_checkpoint()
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
