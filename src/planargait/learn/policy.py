"""Load a trained policy, whichever learner made it, and act with it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planargait.errors import InputError
from planargait.layout import POLICY_FILE
from planargait.learn import artifacts
from planargait.learn.config import TrainConfig, config_from_dict
from planargait.learn.reinforce import GaussianPolicy, NumpyActor
from planargait.learn.runs import RunDir


class LoadedPolicy:
    """A trained policy: ``act(obs, deterministic=True)`` -> actions in [-1, 1].

    Attributes:
        algo: ``reinforce``, ``ppo`` or ``sac``.
        config: the training configuration (preset, reward weights, env arguments).
        obs_dim, act_dim: sizes the policy expects and returns.
        source: where it was loaded from.
    """

    def __init__(self, payload: dict, source: str) -> None:
        try:
            self._build(payload, source)
        except InputError:
            raise
        except (KeyError, TypeError, ValueError, RuntimeError, AttributeError) as error:
            # A file whose tensors do not fit the network its config describes.
            raise InputError(f"{source}: a planargait policy file whose contents do not fit its network "
                             f"({type(error).__name__}: {str(error).splitlines()[0][:120] if str(error) else ''}); "
                             "train or copy it again") from None

    def _build(self, payload: dict, source: str) -> None:
        self.algo = payload["algo"]
        self.obs_dim = int(payload["obs_dim"])
        self.act_dim = int(payload["act_dim"])
        self.config: TrainConfig = config_from_dict(payload["config"], source=source)
        self.source = source
        self._obs_rms = _checked_stats(payload.get("obs_rms"), self.obs_dim)
        self._noise = np.random.default_rng(0)
        if self.algo == "reinforce":
            policy = GaussianPolicy(self.obs_dim, self.act_dim, self.config.reinforce)
            policy.load_state_dict(payload["policy"])
            self._actor = NumpyActor(policy)
        else:
            from planargait.learn.sb3 import build_policy

            self._policy = build_policy(self.config, self.obs_dim, self.act_dim)
            self._policy.load_state_dict(payload["policy"])
            self._policy.set_training_mode(False)

    @property
    def sb3_policy(self):
        """The Stable-Baselines3 policy module of a ppo/sac policy (actor, critic, noise)."""
        return self._policy

    @property
    def obs_stats(self) -> dict | None:
        """Observation normaliser statistics (mean, var, epsilon, clip_obs), None without."""
        return self._obs_rms

    def _normalize(self, obs: np.ndarray) -> np.ndarray:
        if self._obs_rms is None:
            return obs.astype(np.float32)
        clip = self._obs_rms["clip_obs"]
        scaled = (obs - self._obs_rms["mean"]) / np.sqrt(self._obs_rms["var"] + self._obs_rms["epsilon"])
        return np.clip(scaled, -clip, clip).astype(np.float32)

    def act(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """Actions for one observation ``(obs_dim,)`` or a batch ``(N, obs_dim)``."""
        obs = np.asarray(obs, dtype=np.float64)
        if obs.shape[-1] != self.obs_dim or obs.ndim not in (1, 2):
            raise InputError(f"{self.source}: the policy expects observations of size {self.obs_dim}, got shape {obs.shape}")
        if not np.isfinite(obs).all():
            raise InputError(f"{self.source}: observation has NaN or Inf")
        single = obs.ndim == 1
        batch = self._normalize(obs.reshape(-1, self.obs_dim))
        if self.algo == "reinforce":
            mean, log_std = self._actor(batch)
            action = mean if deterministic else mean + np.exp(log_std) * self._noise.standard_normal(mean.shape)
        else:
            action, _ = self._policy.predict(batch, deterministic=deterministic)
        action = np.clip(action, -1.0, 1.0)
        return action[0] if single else action


def load_policy(path: str | Path) -> LoadedPolicy:
    """A policy from a ``policy.safetensors``, a checkpoint, a run folder (its policy or
    newest checkpoint), or the name of a shipped walker (``"proposed-ppo"``).

    Every file is read as data (:mod:`planargait.learn.artifacts`); the pickled files of
    planargait < 0.2 are refused with the ``planargait convert`` command that converts them.
    """
    from planargait.learn.shipped import resolve_policy_source

    path = resolve_policy_source(path)
    if path.is_dir():
        run = RunDir(path)
        if run.policy_path.is_file():
            return _from_file(run.policy_path)
        found = run.latest_checkpoint()
        if found is None:
            raise InputError(f"{path}: neither a {POLICY_FILE} nor a valid checkpoint; "
                             "give a run folder or a policy file")
        return LoadedPolicy(artifacts.checkpoint_policy_payload(found[1]), str(found[0]))
    if not path.exists():
        raise InputError(f"{path}: no such policy file or run folder; check the path")
    return _from_file(path)


def _from_file(path: Path) -> LoadedPolicy:
    return LoadedPolicy(artifacts.read_policy_payload(path), str(path))


def _checked_stats(stats: dict | None, obs_dim: int) -> dict | None:
    """Observation statistics as float arrays of the policy's size (None without)."""
    if stats is None:
        return None
    mean = np.asarray(stats["mean"], dtype=np.float64)
    var = np.asarray(stats["var"], dtype=np.float64)
    if mean.shape != (obs_dim,) or var.shape != (obs_dim,):
        raise ValueError(f"observation statistics of shape {mean.shape}, {var.shape}, expected ({obs_dim},)")
    return {"mean": mean, "var": var, "epsilon": float(stats.get("epsilon", 1e-8)),
            "clip_obs": float(stats.get("clip_obs", 10.0))}
