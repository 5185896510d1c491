"""PPO and SAC from Stable-Baselines3 on the walker, with planargait's run folder.

Defaults come from the RL Baselines3 Zoo hyperparameters for PyBullet's
``Walker2DBulletEnv-v0`` (rl-baselines3-zoo, ``hyperparams/ppo.yml`` and
``sac.yml``), except that the Zoo's ``TimeFeatureWrapper`` is not used, so the
observation stays the paper's 22 numbers.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import KVWriter, Logger
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

from gymnasium import spaces

from planargait.errors import InputError, TrainingDiverged
from planargait.learn import artifacts
from planargait.learn.config import RAMP_GATE_EPISODES, TrainConfig
from planargait.learn.environments import TrainingEnvFactory, episode_seed
from planargait.learn.session import TrainingSession
from planargait.sim.rewards import TERM_NAMES

ALGORITHMS = {"ppo": PPO, "sac": SAC}
_LOSS_KEYS = {
    "ppo": ("train/policy_gradient_loss", "train/value_loss"),
    "sac": ("train/actor_loss", "train/critic_loss"),
}


WARM_START_OBS_COUNT = 1e5


def linear_schedule(initial: float, decay_from: float = 0.0):
    """SB3 schedule: ``initial`` for the first ``decay_from`` of the run, then linearly down to 0 at its end."""

    def schedule(progress_remaining: float) -> float:
        return initial * min(1.0, progress_remaining / (1.0 - decay_from))

    return schedule


def build_vec_env(config: TrainConfig, n_envs: int | None = None):
    n_envs = n_envs or config.envs
    factories = [TrainingEnvFactory(config, monitor=True) for _ in range(n_envs)]
    if config.vec_env == "shared":
        from planargait.learn.vecenv import SharedMemoryVecEnv

        venv = SharedMemoryVecEnv(factories, n_workers=config.vec_workers, main_block=True,
                                  main_envs=config.vec_main_envs or None, torch_threads=config.torch_threads)
    elif config.vec_env == "subproc":
        venv = SubprocVecEnv(factories)
    else:
        venv = DummyVecEnv(factories)
    venv.seed(config.seed)
    settings = getattr(config, config.algo)
    if settings.normalize_obs:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False, gamma=settings.gamma)
        if getattr(settings, "mirror_policy", False):
            from planargait.learn.symmetry import MirrorRunningMeanStd

            venv.obs_rms = MirrorRunningMeanStd(shape=venv.observation_space.shape)
    return venv


def _policy_spec(config: TrainConfig) -> tuple[Any, dict[str, Any]]:
    """The SB3 policy class and its keyword arguments for a config (the model and a loaded
    policy are built from the same description)."""
    if config.algo == "ppo":
        s = config.ppo
        policy: Any = PPO.policy_aliases["MlpPolicy"]
        if s.mirror_policy:
            from planargait.learn.symmetry import MirrorActorCriticPolicy

            policy = MirrorActorCriticPolicy
        return policy, dict(log_std_init=s.log_std_init, ortho_init=False, activation_fn=torch.nn.ReLU,
                            net_arch=dict(pi=list(s.net_arch), vf=list(s.net_arch)),
                            optimizer_kwargs=dict(eps=1e-5, fused=True) if s.fused_adam else None)
    s = config.sac
    return SAC.policy_aliases["MlpPolicy"], dict(log_std_init=s.log_std_init, net_arch=list(s.net_arch))


def build_model(config: TrainConfig, venv):
    policy, policy_kwargs = _policy_spec(config)
    if config.algo == "ppo":
        s = config.ppo
        learning_rate = linear_schedule(s.learning_rate, s.learning_rate_decay_from) if s.learning_rate_decay \
            else s.learning_rate
        return PPO(
            policy, venv, learning_rate=learning_rate,
            n_steps=s.n_steps, batch_size=s.batch_size,
            n_epochs=s.n_epochs, gamma=s.gamma, gae_lambda=s.gae_lambda, clip_range=linear_schedule(s.clip_range),
            ent_coef=s.ent_coef, vf_coef=s.vf_coef, max_grad_norm=s.max_grad_norm, use_sde=s.use_sde,
            sde_sample_freq=s.sde_sample_freq, seed=config.seed, device="cpu", verbose=0, policy_kwargs=policy_kwargs,
        )
    s = config.sac
    return SAC(
        policy, venv, learning_rate=linear_schedule(s.learning_rate), buffer_size=s.buffer_size,
        batch_size=s.batch_size, gamma=s.gamma, tau=s.tau, train_freq=s.train_freq, gradient_steps=s.gradient_steps,
        learning_starts=s.learning_starts, use_sde=s.use_sde, seed=config.seed, device="cpu", verbose=0,
        policy_kwargs=policy_kwargs,
    )


def build_policy(config: TrainConfig, obs_dim: int, act_dim: int):
    """A fresh SB3 policy module of ``config``'s network, for loading a policy file into
    (no environment, no algorithm, no pickle)."""
    if config.algo not in ALGORITHMS:
        raise InputError(f"policy of unknown algorithm {config.algo!r}")
    policy, policy_kwargs = _policy_spec(config)
    observation_space = spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
    action_space = spaces.Box(-1.0, 1.0, (act_dim,), np.float32)
    use_sde = getattr(config, config.algo).use_sde
    return policy(observation_space, action_space, lambda _: 0.0, use_sde=use_sde, **policy_kwargs)


RAMP_START = "ramp_start_step"
STAND = "stand_step"


def ramp_scale(env_steps: int, ramp_steps: int, start_step: int = 0) -> float:
    """How far the reward ramp has come, 0..1: linear over ``ramp_steps`` from ``start_step`` (< 0: not started)."""
    if start_step < 0:
        return 0.0
    return min(1.0, max(0.0, (env_steps - start_step) / ramp_steps))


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

    def __init__(self, learner: SB3Learner, session: TrainingSession, capture: _Capture) -> None:
        super().__init__()
        self.learner, self.session, self.capture = learner, session, capture
        self.term_sums: np.ndarray | None = None
        self.finished: list[dict[str, float]] = []
        self.last_row_step = 0
        self.diverged: str | None = None
        self.recent_lengths: deque = deque(maxlen=RAMP_GATE_EPISODES)
        self.recent_speeds_mps: deque = deque(maxlen=RAMP_GATE_EPISODES)

    def _on_training_start(self) -> None:
        self.term_sums = np.zeros((self.training_env.num_envs, len(TERM_NAMES)))
        self.last_row_step = self.num_timesteps
        self._on_rollout_start()

    def _on_rollout_start(self) -> None:
        config = self.learner.config
        counters = self.learner.counters
        lengths = self.recent_lengths
        long_enough = (config.ramp_after_episode_length and self._aid_gone() and len(lengths) == lengths.maxlen
                       and np.mean(lengths) >= config.ramp_after_episode_length)
        if long_enough and counters.get(STAND, 0) < 0:
            counters[STAND] = int(self.num_timesteps)
        if long_enough and counters[RAMP_START] < 0 and (
                not config.ramp_after_speed_mps or np.mean(self.recent_speeds_mps) >= config.ramp_after_speed_mps):
            counters[RAMP_START] = int(self.num_timesteps)
        if config.assist_steps:
            release_start = 0 if config.assist_before_gate else counters.get(RAMP_START, 0)
            release = ramp_scale(self.num_timesteps, config.assist_steps, release_start)
            self.training_env.env_method("set_assist_scale", 1.0 - release)
        if not (config.ramp_terms or config.ramp_support_flicker or config.ramp_target_speed_from_mps):
            return
        if config.ppo.gamma_until_gate is not None:
            # Read by the rollout buffer's returns and advantages, once per rollout.
            gate_open = counters[RAMP_START] >= 0
            self.model.gamma = self.model.rollout_buffer.gamma = (
                config.ppo.gamma if gate_open else config.ppo.gamma_until_gate)
        scale = ramp_scale(self.num_timesteps, config.ramp_steps, counters.get(RAMP_START, 0))
        if config.ramp_terms or config.scales_until_stand:
            standing = counters.get(STAND, 0) >= 0
            self.training_env.env_method("set_term_scales", {
                **dict.fromkeys(config.ramp_terms, scale),
                **{term: 1.0 if standing else factor for term, factor in config.scales_until_stand.items()}})
        if config.ramp_support_flicker:
            steps = 1 + round((config.env.support_flicker_steps - 1) * scale)
            self.training_env.env_method("set_support_flicker_steps", steps)
        if config.ramp_target_speed_from_mps:
            start = config.ramp_target_speed_from_mps
            self.training_env.env_method("set_target_speed_mps",
                                         start + (config.env.target_speed_mps - start) * scale)

    def _aid_gone(self) -> bool:
        config = self.learner.config
        return not config.assist_before_gate or self.num_timesteps >= config.assist_steps

    def _on_rollout_end(self) -> None:
        self.learner.counters["updates"] += 1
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
                record = {"return": info["episode"]["r"], "episode_length": info["episode"]["l"],
                          "episode_distance_m": float(info.get("x_position", math.nan))}
                record.update({f"reward_{t}": v for t, v in zip(TERM_NAMES, self.term_sums[i])})
                self.finished.append(record)
                if self._aid_gone():  # the gate reads only episodes walked without the aid
                    self.recent_lengths.append(info["episode"]["l"])
                    if self.learner.config.ramp_after_speed_mps:
                        self.recent_speeds_mps.append(
                            info["x_position"] / (info["episode"]["l"] * self.learner.config.env.control_dt))
                self.term_sums[i] = 0.0
                self.learner.counters["episodes"] += 1
        self.learner.counters["env_steps"] = int(self.num_timesteps)
        if self.num_timesteps - self.last_row_step >= self.session.config.log_every_steps:
            self.write_row()
        if self.diverged:
            return False
        if self.session.checkpoint_due(self.num_timesteps):
            self.session.save_checkpoint(self.learner.state_dict(), self.num_timesteps)
        return not self.session.stop.requested and not self.learner.start_done()

    def write_row(self) -> None:
        advance = self.num_timesteps - self.last_row_step
        if advance <= 0:
            return
        loss_keys = _LOSS_KEYS[self.learner.config.algo]
        row: dict[str, Any] = {
            **self.learner.counters,
            "policy_loss": self.capture.values.get(loss_keys[0], math.nan),
            "value_loss": self.capture.values.get(loss_keys[1], math.nan),
        }
        for key in ("return", "episode_length", "episode_distance_m", *(f"reward_{t}" for t in TERM_NAMES)):
            values = [f[key] for f in self.finished if math.isfinite(f[key])]
            row[key] = float(np.mean(values)) if values else math.nan
        self.finished = []
        self.last_row_step = self.num_timesteps
        self.session.record(row, advance=advance)


class SB3Learner:
    """Stable-Baselines3 PPO or SAC on the walker (a :class:`~planargait.learn.learner.Learner`),
    budget in env steps; ``init`` (a LoadedPolicy) warm-starts a new run's policy and normaliser."""

    unit = "steps"

    def __init__(self, config: TrainConfig, obs_dim: int, act_dim: int, init=None,
                 stop_at_steps: int | None = None) -> None:
        self.config, self.obs_dim, self.act_dim = config, obs_dim, act_dim
        # A start (TrainConfig.starts) stops here; its schedules still run over config.steps.
        self.stop_at_steps = config.steps if stop_at_steps is None else stop_at_steps
        self.venv = build_vec_env(config)
        self.model = build_model(config, self.venv)
        set_update_threads(self.model, config.update_threads)
        if init is not None:
            warm_start(self.model, self.venv, init)
        self.counters = {"env_steps": 0, "episodes": 0, "updates": 0}
        if config.ramp_after_episode_length:
            self.counters[RAMP_START] = -1  # not yet: the gate is shut
        if config.scales_until_stand:
            self.counters[STAND] = -1

    def load_state_dict(self, state: dict) -> None:
        restore_sb3_state(self.model, self.venv, state)
        self.counters = {key: int(value) for key, value in state["counters"].items()}
        # New episodes start from a seed of the step count, so a resumed run does not replay the
        # first episodes' resets (the episodes cut by the stop are not stored, so not resumed).
        self.venv.seed(episode_seed(self.config.seed, self.counters["env_steps"]))

    def learn(self, session: TrainingSession) -> None:
        capture = _Capture()
        self.model.set_logger(Logger(folder=None, output_formats=[capture]))
        callback = _RunCallback(self, session, capture)
        remaining = self.config.steps - self.counters["env_steps"]
        if remaining > 0:
            try:
                self.model.learn(total_timesteps=remaining, callback=callback,
                                 reset_num_timesteps=self.counters["env_steps"] == 0, progress_bar=False)
            except ValueError as error:
                # SB3 meets NaN/Inf (parameters, or a std that overflowed) inside its
                # update, where torch.distributions validates its arguments.
                finite = all(torch.isfinite(p).all() for p in self.model.policy.parameters())
                if finite and "invalid values" not in str(error):
                    raise
                callback.diverged = "non-finite action distribution (parameters or std) during an update"
        callback.check_finite()
        if callback.diverged:
            run = session.run
            last = run.checkpoints()[-1] if run.checkpoints() else None
            raise TrainingDiverged(
                f"training stopped: {callback.diverged} after {self.model.num_timesteps} steps; "
                f"{f'the last valid checkpoint is {last}' if last else 'no checkpoint was written yet'}; "
                f"lower the learning rate (--set {self.config.algo}.learning_rate=...) and resume with "
                f"--resume {run.path}"
            )
        callback.write_row()

    def finished(self) -> bool:
        return self.counters["env_steps"] >= self.stop_at_steps

    def start_done(self) -> bool:
        """A start has had its steps (a whole run ends in SB3's own loop, after its last update)."""
        return self.stop_at_steps < self.config.steps and self.finished()

    def state_dict(self) -> dict:
        return _sb3_state(self.config, self.model, self.venv, self.counters, self.obs_dim, self.act_dim)

    def policy_payload(self) -> dict:
        return artifacts.policy_payload(self.config.algo, self.obs_dim, self.act_dim, self.config.to_dict(),
                                        self.model.policy.state_dict(), obs_stats(self.venv))

    def close(self) -> None:
        self.venv.close()


