"""Load any supported gait file into a :class:`GaitRecording`."""

from __future__ import annotations

from pathlib import Path

from planargait.errors import InputError
from planargait.gait.c3d import read_c3d
from planargait.gait.events import DEFAULT_MIN_HOLD_STEPS
from planargait.gait.markers import MarkerOptions, recording_from_markers
from planargait.gait.recording import GaitRecording
from planargait.gait.trajectory import load_trajectory, recording_from_trajectory
from planargait.gait.trc import read_trc

SUPPORTED_SUFFIXES = (".trc", ".c3d", ".npz")


def load_recording(
    path: str | Path,
    marker_options: MarkerOptions | None = None,
    min_hold_steps: int = DEFAULT_MIN_HOLD_STEPS,
) -> GaitRecording:
    """Read a ``.trc`` or ``.c3d`` marker file or a ``trajectory.npz`` (chosen by suffix)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUPPORTED_SUFFIXES:
        raise InputError(
            f"{path}: unknown file type {path.suffix or '(none)'!r}; give a .trc or .c3d marker file or a trajectory.npz"
        )
    if suffix == ".trc":
        return recording_from_markers(read_trc(path), marker_options)
    if suffix == ".c3d":
        return recording_from_markers(read_c3d(path), marker_options)
    return recording_from_trajectory(load_trajectory(path), source=str(path), min_hold_steps=min_hold_steps)
