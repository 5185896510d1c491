"""Motion-capture markers to a :class:`GaitRecording`.

Segment end points come from markers: thigh = hip -> knee, shank = knee ->
ankle, foot = heel -> toe (SPEC 2.1). The defaults fit the bundled trials
(``L.GTR``, ``L.Knee``, ``L.Ankle``, ``L.Heel``, ``L.MT5`` and the ``R.`` ones;
sacrum = mean of ``L.PSIS`` and ``R.PSIS``); any of them can be overridden.
Torso pitch (+ = leaning forward) is the elevation of the line from the sacrum up
to a trunk marker (``C7`` by default) from the upward vertical; a file without
that marker has no torso pitch, unless ``trunk`` is mapped to a marker it has.
Short gaps (at most ``max_gap_frames``) are filled by linear interpolation;
longer ones stay NaN and those samples are left out of the measures.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from planargait.errors import DegenerateDataError, InputError, unknown_name
from planargait.gait.angles import LEG_NAMES, POINT_NAMES, elevation_angles_deg
from planargait.gait.events import zeni_events
from planargait.gait.recording import GaitRecording
from planargait.gait.trc import MarkerData

_SIDE_PREFIX = {"left": "L.", "right": "R."}
_DEFAULT_SUFFIX = {"hip": "GTR", "knee": "Knee", "ankle": "Ankle", "heel": "Heel", "toe": "MT5"}
AXES = ("X", "Y", "Z")
DEFAULT_TRUNK_MARKER = "C7"


def default_marker_map() -> dict[str, str]:
    """The marker names of the bundled trials, keyed ``"<leg>.<point>"`` and ``"sacrum"``."""
    names = {
        f"{leg}.{point}": _SIDE_PREFIX[leg] + _DEFAULT_SUFFIX[point]
        for leg in LEG_NAMES
        for point in POINT_NAMES
    }
    names["sacrum"] = "L.PSIS,R.PSIS"
    names["trunk"] = DEFAULT_TRUNK_MARKER
    return names


@dataclass
class MarkerOptions:
    """How markers become segment end points and events.

    Attributes:
        marker_map: overrides of :func:`default_marker_map`; ``"sacrum"`` may
            name several markers separated by commas (their mean is used).
        up_axis: the file's vertical axis, or ``"auto"``: the format's usual one
            (OpenSim TRC: Y; C3D: Z).
        forward_axis: ``"auto"`` (the horizontal axis along which the sacrum
            moves most, with its sign) or a signed axis such as ``"+X"``, ``"-Z"``.
        max_gap_frames: longest gap filled by linear interpolation.
        min_stride_s: shortest interval between two Zeni events of one kind.
    """

    marker_map: Mapping[str, str] = field(default_factory=dict)
    up_axis: str = "auto"
    forward_axis: str = "auto"
    max_gap_frames: int = 10
    min_stride_s: float = 0.5


def recording_from_markers(data: MarkerData, options: MarkerOptions | None = None) -> GaitRecording:
    """Elevation angles and Zeni events of both legs from marker data."""
    options = options or MarkerOptions()
    names = _resolve_names(options.marker_map)
    notes: list[str] = []
    points = np.stack(
        [np.stack([_marker(data, names[f"{leg}.{p}"]) for p in POINT_NAMES], axis=1) for leg in LEG_NAMES],
        axis=1,
    )  # (T, 2, 5, 3) in file axes
    sacrum = _mean_of_markers(data, names["sacrum"]) if _any_finite(data, names["sacrum"]) else None
    if sacrum is None:
        raise InputError(
            f"{data.source}: sacrum markers {names['sacrum']!r} have no data; "
            "set another with --marker sacrum=NAME[,NAME]"
        )
    points, filled = _fill_gaps(points, options.max_gap_frames)
    sacrum, _ = _fill_gaps(sacrum, options.max_gap_frames)
    if filled:
        notes.append(f"{filled} missing marker samples filled by linear interpolation (gaps <= {options.max_gap_frames} frames)")
    rotation = _to_walker_axes(sacrum, options, data.source, notes, data.up_axis_hint)
    points = points @ rotation.T
    sacrum = sacrum @ rotation.T
    torso_pitch = _torso_pitch_deg(data, names["trunk"], "trunk" in options.marker_map, sacrum, rotation,
                                   options.max_gap_frames, notes)
    elevation = elevation_angles_deg(points)
    if not np.isfinite(elevation).all(axis=(1, 2)).any():
        raise DegenerateDataError(f"{data.source}: no sample has all elevation angles; check the marker names")
    heel_strike = np.zeros((data.t_s.shape[0], 2), dtype=bool)
    toe_off = np.zeros_like(heel_strike)
    for leg in range(2):
        heel_strike[:, leg], toe_off[:, leg] = zeni_events(
            points[:, leg, 3, 0], points[:, leg, 4, 0], sacrum[:, 0], data.rate_hz, options.min_stride_s
        )
    notes.append("gait events from marker data by the Zeni et al. (2008) method")
    return GaitRecording(
        source=data.source,
        kind="markers",
        t_s=data.t_s - data.t_s[0],
        elevation_deg=elevation,
        heel_strike=heel_strike,
        toe_off=toe_off,
        points_m=points,
        torso_xyz_m=sacrum,
        torso_pitch_deg=torso_pitch,
        fell=False,
        notes=notes,
    )


def _torso_pitch_deg(
    data: MarkerData, trunk: str, mapped: bool, sacrum: np.ndarray, rotation: np.ndarray, max_gap: int,
    notes: list[str],
) -> np.ndarray | None:
    """Pitch of the sacrum -> trunk-marker line (walker axes), or None when the file lacks the marker."""
    if trunk not in data.markers:
        if mapped:
            _marker(data, trunk)  # names the missing marker and the fix
        return None
    top, _ = _fill_gaps(data.markers[trunk], max_gap)
    top = top @ rotation.T
    notes.append(f"torso pitch from the sacrum -> {trunk} line")
    return np.degrees(np.arctan2(top[:, 0] - sacrum[:, 0], top[:, 2] - sacrum[:, 2]))


def _resolve_names(overrides: Mapping[str, str]) -> dict[str, str]:
    names = default_marker_map()
    for key, value in overrides.items():
        if key not in names:
            raise unknown_name("marker key", key, list(names))
        if not str(value).strip():
            raise InputError(f"marker key {key!r} has an empty name; give a marker name from the file")
        names[key] = str(value).strip()
    return names


def _marker(data: MarkerData, name: str) -> np.ndarray:
    if name not in data.markers:
        available = ", ".join(sorted(data.markers)) or "none"
        raise InputError(
            f"{data.source}: marker {name!r} not in the file (it has: {available}); "
            "map it with --marker KEY=NAME"
        )
    return data.markers[name]


def _mean_of_markers(data: MarkerData, names: str) -> np.ndarray:
    """Mean position of several markers per frame, over those present (NaN where none is)."""
    stack = np.stack([_marker(data, name) for name in names.split(",")])
    present = np.isfinite(stack)
    counts = present.sum(axis=0)
    total = np.where(present, stack, 0.0).sum(axis=0)
    return np.where(counts > 0, total / np.maximum(counts, 1), np.nan)


def _any_finite(data: MarkerData, names: str) -> bool:
    return any(np.isfinite(_marker(data, name)).any() for name in names.split(","))


def _fill_gaps(values: np.ndarray, max_gap: int) -> tuple[np.ndarray, int]:
    """Linearly interpolate NaN runs of at most ``max_gap`` samples along axis 0."""
    flat = values.reshape(values.shape[0], -1).copy()
    filled = 0
    index = np.arange(flat.shape[0])
    for column in range(flat.shape[1]):
        series = flat[:, column]
        missing = ~np.isfinite(series)
        if not missing.any() or missing.all():
            continue
        run_id = np.cumsum(~missing)
        for run in np.unique(run_id[missing]):
            gap = np.flatnonzero(missing & (run_id == run))
            inside = gap[0] > 0 and gap[-1] < flat.shape[0] - 1
            if inside and gap.size <= max_gap:
                good = ~missing
                series[gap] = np.interp(index[gap], index[good], series[good])
                filled += gap.size
    return flat.reshape(values.shape), filled


def _to_walker_axes(
    sacrum: np.ndarray, options: MarkerOptions, source: str, notes: list[str], up_axis_hint: str = "Y"
) -> np.ndarray:
    """Rotation (3, 3) from file axes to (forward, lateral, up)."""
    up = options.up_axis.strip().upper()
    if up == "AUTO":
        up = up_axis_hint
        notes.append(f"vertical axis {up}, the usual one of the format (set another with --up-axis)")
    if up not in AXES:
        raise unknown_name("up axis", options.up_axis, ("auto", *AXES))
    up_index = AXES.index(up)
    horizontal = [i for i in range(3) if i != up_index]
    spec = options.forward_axis.strip().upper()
    if spec == "AUTO":
        finite = sacrum[np.isfinite(sacrum).all(axis=1)]
        if finite.shape[0] < 2:
            raise DegenerateDataError(f"{source}: the sacrum has fewer than 2 samples; cannot find the walking direction")
        displacement = finite[-1] - finite[0]
        forward_index = max(horizontal, key=lambda i: abs(displacement[i]))
        sign = 1.0 if displacement[forward_index] >= 0 else -1.0
        notes.append(f"walking direction found from the sacrum: {'+' if sign > 0 else '-'}{AXES[forward_index]}")
    else:
        valid = [s + a for a in AXES for s in "+-" if a != up]
        if spec.lstrip("+") in AXES and not spec.startswith("-"):
            spec = "+" + spec.lstrip("+")
        if spec not in valid:
            raise unknown_name("forward axis", options.forward_axis, ["auto", *valid])
        forward_index = AXES.index(spec[1])
        sign = 1.0 if spec[0] == "+" else -1.0
    lateral_index = next(i for i in horizontal if i != forward_index)
    rotation = np.zeros((3, 3))
    rotation[0, forward_index] = sign
    rotation[2, up_index] = 1.0
    # Lateral keeps the frame right-handed: lateral = up x forward.
    forward_vec, up_vec = rotation[0], rotation[2]
    rotation[1] = np.cross(up_vec, forward_vec)
    assert abs(rotation[1, lateral_index]) == 1.0
    return rotation
