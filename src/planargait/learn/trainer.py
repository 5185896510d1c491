"""``planargait train``: start or resume a run with any learner.

The run folder is created only after the configuration and the environment
have been checked, so bad input leaves nothing behind; a resumed run continues
from its newest valid checkpoint with the same counters and random streams.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from planargait.errors import InputError, TrainingDiverged
from planargait.learn.config import TrainConfig
from planargait.learn.reinforce import Episode, Reinforce
from planargait.learn.runs import TERM_NAMES, RunDir
from planargait.learn.session import TrainingSession


@dataclass
class TrainResult:
    run: RunDir
    finished: bool
    stopped_by: str | None
    counters: dict[str, int]
    checkpoint_s: float
    wall_time_s: float


def make_env(config: TrainConfig, **extra: Any):
    """The walker for a config (reward preset, weights and env arguments)."""
    from planargait.sim import make_env as make_walker

    weights = {term: float(weight) for term, weight in config.reward_weights.items()}
    return make_walker(reward=config.preset, reward_weights=weights, **{**config.env, **extra})


def make_training_env(config: TrainConfig):
    """The walker for training: without the gait sensing in ``info`` (faster) unless asked for."""
    return make_env(config, **({} if "gait_info" in config.env else {"gait_info": False}))


def episode_seed(seed: int, episode: int) -> int:
    """The reset seed of episode ``episode``: a function of the counters, so resume repeats it."""
    return int(np.random.SeedSequence([seed, episode]).generate_state(1)[0])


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
    if config.algo == "reinforce":
        return _train_reinforce(config, run, checkpoint, obs_dim, act_dim)
    from planargait.learn.sb3 import train_sb3

    return train_sb3(config, run, checkpoint, init=init)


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


# -- REINFORCE -----------------------------------------------------------------


def collect_episodes(envs: list, learner: Reinforce, seeds: list[int]) -> list[Episode]:
    """Run one episode in each env side by side, batching the policy over the active ones."""
    raw = [env.reset(seed=seed)[0] for env, seed in zip(envs, seeds)]
    buffers = [{"raw": [], "obs": [], "act": [], "rew": [], "terms": dict.fromkeys(TERM_NAMES, 0.0)} for _ in envs]
    active = list(range(len(envs)))
    finished: dict[int, bool] = {}
    while active:
        obs_raw = np.stack([raw[i] for i in active])
        obs_norm = learner.normalize(obs_raw)
        actions = learner.sample(obs_norm)
        still = []
        for row, i in enumerate(active):
            next_obs, reward, terminated, truncated, info = envs[i].step(np.clip(actions[row], -1.0, 1.0))
            buffer = buffers[i]
            buffer["raw"].append(obs_raw[row])
            buffer["obs"].append(obs_norm[row])
            buffer["act"].append(actions[row])
            buffer["rew"].append(float(reward))
            for term in TERM_NAMES:
                buffer["terms"][term] += float(info.get(f"reward_{term}", 0.0))
            raw[i] = next_obs
            if terminated or truncated:
                finished[i] = bool(terminated)
            else:
                still.append(i)
        active = still
    return [
        Episode(obs=np.array(b["obs"], np.float32), actions=np.array(b["act"], np.float32),
                rewards=np.array(b["rew"]), terms=b["terms"], terminated=finished[i],
                raw_obs=np.array(b["raw"]))
        for i, b in enumerate(buffers)
    ]


def _train_reinforce(config: TrainConfig, run: RunDir, checkpoint: dict | None, obs_dim: int, act_dim: int) -> TrainResult:
    learner = Reinforce(obs_dim, act_dim, config.reinforce, config.seed)
    counters = {"env_steps": 0, "episodes": 0, "updates": 0}
    wall = 0.0
    if checkpoint is not None:
        learner.load_state_dict(checkpoint["learner"])
        counters = dict(checkpoint["counters"])
        wall = checkpoint["wall_time_s"]
        run.truncate_metrics(checkpoint["metrics_rows"])
    session = TrainingSession(run, config, config.episodes, counters["episodes"], "episodes", wall,
                              tb_step=counters["env_steps"] if checkpoint else None)
    envs = [make_training_env(config) for _ in range(config.envs)]

    def state() -> dict:
        return {"algo": "reinforce", "obs_dim": obs_dim, "act_dim": act_dim, "counters": dict(counters),
                "learner": learner.state_dict()}

    try:
        with session.stop.installed():
            while counters["episodes"] < config.episodes and not session.stop.requested:
                batch = min(config.envs, config.episodes - counters["episodes"])
                seeds = [episode_seed(config.seed, counters["episodes"] + k) for k in range(batch)]
                episodes = collect_episodes(envs[:batch], learner, seeds)
                try:
                    losses = learner.update(episodes)
                except TrainingDiverged as error:
                    raise _diverged(run, session, state, counters, str(error), learner.parameters_finite()) from None
                counters["episodes"] += batch
                counters["updates"] += 1
                counters["env_steps"] += sum(e.length for e in episodes)
                session.record(_row(counters, episodes, losses), advance=batch)
                if session.checkpoint_due():
                    session.save_checkpoint(state(), counters["env_steps"])
        session.save_checkpoint(state(), counters["env_steps"])
        save_reinforce_policy(run.policy_path, learner, config, obs_dim, act_dim)
    finally:
        session.close()
        for env in envs:
            env.close()
    return TrainResult(run, counters["episodes"] >= config.episodes, session.stop.signal_name, counters,
                       session.checkpoint_s, session.wall_time_s)


def _diverged(run: RunDir, session: TrainingSession, state, counters: dict[str, int], what: str,
              state_is_valid: bool) -> TrainingDiverged:
    """Write a final checkpoint if the learner is still valid, and say where to resume from."""
    if state_is_valid:
        session.save_checkpoint(state(), counters["env_steps"])
    last = run.checkpoints()[-1] if run.checkpoints() else None
    where = f"the last valid checkpoint is {last}" if last else "no checkpoint was written yet"
    return TrainingDiverged(
        f"training stopped: {what} at update {counters['updates'] + 1} (after {counters['episodes']} episodes); "
        f"{where}; lower the learning rates (e.g. --set reinforce.policy_lr=...) and resume with --resume {run.path}"
    )


def _row(counters: dict[str, int], episodes: list[Episode], losses: dict[str, float]) -> dict[str, Any]:
    row: dict[str, Any] = dict(counters)
    row["return"] = float(np.mean([e.rewards.sum() for e in episodes]))
    row["episode_length"] = float(np.mean([e.length for e in episodes]))
    row.update(losses)
    for term in TERM_NAMES:
        row[f"reward_{term}"] = float(np.mean([e.terms[term] for e in episodes]))
    return row


def save_reinforce_policy(path: Path, learner: Reinforce, config: TrainConfig, obs_dim: int, act_dim: int) -> None:
    from planargait.learn import artifacts

    obs_rms = None if learner.obs_rms is None else learner.state_dict()["obs_rms"]
    artifacts.write_policy(path, artifacts.policy_payload(
        "reinforce", obs_dim, act_dim, config.to_dict(), learner.policy.state_dict(), obs_rms))