def set_update_threads(model, threads: int) -> None:
    """Run the model's updates (``train``) on ``threads`` torch threads (0: leave them as they are);
    collection keeps the process's own number."""
    if not threads:
        return
    update = model.train

    def threaded_update(*args, **kwargs):
        before = torch.get_num_threads()
        torch.set_num_threads(threads)
        try:
            return update(*args, **kwargs)
        finally:
            torch.set_num_threads(before)

    model.train = threaded_update


def warm_start(model, venv, init) -> None:
    """Copy a loaded policy's network (actor, critic, noise) and observation statistics."""
    model.policy.load_state_dict(init.sb3_policy.state_dict())
    stats = init.obs_stats
    if isinstance(venv, VecNormalize) and stats is not None:
        venv.obs_rms.mean = np.array(stats["mean"], dtype=np.float64)
        venv.obs_rms.var = np.array(stats["var"], dtype=np.float64)
        # Weigh the old statistics like a long run's, so the first rollouts do not swing them.
        venv.obs_rms.count = WARM_START_OBS_COUNT


# -- state as data (policy and checkpoint files hold no pickle) --------------------------


def _sb3_state(config, model, venv, counters, obs_dim, act_dim) -> dict:
    """Everything a resume needs, as tensors, arrays and plain values."""
    sb3: dict[str, Any] = {
        "parameters": model.get_parameters(),  # the policy module and every optimiser
        "num_timesteps": int(model.num_timesteps), "n_updates": int(model._n_updates),
        "episode_num": int(model._episode_num),
        "log_ent_coef": getattr(model, "log_ent_coef", None) if config.algo == "sac" else None,
    }
    state = {
        "algo": config.algo, "obs_dim": obs_dim, "act_dim": act_dim,
        "counters": {**counters, "env_steps": int(model.num_timesteps)},
        "sb3": sb3,
        "vec_normalize": normalizer_state(venv),
        "replay_buffer": None,
        "rng": {"numpy": np.random.get_state(legacy=False), "torch": torch.get_rng_state()},
    }
    if config.algo == "sac" and config.sac.save_replay_buffer:
        state["replay_buffer"] = replay_buffer_state(model.replay_buffer)
    return state


