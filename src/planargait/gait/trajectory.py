"""The ``trajectory.npz`` file of an evaluation episode (SPEC 4).

Per control step t (T steps, 2 legs): ``t`` (T,), ``elevation`` (T,2,3) deg,
``points`` (T,2,5,3) world positions of hip, knee, ankle, heel, toe,
``contact`` (T,2) bool, ``contact_s_min`` and ``contact_s_max`` (T,2) (NaN
without contact), ``heel_strike``, ``toe_off``, ``touchdown``, ``liftoff`` (T,2)
bool, ``torso_xyz`` (T,3), ``torso_pitch`` (T,) rad (+ = leaning forward), ``joint_angles`` (T,6) rad,
``joint_speeds`` (T,6), ``torques`` (T,6) N m, ``actions`` (T,6),
``reward_terms`` (T,K) with ``reward_names`` (K,). planargait adds ``qpos`` and
``qvel`` (T,9), the walker's generalized coordinates (root x, z, pitch, six
joints) from which any step can be shown again, and the scalars ``dt`` (s),
``mass_kg`` and ``terminated`` (the episode ended in a fall).

Only ``t`` and ``elevation`` are required to analyse a file, plus either the
raw contact (``contact``, ``contact_s_min``, ``contact_s_max``; events are then
detected again with the analysis' debounce) or the stored event arrays.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from planargait.atomic import atomic_path
from planargait.errors import DegenerateDataError, InputError
from planargait.gait.events import DEFAULT_MIN_HOLD_STEPS, detect_contact_events
from planargait.gait.recording import GaitRecording

# key -> shape with "T" for the step axis and "K" for the reward terms.
TRAJECTORY_SHAPES: dict[str, tuple] = {
    "t": ("T",),
    "elevation": ("T", 2, 3),
    "points": ("T", 2, 5, 3),
    "contact": ("T", 2),
    "contact_s_min": ("T", 2),
    "contact_s_max": ("T", 2),
    "heel_strike": ("T", 2),
    "toe_off": ("T", 2),
    "touchdown": ("T", 2),
    "liftoff": ("T", 2),
    "torso_xyz": ("T", 3),
    "torso_pitch": ("T",),
    "joint_angles": ("T", 6),
    "joint_speeds": ("T", 6),
    "qpos": ("T", 9),
    "qvel": ("T", 9),
    "torques": ("T", 6),
    "actions": ("T", 6),
    "reward_terms": ("T", "K"),
    "reward_names": ("K",),
    "dt": (),
    "mass_kg": (),
    "terminated": (),
    "engine": (),
}
REQUIRED_KEYS = ("t", "elevation")
RAW_CONTACT_KEYS = ("contact", "contact_s_min", "contact_s_max")
EVENT_KEYS = ("heel_strike", "toe_off", "touchdown", "liftoff")


def save_trajectory(path: str | Path, arrays: dict[str, np.ndarray]) -> Path:
    """Validate ``arrays`` and write them to ``path`` atomically (compressed npz)."""
    checked = validate_trajectory(arrays, source=str(path))
    target = Path(path)
    with atomic_path(target, suffix=".npz") as tmp:
        with open(tmp, "wb") as handle:
            np.savez_compressed(handle, **checked)
    return target


def load_trajectory(path: str | Path) -> dict[str, np.ndarray]:
    """Read and validate a ``trajectory.npz``.

    Raises:
        InputError: missing, truncated or not an npz file, or arrays of the
            wrong shape; the message names the key.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file; check the path")
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {key: archive[key] for key in archive.files}
    except ValueError as error:
        if str(error).startswith("Object arrays"):
            raise InputError(f"{path}: holds object arrays (pickled Python objects, which could run code), and "
                             "planargait reads only numeric and text arrays; save the trajectory without dtype=object") from None
        raise InputError(
            f"{path}: not a readable .npz file ({type(error).__name__}); it may be truncated, record it again"
        ) from None
    except (zipfile.BadZipFile, EOFError, OSError) as error:
        raise InputError(
            f"{path}: not a readable .npz file ({type(error).__name__}); it may be truncated, record it again"
        ) from None
    return validate_trajectory(arrays, source=str(path))


