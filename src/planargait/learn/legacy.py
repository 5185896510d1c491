"""``planargait convert``: the pickled files of planargait < 0.2 into data-only files.

Before 0.2, ``policy.pt`` was a ``torch.save`` pickle holding a Stable-Baselines3 zip
(itself holding cloudpickled objects), and ``ckpt_*.pt`` a checksummed pickle with a
pickled ``VecNormalize`` and replay buffer. Unpickling any of them runs whatever code
the file holds. This module is the only place in planargait that unpickles, and it
does so only for :func:`convert` called with ``trust_pickle=True``
(``planargait convert OLD NEW --trust-pickle``); every loader refuses such files.
"""

from __future__ import annotations

import hashlib
import io
import pickle
import shutil
from pathlib import Path
from typing import Any

import torch

from planargait.errors import InputError
from planargait.layout import CHECKPOINT_PREFIX, RunLayout
from planargait.learn import artifacts

LEGACY_POLICY_FORMAT = "planargait-policy-1"
TRUST_HINT = "add --trust-pickle only for a file from a source you trust"


def convert(old: str | Path, new: str | Path, trust_pickle: bool = False) -> list[Path]:
    """Convert a legacy policy file, checkpoint, run folder or shipped-walker folder ``old`` into
    ``new`` (a file, or a folder laid out like ``old``); returns the files written."""
    old, new = Path(old), Path(new)
    if not old.exists():
        raise InputError(f"{old}: no such file or folder; check the path")
    if not trust_pickle:
        raise InputError(f"converting {old} unpickles it, which runs any code it holds; {TRUST_HINT}")
    if new.exists():
        raise InputError(f"{new} already exists; give a new path for the converted files")
    if old.is_dir():
        return _convert_folder(old, new)
    data = _unpickled(old)
    kind = artifacts.CHECKPOINT_KIND if isinstance(data, dict) and "counters" in data else artifacts.POLICY_KIND
    tree = convert_checkpoint_state(data, old) if kind == artifacts.CHECKPOINT_KIND else convert_policy_payload(data, old)
    new.parent.mkdir(parents=True, exist_ok=True)
    return [artifacts.write(new, tree, kind)]


def _convert_folder(old: Path, new: Path) -> list[Path]:
    policy = RunLayout(old).legacy_policy
    checkpoints = sorted(RunLayout(old).checkpoints.glob(f"{CHECKPOINT_PREFIX}*{artifacts.LEGACY_CHECKPOINT_SUFFIX}"))
    if not policy.is_file() and not checkpoints:
        raise InputError(f"{old}: no policy.pt and no checkpoints/ckpt_*.pt; nothing to convert")
    staging = new.parent / f".{new.name}.converting"
    shutil.rmtree(staging, ignore_errors=True)
    legacy = {p.resolve() for p in (policy, *checkpoints)}
    try:
        shutil.copytree(old, staging, ignore=lambda folder, names: [
            n for n in names if Path(folder, n).resolve() in legacy])
        written = []
        if policy.is_file():
            tree = convert_policy_payload(_unpickled(policy), policy)
            written.append(artifacts.write(RunLayout(staging).policy, tree, artifacts.POLICY_KIND))
        for path in checkpoints:
            tree = convert_checkpoint_state(_unpickled(path), path)
            target = RunLayout(staging).checkpoints / (path.stem + artifacts.CHECKPOINT_SUFFIX)
            written.append(artifacts.write(target, tree, artifacts.CHECKPOINT_KIND))
        staging.rename(new)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return [new / p.relative_to(staging) for p in written]


def _unpickled(path: Path) -> Any:
    """Unpickle a 0.1 file: called only by :func:`convert` after its ``trust_pickle`` check."""
    data = path.read_bytes()
    if data.startswith(artifacts.LEGACY_CHECKPOINT_MAGIC):
        digest, _, data = data[len(artifacts.LEGACY_CHECKPOINT_MAGIC):].partition(b"\n")
        if hashlib.sha256(data).hexdigest().encode() != digest:
            raise InputError(f"{path}: checkpoint is damaged (checksum mismatch); convert an older checkpoint")
    try:
        return torch.load(io.BytesIO(data), map_location="cpu", weights_only=False)
    except Exception as error:  # torch and pickle raise many types for a file that is not theirs
        raise InputError(f"{path}: not a policy or checkpoint of planargait < 0.2 ({type(error).__name__})") from None


def convert_policy_payload(payload: Any, source: Path) -> dict[str, Any]:
    """A legacy ``policy.pt`` payload as the data-only policy payload."""
    if not isinstance(payload, dict) or payload.get("format") != LEGACY_POLICY_FORMAT:
        raise InputError(f"{source}: not a policy file of planargait < 0.2")
    if payload["algo"] == "reinforce":
        policy_state = _tensors(payload["policy"], source)
    else:
        policy_state = _sb3_model(payload["algo"], payload["model_zip"]).policy.state_dict()
    return artifacts.policy_payload(payload["algo"], payload["obs_dim"], payload["act_dim"], payload["config"],
                                    policy_state, payload.get("obs_rms"))


def convert_checkpoint_state(state: Any, source: Path) -> dict[str, Any]:
    """A legacy checkpoint's state as the data-only checkpoint state."""
    if not isinstance(state, dict) or "algo" not in state or "counters" not in state:
        raise InputError(f"{source}: not a checkpoint of planargait < 0.2")
    kept = ("algo", "obs_dim", "act_dim", "counters", "config", "wall_time_s", "metrics_rows")
    converted = {key: state[key] for key in kept if key in state}
    if state["algo"] == "reinforce":
        learner = state["learner"]
        if not isinstance(learner, dict):
            raise InputError(f"{source}: not a checkpoint of planargait < 0.2 (no learner state)")
        for name in ("policy", "value"):
            _tensors(learner.get(name), source)
        converted["learner"] = learner
        return converted
    from planargait.learn.sb3 import normalizer_state, replay_buffer_state

    model = _sb3_model(state["algo"], state["model_zip"])
    converted["sb3"] = {
        "parameters": model.get_parameters(), "num_timesteps": int(model.num_timesteps),
        "n_updates": int(model._n_updates), "episode_num": int(model._episode_num),
        "log_ent_coef": getattr(model, "log_ent_coef", None) if state["algo"] == "sac" else None,
    }
    converted["vec_normalize"] = (normalizer_state(pickle.loads(state["vec_normalize"]))
                                  if state.get("vec_normalize") is not None else None)
    converted["replay_buffer"] = None
    if state.get("replay_buffer") is not None:
        model.load_replay_buffer(io.BytesIO(state["replay_buffer"]))
        converted["replay_buffer"] = replay_buffer_state(model.replay_buffer)
    converted["rng"] = state.get("rng")
    return converted


def _tensors(state: Any, source: Path) -> dict[str, torch.Tensor]:
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise InputError(f"{source}: not a policy of planargait < 0.2 (its parameters are not tensors)")
    return state


def _sb3_model(algo: str, model_zip: bytes):
    from planargait.learn.sb3 import ALGORITHMS

    if algo not in ALGORITHMS:
        raise InputError(f"policy of unknown algorithm {algo!r}")
    return ALGORITHMS[algo].load(io.BytesIO(model_zip), device="cpu")