def restore_sb3_state(model, venv, state: dict) -> None:
    """Load a checkpoint's state into a model and vector env freshly built from the run's config."""
    sb3 = state["sb3"]
    model.set_parameters(sb3["parameters"], exact_match=True)
    model.num_timesteps = int(sb3["num_timesteps"])
    model._n_updates = int(sb3["n_updates"])
    model._episode_num = int(sb3["episode_num"])
    if sb3.get("log_ent_coef") is not None and getattr(model, "log_ent_coef", None) is not None:
        with torch.no_grad():
            model.log_ent_coef.copy_(sb3["log_ent_coef"])
    if isinstance(venv, VecNormalize) and state.get("vec_normalize") is not None:
        load_normalizer_state(venv, state["vec_normalize"])
    if state.get("replay_buffer") is not None and hasattr(model, "replay_buffer"):
        load_replay_buffer_state(model.replay_buffer, state["replay_buffer"])
    rng = state.get("rng") or {}
    if rng.get("numpy") is not None:
        np.random.set_state(rng["numpy"])
    if rng.get("torch") is not None:
        torch.set_rng_state(rng["torch"])


def normalizer_state(venv) -> dict | None:
    if not isinstance(venv, VecNormalize):
        return None
    returns = venv.__dict__.get("returns")  # an unpickled VecNormalize has none (and no venv to ask)
    return {
        "obs_rms": _rms(venv.obs_rms), "ret_rms": _rms(venv.ret_rms),
        "returns": None if returns is None else np.asarray(returns, dtype=np.float64).copy(),
        "clip_obs": float(venv.clip_obs), "clip_reward": float(venv.clip_reward), "gamma": float(venv.gamma),
        "epsilon": float(venv.epsilon), "norm_obs": bool(venv.norm_obs), "norm_reward": bool(venv.norm_reward),
    }


