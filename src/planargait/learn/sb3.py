"""PPO and SAC from Stable-Baselines3 on the walker, with planargait's run folder.

Defaults come from the RL Baselines3 Zoo hyperparameters for PyBullet's
``Walker2DBulletEnv-v0`` (rl-baselines3-zoo, ``hyperparams/ppo.yml`` and
``sac.yml``), except that the Zoo's ``TimeFeatureWrapper`` is not used, so the
observation stays the paper's 22 numbers.
"""

from __future__ import annotations

import io
import math
import pickle
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import KVWriter, Logger
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

from planargait.atomic import atomic_path
from planargait.errors import InputError, TrainingDiverged
from planargait.learn.config import TrainConfig
from planargait.learn.runs import TERM_NAMES, RunDir
from planargait.learn.session import TrainingSession

ALGORITHMS = {"ppo": PPO, "sac": SAC}
_LOSS_KEYS = {
    "ppo": ("train/policy_gradient_loss", "train/value_loss"),
    "sac": ("train/actor_loss", "train/critic_loss"),
}


WARM_START_OBS_COUNT = 1e5


def linear_schedule(initial: float):
    """SB3 schedule that decays linearly from ``initial`` to 0 over the run."""

    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial

    return schedule


class _EnvFactory:
    """Picklable env constructor (subprocess workers build their own PyBullet client)."""

    def __init__(self, config: TrainConfig, rank: int) -> None:
        self.config, self.rank = config, rank

    def __call__(self):
        from planargait.learn.trainer import make_training_env

        return Monitor(make_training_env(self.config))


def build_vec_env(config: TrainConfig, n_envs: int | None = None):
    n_envs = n_envs or config.envs
    factories = [_EnvFactory(config, rank) for rank in range(n_envs)]
    venv = SubprocVecEnv(factories) if config.vec_env == "subproc" else DummyVecEnv(factories)
    venv.seed(config.seed)
    settings = getattr(config, config.algo)
    if settings.normalize_obs:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False, gamma=settings.gamma)
        if getattr(settings, "mirror_policy", False):
            from planargait.learn.symmetry import MirrorRunningMeanStd

            venv.obs_rms = MirrorRunningMeanStd(shape=venv.observation_space.shape)
    return venv


def build_model(config: TrainConfig, venv):
    if config.algo == "ppo":
        s = config.ppo
        policy = "MlpPolicy"
        if s.mirror_policy:
            from planargait.learn.symmetry import MirrorActorCriticPolicy

            policy = MirrorActorCriticPolicy
        return PPO(
            policy, venv, learning_rate=s.learning_rate, n_steps=s.n_steps, batch_size=s.batch_size,
            n_epochs=s.n_epochs, gamma=s.gamma, gae_lambda=s.gae_lambda, clip_range=linear_schedule(s.clip_range),
            ent_coef=s.ent_coef, vf_coef=s.vf_coef, max_grad_norm=s.max_grad_norm, use_sde=s.use_sde,
            sde_sample_freq=s.sde_sample_freq, seed=config.seed, device="cpu", verbose=0,
            policy_kwargs=dict(log_std_init=s.log_std_init, ortho_init=False, activation_fn=torch.nn.ReLU,
                               net_arch=dict(pi=list(s.net_arch), vf=list(s.net_arch))),
        )
    s = config.sac
    return SAC(
        "MlpPolicy", venv, learning_rate=linear_schedule(s.learning_rate), buffer_size=s.buffer_size,
        batch_size=s.batch_size, gamma=s.gamma, tau=s.tau, train_freq=s.train_freq, gradient_steps=s.gradient_steps,
        learning_starts=s.learning_starts, use_sde=s.use_sde, seed=config.seed, device="cpu", verbose=0,
        policy_kwargs=dict(log_std_init=s.log_std_init, net_arch=list(s.net_arch)),
    )


class _Capture(KVWriter):
    """Keeps the latest values SB3 logs (its losses), which our metrics rows report."""

    def __init__(self) -> None:
        self.values: dict[str, float] = {}

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, Any], step: int = 0) -> None:
        for key, value in key_values.items():
            if isinstance(value, (int, float, np.floating)):
                self.values[key] = float(value)

    def close(self) -> None:
        pass


