"""Load a trained policy, whichever learner made it, and act with it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from planargait.errors import InputError
from planargait.learn.config import ReinforceConfig, TrainConfig, config_from_dict
from planargait.learn.reinforce import GaussianPolicy, NumpyActor
from planargait.learn.runs import RunDir, read_checkpoint


class LoadedPolicy:
    """A trained policy: ``act(obs, deterministic=True)`` -> actions in [-1, 1].

    Attributes:
        algo: ``reinforce``, ``ppo`` or ``sac``.
        config: the training configuration (preset, reward weights, env arguments).
        obs_dim, act_dim: sizes the policy expects and returns.
        source: where it was loaded from.
    """

    def __init__(self, payload: dict, source: str) -> None:
        self.algo = payload["algo"]
        self.obs_dim = int(payload["obs_dim"])
        self.act_dim = int(payload["act_dim"])
        self.config: TrainConfig = config_from_dict(payload["config"], source=source)
        self.source = source
        self._obs_rms = payload.get("obs_rms")
        self._noise = np.random.default_rng(0)
        if self.algo == "reinforce":
            policy = GaussianPolicy(self.obs_dim, self.act_dim, ReinforceConfig(**payload["config"]["reinforce"]))
            policy.load_state_dict(payload["policy"])
            self._actor = NumpyActor(policy)
        else:
            from planargait.learn.sb3 import load_sb3_model

            self._model = load_sb3_model(self.algo, payload["model_zip"])

    @property
    def sb3_model(self):
        """The Stable-Baselines3 model of a ppo/sac policy."""
        return self._model

    @property
    def obs_stats(self) -> dict | None:
        """Observation normaliser statistics (mean, var, epsilon, clip_obs), None without."""
        return self._obs_rms

    def _normalize(self, obs: np.ndarray) -> np.ndarray:
        if self._obs_rms is None:
            return obs.astype(np.float32)
        epsilon = self._obs_rms.get("epsilon", 1e-8)
        clip = self._obs_rms.get("clip_obs", 10.0)
        scaled = (obs - self._obs_rms["mean"]) / np.sqrt(self._obs_rms["var"] + epsilon)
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
            action, _ = self._model.predict(batch, deterministic=deterministic)
        action = np.clip(action, -1.0, 1.0)
        return action[0] if single else action


def load_policy(path: str | Path) -> LoadedPolicy:
    """A policy from a ``policy.pt``, a checkpoint, a run folder (its policy or newest
    checkpoint), or the name of a shipped walker (``"proposed-ppo"``)."""
    from planargait.learn.shipped import resolve_policy_source

    path = resolve_policy_source(path)
    if path.is_dir():
        run = RunDir(path)
        if run.policy_path.is_file():
            return _from_policy_file(run.policy_path)
        found = run.latest_checkpoint()
        if found is None:
            raise InputError(f"{path}: neither a policy.pt nor a valid checkpoint; give a run folder or a policy file")
        return _from_checkpoint(found[1], str(found[0]))
    if not path.exists():
        raise InputError(f"{path}: no such policy file or run folder; check the path")
    if path.parent.name == "checkpoints":
        return _from_checkpoint(read_checkpoint(path), str(path))
    return _from_policy_file(path)


def _from_policy_file(path: Path) -> LoadedPolicy:
    from planargait.learn.trainer import POLICY_FORMAT

    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # torch raises many types for a bad file
        raise InputError(f"{path}: not a readable policy file ({type(error).__name__}); train or copy it again") from None
    if not isinstance(payload, dict) or payload.get("format") != POLICY_FORMAT:
        raise InputError(f"{path}: not a planargait policy file")
    return LoadedPolicy(payload, str(path))


def _from_checkpoint(state: dict, source: str) -> LoadedPolicy:
    return LoadedPolicy(checkpoint_policy_payload(state), source)


def checkpoint_policy_payload(state: dict) -> dict:
    """The policy-file payload (what ``policy.pt`` holds) of a training checkpoint."""
    from planargait.learn.trainer import POLICY_FORMAT

    if state["algo"] == "reinforce":
        learner = state["learner"]
        return {"format": POLICY_FORMAT, "algo": "reinforce", "obs_dim": state["obs_dim"], "act_dim": state["act_dim"],
                "config": state["config"], "policy": learner["policy"], "obs_rms": learner.get("obs_rms")}
    rms = None
    if state.get("vec_normalize") is not None:
        import pickle

        normalizer = pickle.loads(state["vec_normalize"])
        rms = {"mean": normalizer.obs_rms.mean, "var": normalizer.obs_rms.var,
               "epsilon": normalizer.epsilon, "clip_obs": normalizer.clip_obs}
    return {"format": POLICY_FORMAT, "algo": state["algo"], "obs_dim": state["obs_dim"], "act_dim": state["act_dim"],
            "config": state["config"], "model_zip": state["model_zip"], "obs_rms": rms}
