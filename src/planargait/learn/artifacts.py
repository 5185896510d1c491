"""Policy and checkpoint files: data only, never pickled code.

Every file that planargait writes for a learner is a standard safetensors file
(any safetensors reader opens it). Its tensors are the arrays of a nested state
(named by their path in it, ``learner/policy/trunk.0.weight``); its metadata holds

- ``planargait.kind``: ``policy`` (what ``load_policy`` needs) or ``checkpoint``
  (everything a resume needs: networks, optimisers, normaliser, random streams,
  counters, config);
- ``planargait.format``: :data:`FORMAT_VERSION`;
- ``planargait.tree``: the state as JSON, with each array replaced by a reference
  to its tensor (numpy arrays keep their dtype and shape; only bool, int, uint and
  float dtypes are read);
- ``planargait.sha256``: a digest of the tree and the tensor bytes, so that a
  partial write or a damaged file is caught before any of it is used.

Reading parses JSON and copies bytes into tensors and arrays: nothing in a file
names a class, a function or a module, so opening one sent by a stranger runs no
code. The files of planargait before 0.2 (``policy.pt`` and ``ckpt_*.pt``, pickles)
are refused with a pointer to ``planargait convert``, which reads them only when
told ``--trust-pickle`` (:mod:`planargait.learn.legacy`).
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import torch

from planargait.atomic import atomic_path
from planargait.errors import InputError

FORMAT_VERSION = "2"
POLICY_KIND = "policy"
CHECKPOINT_KIND = "checkpoint"
KINDS = (POLICY_KIND, CHECKPOINT_KIND)
CHECKPOINT_SUFFIX = ".safetensors"
LEGACY_CHECKPOINT_SUFFIX = ".pt"
LEGACY_CHECKPOINT_MAGIC = b"PLANARGAIT-CKPT-1\n"

_META_KIND, _META_FORMAT, _META_TREE, _META_DIGEST = (
    "planargait.kind", "planargait.format", "planargait.tree", "planargait.sha256")
_MARK = "__planargait__"
_MAX_HEADER_BYTES = 100_000_000  # safetensors' own limit
_NUMPY_DTYPE = re.compile(r"^[<>|=]?[biuf][1-8]$")


class LegacyFormatError(InputError):
    """A file in the pickle format of planargait < 0.2: it is refused, since unpickling runs code."""


# -- the tree <-> (tensors, JSON) ---------------------------------------------------


def _encode(node: Any, path: str, tensors: dict[str, torch.Tensor]) -> Any:
    if node is None or isinstance(node, (bool, int, float, str)):
        return node
    if isinstance(node, np.generic):
        return node.item()
    if isinstance(node, torch.Tensor):
        return {_MARK: "tensor", "key": _add(tensors, path, node.detach().cpu().contiguous().clone())}
    if isinstance(node, np.ndarray):
        if not _NUMPY_DTYPE.match(node.dtype.str):
            raise TypeError(f"{path}: arrays of dtype {node.dtype} cannot be stored as data")
        raw = torch.from_numpy(np.ascontiguousarray(node).reshape(-1).view(np.uint8).copy())
        return {_MARK: "ndarray", "key": _add(tensors, path, raw), "dtype": node.dtype.str, "shape": list(node.shape)}
    if isinstance(node, tuple):
        return {_MARK: "tuple", "items": [_encode(v, f"{path}/{i}", tensors) for i, v in enumerate(node)]}
    if isinstance(node, list):
        return [_encode(v, f"{path}/{i}", tensors) for i, v in enumerate(node)]
    if isinstance(node, dict):
        if all(isinstance(k, str) for k in node) and _MARK not in node:
            return {k: _encode(v, f"{path}/{k}", tensors) for k, v in node.items()}
        for key in node:
            if not isinstance(key, (str, int)) or isinstance(key, bool):
                raise TypeError(f"{path}: dict key {key!r} is neither a str nor an int")
        return {_MARK: "dict", "items": [[k, _encode(v, f"{path}/{k}", tensors)] for k, v in node.items()]}
    raise TypeError(f"{path}: a {type(node).__name__} cannot be stored as data")


def _add(tensors: dict[str, torch.Tensor], path: str, tensor: torch.Tensor) -> str:
    key = path.lstrip("/") or "value"
    while key in tensors:
        key += "'"
    tensors[key] = tensor
    return key


def _decode(node: Any, tensors: dict[str, torch.Tensor]) -> Any:
    if isinstance(node, list):
        return [_decode(v, tensors) for v in node]
    if not isinstance(node, dict):
        return node
    mark = node.get(_MARK)
    if mark is None:
        return {k: _decode(v, tensors) for k, v in node.items()}
    if mark == "tensor":
        return tensors[node["key"]]
    if mark == "ndarray":
        dtype, shape = node["dtype"], tuple(int(s) for s in node["shape"])
        if not isinstance(dtype, str) or not _NUMPY_DTYPE.match(dtype) or any(s < 0 for s in shape):
            raise ValueError(f"array {node['key']!r} has dtype {dtype!r}, shape {shape}")
        raw = tensors[node["key"]]
        if raw.dtype != torch.uint8 or raw.ndim != 1:
            raise ValueError(f"array {node['key']!r} is not stored as bytes")
        return raw.numpy().view(np.dtype(dtype)).reshape(shape).copy()
    if mark == "tuple":
        return tuple(_decode(v, tensors) for v in node["items"])
    if mark == "dict":
        decoded = {}
        for key, value in node["items"]:
            if not isinstance(key, (str, int)) or isinstance(key, bool):
                raise ValueError(f"dict key {key!r} is neither a str nor an int")
            decoded[key] = _decode(value, tensors)
        return decoded
    raise ValueError(f"unknown node {mark!r}")


# -- bytes ----------------------------------------------------------------------------


def dumps(tree: dict[str, Any], kind: str) -> bytes:
    """The safetensors bytes of ``tree`` (nested dicts, lists, tuples, scalars, strings,
    tensors and numeric numpy arrays)."""
    from safetensors.torch import save

    if kind not in KINDS:
        raise ValueError(f"unknown artefact kind {kind!r}")
    tensors: dict[str, torch.Tensor] = {}
    tree_json = json.dumps(_encode(tree, "", tensors), separators=(",", ":"))
    metadata = {_META_KIND: kind, _META_FORMAT: FORMAT_VERSION, _META_TREE: tree_json}
    first = save(tensors, metadata=metadata)
    metadata[_META_DIGEST] = _digest(tree_json, first[_data_offset(first):])
    return save(tensors, metadata=metadata)


def loads(data: bytes, source: str) -> tuple[str, dict[str, Any]]:
    """``(kind, tree)`` of a file's bytes; :class:`InputError` for anything that is not
    an intact planargait file (a damaged one, another format, a pickle)."""
    from safetensors.torch import load

    if data.startswith(LEGACY_CHECKPOINT_MAGIC):
        raise _legacy(source, "checkpoint")
    try:
        metadata, offset = _metadata(data, source)
    except InputError:
        if data[:4] == b"PK\x03\x04" or data[:1] == b"\x80":  # torch.save's zip, or a bare pickle
            raise _legacy(source, "policy file") from None
        raise
    tree_json = metadata.get(_META_TREE)
    if metadata.get(_META_KIND) not in KINDS or not isinstance(tree_json, str):
        raise InputError(f"{source}: a safetensors file, but not a planargait policy or checkpoint")
    if metadata.get(_META_FORMAT) != FORMAT_VERSION:
        raise InputError(f"{source}: planargait file format {metadata.get(_META_FORMAT)!r}, this version reads "
                         f"{FORMAT_VERSION!r}; upgrade planargait")
    if metadata.get(_META_DIGEST) != _digest(tree_json, data[offset:]):
        raise InputError(f"{source}: file is damaged (checksum mismatch, e.g. a partial write or a copy cut short)")
    try:
        tensors = load(data)
        tree = _decode(json.loads(tree_json), tensors)
    except Exception as error:  # safetensors' own error type, or a tree that does not fit its tensors
        raise InputError(f"{source}: damaged planargait file ({type(error).__name__}); train or copy it again") from None
    if not isinstance(tree, dict):
        raise InputError(f"{source}: damaged planargait file (its state is not a table)")
    return metadata[_META_KIND], tree


def _legacy(source: str, what: str) -> LegacyFormatError:
    return LegacyFormatError(
        f"{source}: a {what} in the pickle format of planargait < 0.2, which could run code when opened; "
        f"if you trust where it came from, convert it: planargait convert {source} NEW --trust-pickle")


def _data_offset(data: bytes) -> int:
    return 8 + int.from_bytes(data[:8], "little")


def _metadata(data: bytes, source: str) -> tuple[dict[str, Any], int]:
    not_ours = f"{source}: not a planargait policy or checkpoint (not a safetensors file); give a policy.safetensors, " \
               "a checkpoint or a run folder"
    if len(data) < 9:
        raise InputError(not_ours)
    offset = _data_offset(data)
    plausible = data[8:9] == b"{" and offset - 8 <= _MAX_HEADER_BYTES
    cut_short = f"{source}: file is damaged (cut short, e.g. a partial write or an interrupted copy)"
    if offset > len(data):
        raise InputError(cut_short if plausible else not_ours)
    try:
        header = json.loads(data[8:offset])
    except (ValueError, RecursionError):
        raise InputError(cut_short if plausible else not_ours) from None
    metadata = header.get("__metadata__") if isinstance(header, dict) else None
    if not isinstance(metadata, dict):
        raise InputError(f"{source}: a safetensors file, but not a planargait policy or checkpoint")
    return metadata, offset


def _digest(tree_json: str, tensor_bytes: bytes) -> str:
    hasher = hashlib.sha256(tree_json.encode())
    hasher.update(tensor_bytes)
    return hasher.hexdigest()


# -- files ----------------------------------------------------------------------------


def write(path: str | Path, tree: dict[str, Any], kind: str) -> Path:
    """Write ``tree`` to ``path`` atomically (a kill leaves the old file or the new, whole)."""
    path = Path(path)
    data = dumps(tree, kind)
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return path


def read(path: str | Path, kind: str | None = None) -> tuple[str, dict[str, Any]]:
    """``(kind, tree)`` of the file at ``path``; with ``kind``, any other kind is refused."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise InputError(f"{path}: cannot be read ({error.strerror}); check the path") from None
    found, tree = loads(data, str(path))
    if kind is not None and found != kind:
        raise InputError(f"{path}: a planargait {found}, not a {kind}")
    return found, tree