class _RunCallback(BaseCallback):
    """Metrics rows, reward terms per episode, checkpoints and graceful stop for SB3 learners."""

    def __init__(self, session: TrainingSession, capture: _Capture, algo: str, save) -> None:
        super().__init__()
        self.session, self.capture, self.algo, self.save = session, capture, algo, save
        self.term_sums: np.ndarray | None = None
        self.finished: list[dict[str, float]] = []
        self.episodes = 0
        self.updates = 0
        self.last_row_step = 0
        self.diverged: str | None = None

    def _on_training_start(self) -> None:
        self.term_sums = np.zeros((self.training_env.num_envs, len(TERM_NAMES)))
        self.last_row_step = self.num_timesteps

    def _on_rollout_end(self) -> None:
        self.updates += 1
        self.check_finite()

    def check_finite(self) -> None:
        """Stop at the first NaN or Inf in the logged losses or the parameters."""
        bad = [k for k, v in self.capture.values.items() if k.startswith("train/") and not math.isfinite(v)]
        if bad:
            self.diverged = f"non-finite {bad[0]}"
        elif not all(torch.isfinite(p).all() for p in self.model.policy.parameters()):
            self.diverged = "non-finite policy parameters"

    def _on_step(self) -> bool:
        infos, dones = self.locals["infos"], self.locals["dones"]
        for i, info in enumerate(infos):
            self.term_sums[i] += [float(info.get(f"reward_{t}", 0.0)) for t in TERM_NAMES]
            if dones[i] and "episode" in info:
                record = {"return": info["episode"]["r"], "episode_length": info["episode"]["l"]}
                record.update({f"reward_{t}": v for t, v in zip(TERM_NAMES, self.term_sums[i])})
                self.finished.append(record)
                self.term_sums[i] = 0.0
                self.episodes += 1
        if self.num_timesteps - self.last_row_step >= self.session.config.log_every_steps:
            self.write_row()
        if self.diverged:
            return False
        if self.session.checkpoint_due():
            self.save()
        return not self.session.stop.requested

    def write_row(self) -> None:
        advance = self.num_timesteps - self.last_row_step
        if advance <= 0:
            return
        loss_keys = _LOSS_KEYS[self.algo]
        row: dict[str, Any] = {
            "env_steps": self.num_timesteps, "episodes": self.episodes, "updates": self.updates,
            "policy_loss": self.capture.values.get(loss_keys[0], math.nan),
            "value_loss": self.capture.values.get(loss_keys[1], math.nan),
        }
        for key in ("return", "episode_length", *(f"reward_{t}" for t in TERM_NAMES)):
            values = [f[key] for f in self.finished]
            row[key] = float(np.mean(values)) if values else math.nan
        self.finished = []
        self.last_row_step = self.num_timesteps
        self.session.record(row, advance=advance)


def train_sb3(config: TrainConfig, run: RunDir, checkpoint: dict | None, init=None):
    """Train or resume ``run``; ``init`` (a LoadedPolicy) warm-starts a new run's policy and normaliser."""
    from planargait.learn.trainer import TrainResult

    algo_cls = ALGORITHMS[config.algo]
    venv = build_vec_env(config)
    if checkpoint is not None:
        if isinstance(venv, VecNormalize) and checkpoint.get("vec_normalize") is not None:
            stored = pickle.loads(checkpoint["vec_normalize"])
            stored.set_venv(venv.venv)
            venv = stored
        model = algo_cls.load(io.BytesIO(checkpoint["model_zip"]), env=venv, device="cpu")
        if checkpoint.get("replay_buffer") is not None:
            model.load_replay_buffer(io.BytesIO(checkpoint["replay_buffer"]))
        run.truncate_metrics(checkpoint["metrics_rows"])
        done, wall = int(checkpoint["counters"]["env_steps"]), checkpoint["wall_time_s"]
    else:
        model = build_model(config, venv)
        if init is not None:
            warm_start(model, venv, init)
        done, wall = 0, 0.0
    capture = _Capture()
    model.set_logger(Logger(folder=None, output_formats=[capture]))
    session = TrainingSession(run, config, config.steps, done, "steps", wall,
                              tb_step=done if checkpoint else None)
    obs_dim, act_dim = venv.observation_space.shape[0], venv.action_space.shape[0]
    callback = _RunCallback(session, capture, config.algo, save=lambda: None)
    if checkpoint is not None:
        callback.episodes = int(checkpoint["counters"]["episodes"])
        callback.updates = int(checkpoint["counters"]["updates"])

    def save() -> None:
        session.save_checkpoint(_sb3_state(config, model, venv, callback, obs_dim, act_dim), model.num_timesteps)

    callback.save = save
    try:
        with session.stop.installed():
            remaining = config.steps - done
            if remaining > 0:
                try:
                    model.learn(total_timesteps=remaining, callback=callback, reset_num_timesteps=checkpoint is None,
                                progress_bar=False)
                except ValueError as error:
                    # SB3 meets NaN/Inf (parameters, or a std that overflowed) inside its
                    # update, where torch.distributions validates its arguments.
                    finite = all(torch.isfinite(p).all() for p in model.policy.parameters())
                    if finite and "invalid values" not in str(error):
                        raise
                    callback.diverged = "non-finite action distribution (parameters or std) during an update"
            callback.check_finite()
            if callback.diverged:
                last = run.checkpoints()[-1] if run.checkpoints() else None
                raise TrainingDiverged(
                    f"training stopped: {callback.diverged} after {model.num_timesteps} steps; "
                    f"{f'the last valid checkpoint is {last}' if last else 'no checkpoint was written yet'}; "
                    f"lower the learning rate (--set {config.algo}.learning_rate=...) and resume with --resume {run.path}"
                )
            callback.write_row()
        save()
        save_sb3_policy(run, config, model, venv, obs_dim, act_dim)
    finally:
        session.close()
        venv.close()
    counters = {"env_steps": int(model.num_timesteps), "episodes": callback.episodes, "updates": callback.updates}
    return TrainResult(run, model.num_timesteps >= config.steps, session.stop.signal_name, counters,
                       session.checkpoint_s, session.wall_time_s)