def load_normalizer_state(venv: VecNormalize, state: dict) -> None:
    for name in ("obs_rms", "ret_rms"):
        rms = getattr(venv, name)
        rms.mean = np.asarray(state[name]["mean"], dtype=np.float64)
        rms.var = np.asarray(state[name]["var"], dtype=np.float64)
        rms.count = float(state[name]["count"])
    if state.get("returns") is not None and np.shape(state["returns"]) == np.shape(venv.returns):
        venv.returns = np.asarray(state["returns"], dtype=np.float64)
    venv.clip_obs, venv.clip_reward = float(state["clip_obs"]), float(state["clip_reward"])
    venv.gamma, venv.epsilon = float(state["gamma"]), float(state["epsilon"])


def _rms(rms) -> dict:
    return {"mean": np.asarray(rms.mean, dtype=np.float64).copy(), "var": np.asarray(rms.var, dtype=np.float64).copy(),
            "count": float(rms.count)}


_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def replay_buffer_state(buffer) -> dict:
    """The filled part of a replay buffer, as arrays."""
    filled = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {name: getattr(buffer, name)[:filled].copy() for name in _BUFFER_ARRAYS
              if getattr(buffer, name, None) is not None}
    return {"arrays": arrays, "pos": int(buffer.pos), "full": bool(buffer.full)}


def load_replay_buffer_state(buffer, state: dict) -> None:
    for name, values in state["arrays"].items():
        if name not in _BUFFER_ARRAYS:
            continue
        target = getattr(buffer, name)
        if values.shape[1:] != target.shape[1:] or len(values) > len(target):
            raise InputError(f"checkpoint replay buffer {name} has shape {values.shape}, the run's is {target.shape}")
        target[: len(values)] = values
    buffer.pos, buffer.full = int(state["pos"]), bool(state["full"])


def obs_stats(venv) -> dict | None:
    return artifacts.policy_obs_stats(normalizer_state(venv))