# -- policies ---------------------------------------------------------------------------

POLICY_FORMAT = "planargait-policy-2"


def policy_payload(algo: str, obs_dim: int, act_dim: int, config: dict[str, Any], policy_state: dict[str, Any],
                   obs_rms: dict[str, Any] | None) -> dict[str, Any]:
    """What a policy file holds: the actor's parameters (REINFORCE's Gaussian policy, or the
    whole SB3 policy module), the observation normaliser's statistics, and the training config
    from which the network is rebuilt."""
    return {"format": POLICY_FORMAT, "algo": algo, "obs_dim": int(obs_dim), "act_dim": int(act_dim),
            "config": config, "policy": policy_state, "obs_rms": obs_rms}


def checkpoint_policy_payload(state: dict[str, Any]) -> dict[str, Any]:
    """The policy-file payload of a training checkpoint."""
    if state["algo"] == "reinforce":
        policy_state, rms = state["learner"]["policy"], state["learner"].get("obs_rms")
    else:
        policy_state, rms = state["sb3"]["parameters"]["policy"], policy_obs_stats(state.get("vec_normalize"))
    return policy_payload(state["algo"], state["obs_dim"], state["act_dim"], state["config"], policy_state, rms)


def policy_obs_stats(normalizer: dict[str, Any] | None) -> dict[str, Any] | None:
    """What a policy needs of a VecNormalize state (``sb3.normalizer_state``): mean, var, epsilon, clip."""
    if normalizer is None:
        return None
    return {"mean": normalizer["obs_rms"]["mean"], "var": normalizer["obs_rms"]["var"],
            "epsilon": normalizer["epsilon"], "clip_obs": normalizer["clip_obs"]}


def write_policy(path: str | Path, payload: dict[str, Any]) -> Path:
    return write(path, payload, POLICY_KIND)


def read_policy_payload(path: str | Path) -> dict[str, Any]:
    """The policy payload of a policy file or of a checkpoint (either kind is taken)."""
    kind, tree = read(path)
    try:
        payload = checkpoint_policy_payload(tree) if kind == CHECKPOINT_KIND else tree
    except (KeyError, TypeError) as error:
        raise InputError(f"{path}: damaged planargait checkpoint (no {error}); train or copy it again") from None
    if payload.get("format") != POLICY_FORMAT:
        raise InputError(f"{path}: not a planargait policy file (format {payload.get('format')!r})")
    return payload