def warm_start(model, venv, init) -> None:
    """Copy a loaded policy's network (actor, critic, noise) and observation statistics."""
    model.policy.load_state_dict(init.sb3_model.policy.state_dict())
    stats = init.obs_stats
    if isinstance(venv, VecNormalize) and stats is not None:
        venv.obs_rms.mean = np.array(stats["mean"], dtype=np.float64)
        venv.obs_rms.var = np.array(stats["var"], dtype=np.float64)
        # Weigh the old statistics like a long run's, so the first rollouts do not swing them.
        venv.obs_rms.count = WARM_START_OBS_COUNT


def _model_bytes(model) -> bytes:
    buffer = io.BytesIO()
    model.save(buffer)
    return buffer.getvalue()


def _sb3_state(config, model, venv, callback, obs_dim, act_dim) -> dict:
    state = {
        "algo": config.algo, "obs_dim": obs_dim, "act_dim": act_dim,
        "counters": {"env_steps": int(model.num_timesteps), "episodes": callback.episodes, "updates": callback.updates},
        "model_zip": _model_bytes(model),
        "vec_normalize": _normalizer_bytes(venv),
        "replay_buffer": None,
        "rng": {"numpy": np.random.get_state(), "torch": torch.get_rng_state()},
    }
    if config.algo == "sac" and config.sac.save_replay_buffer:
        buffer = io.BytesIO()
        model.save_replay_buffer(buffer)
        state["replay_buffer"] = buffer.getvalue()
    return state


def _normalizer_bytes(venv) -> bytes | None:
    if not isinstance(venv, VecNormalize):
        return None
    return pickle.dumps(venv)  # VecNormalize pickles its statistics, not its environments


def obs_stats(venv) -> dict | None:
    if not isinstance(venv, VecNormalize):
        return None
    return {"mean": venv.obs_rms.mean.copy(), "var": venv.obs_rms.var.copy(),
            "epsilon": float(venv.epsilon), "clip_obs": float(venv.clip_obs)}


def save_sb3_policy(run: RunDir, config: TrainConfig, model, venv, obs_dim: int, act_dim: int) -> None:
    from planargait.learn.trainer import POLICY_FORMAT

    payload = {
        "format": POLICY_FORMAT, "algo": config.algo, "obs_dim": obs_dim, "act_dim": act_dim,
        "config": config.to_dict(), "model_zip": _model_bytes(model), "obs_rms": obs_stats(venv),
    }
    with atomic_path(run.policy_path) as tmp:
        torch.save(payload, tmp)


def load_sb3_model(algo: str, model_zip: bytes):
    if algo not in ALGORITHMS:
        raise InputError(f"policy of unknown algorithm {algo!r}")
    return ALGORITHMS[algo].load(io.BytesIO(model_zip), device="cpu")
