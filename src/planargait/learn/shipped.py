"""Trained walkers shipped inside the package, loadable by name (``"proposed-ppo"``).

Each is a folder ``planargait/data/policies/<name>/`` laid out like a run folder:
``policy.safetensors`` (data only), ``config.toml`` and ``metrics.csv`` of its training, and the
``gait.json`` / ``evaluation.json`` of its evaluation (5 episodes, seeds 0-4).
``scripts/ship_policy.py`` makes one from a run.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from planargait.errors import InputError, unknown_name


def shipped_root() -> Path:
    return Path(str(resources.files("planargait") / "data" / "policies"))


def shipped_names() -> list[str]:
    root = shipped_root()
    if not root.is_dir():
        return []
    from planargait.layout import RunLayout

    return sorted(p.name for p in root.iterdir() if RunLayout(p).policy.is_file())


def looks_like_name(text: str) -> bool:
    return "/" not in text and "\\" not in text and not text.endswith((".pt", ".safetensors", ".npz", ".toml")) and not Path(text).exists()


def resolve_policy_source(path_or_name: str | Path) -> Path:
    """A path as given, or the folder of a shipped walker named ``path_or_name``."""
    text = str(path_or_name)
    if not looks_like_name(text):
        return Path(path_or_name)
    names = shipped_names()
    if text in names:
        return shipped_root() / text
    if not names:
        raise InputError(f"{text}: no such policy file or run folder, and no walkers are shipped in this install")
    raise unknown_name("shipped walker (or no such policy file or run folder)", text, names)