def validate_trajectory(arrays: dict[str, np.ndarray], source: str = "trajectory") -> dict[str, np.ndarray]:
    """Check the keys and shapes of a trajectory; returns the arrays as numpy arrays."""
    missing = [key for key in REQUIRED_KEYS if key not in arrays]
    if missing:
        raise InputError(f"{source}: missing array {missing[0]!r}; a trajectory needs {', '.join(REQUIRED_KEYS)}")
    checked = {key: np.asarray(value) for key, value in arrays.items()}
    steps = checked["t"].shape[0] if checked["t"].ndim == 1 else -1
    if steps < 1:
        raise InputError(f"{source}: array 't' must be a non-empty 1-D array of times, got shape {checked['t'].shape}")
    names = checked.get("reward_names")
    terms = names.shape[0] if names is not None and names.ndim == 1 else None
    for key, value in checked.items():
        expected = TRAJECTORY_SHAPES.get(key)
        if expected is None:
            continue
        shape = tuple(steps if s == "T" else (terms if s == "K" else s) for s in expected)
        if value.shape != shape and not (None in shape and len(value.shape) == len(shape)):
            raise InputError(f"{source}: array {key!r} has shape {value.shape}, expected {shape}")
        if key in ("t", "elevation") and not np.issubdtype(value.dtype, np.number):
            raise InputError(f"{source}: array {key!r} must be numeric, got {value.dtype}")
    if not np.isfinite(checked["t"].astype(float)).all():
        raise InputError(f"{source}: array 't' has NaN or Inf; times must be finite")
    has_raw = all(key in checked for key in RAW_CONTACT_KEYS)
    has_events = all(key in checked for key in ("heel_strike", "toe_off"))
    if not (has_raw or has_events):
        raise InputError(
            f"{source}: no gait events: give {', '.join(RAW_CONTACT_KEYS)} or {', '.join(EVENT_KEYS)}"
        )
    return checked


def recording_from_trajectory(
    arrays: dict[str, np.ndarray],
    source: str = "trajectory.npz",
    min_hold_steps: int = DEFAULT_MIN_HOLD_STEPS,
) -> GaitRecording:
    """A :class:`GaitRecording` of a validated trajectory.

    With raw contact arrays, events are detected again with ``min_hold_steps``
    (so the analysis' debounce applies); otherwise the stored events are used.
    """
    notes: list[str] = []
    elevation = arrays["elevation"].astype(float)
    if not np.isfinite(elevation).all(axis=(1, 2)).any():
        raise DegenerateDataError(f"{source}: every elevation sample has NaN; the trajectory holds no usable angles")
    if all(key in arrays for key in RAW_CONTACT_KEYS):
        events = detect_contact_events(
            arrays["contact"], arrays["contact_s_min"], arrays["contact_s_max"], min_hold_steps
        )
        notes.append(f"events detected from foot contact, debounce {min_hold_steps} steps")
        contact, touchdown, liftoff = events.contact, events.touchdown, events.liftoff
        heel_strike, toe_off = events.heel_strike, events.toe_off
        flat, toe_strike = events.flat_foot_strike, events.toe_strike
    else:
        notes.append("events as stored in the file (no raw contact to detect them from)")
        heel_strike = arrays["heel_strike"].astype(bool)
        toe_off = arrays["toe_off"].astype(bool)
        touchdown = arrays["touchdown"].astype(bool) if "touchdown" in arrays else None
        liftoff = arrays["liftoff"].astype(bool) if "liftoff" in arrays else None
        contact = arrays["contact"].astype(bool) if "contact" in arrays else None
        flat = toe_strike = None
    return GaitRecording(
        source=source,
        kind="simulation",
        t_s=arrays["t"].astype(float),
        elevation_deg=elevation,
        heel_strike=heel_strike,
        toe_off=toe_off,
        touchdown=touchdown,
        liftoff=liftoff,
        flat_foot_strike=flat,
        toe_strike=toe_strike,
        contact=contact,
        points_m=_optional(arrays, "points"),
        torso_xyz_m=_optional(arrays, "torso_xyz"),
        torso_pitch_deg=np.degrees(arrays["torso_pitch"].astype(float)) if "torso_pitch" in arrays else None,
        joint_speeds=_optional(arrays, "joint_speeds"),
        torques=_optional(arrays, "torques"),
        mass_kg=float(arrays["mass_kg"]) if "mass_kg" in arrays else None,
        fell=bool(arrays["terminated"]) if "terminated" in arrays else None,
        engine=str(arrays["engine"]) if "engine" in arrays else None,
        notes=notes,
    )


def _optional(arrays: dict[str, np.ndarray], key: str) -> np.ndarray | None:
    return arrays[key].astype(float) if key in arrays else None
