"""Kinematic likeness: how human the joints move, not only the events (SPEC 2.6).

Per leg, every complete cycle (heel strike to the next heel strike of that leg,
or the report's cycle basis) of the thigh, shank and foot elevation angles is
resampled linearly to 101 points (0-100 % of the cycle, the next strike's sample
included as 100 %) and the cycles are averaged: the cycle-mean waveform. Against
a reference waveform (:class:`KinematicReference`, by default the bundled human
trials) each segment gets the RMS difference (deg) and Pearson r of the two
101-point curves.

Joint angles from elevation angles (deg):

- knee flexion = thigh - shank elevation (+ = flexed; 0 with the leg straight);
  its peak over the cycle (swing) and its peak in the first 15 % (loading);
- ankle angle = foot - shank elevation - 90 (+ = dorsiflexion; 0 with the
  heel-toe line at right angles to the shank), taken at each toe off;
- hip range = peak-to-peak of the cycle-mean thigh elevation;
- the angle between a leg's plane normal u3 and the reference u3.

Torso pitch (deg, + = leaning forward) comes from the simulator, or for marker
data from a trunk marker above the sacrum; it is null where the data has neither.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planargait.gait.angles import SEGMENT_NAMES

WAVEFORM_POINTS = 101
LOADING_FRACTION = 0.15
_MIN_CYCLE_SAMPLES = 3


def knee_flexion_deg(elevation_deg: np.ndarray) -> np.ndarray:
    """Knee flexion (+ = flexed) from ``(..., 3)`` thigh, shank, foot elevation angles."""
    elevation = np.asarray(elevation_deg, dtype=float)
    return elevation[..., 0] - elevation[..., 1]


def ankle_angle_deg(elevation_deg: np.ndarray) -> np.ndarray:
    """Ankle angle (+ = dorsiflexion) from ``(..., 3)`` elevation angles: foot - shank - 90."""
    elevation = np.asarray(elevation_deg, dtype=float)
    return elevation[..., 2] - elevation[..., 1] - 90.0


def cycle_waveforms(angles: np.ndarray, spans: list[tuple[int, int]], points: int = WAVEFORM_POINTS) -> np.ndarray:
    """Every usable cycle of ``angles`` (T, K) resampled to ``points`` samples: ``(C, points, K)``.

    A span ``(start, end)`` runs from one strike to the next (end exclusive); the
    sample at ``end`` (the next strike) is 100 % of the cycle when the record has
    it. Cycles with a NaN sample or fewer than 3 samples are left out.
    """
    angles = np.asarray(angles, dtype=float)
    if angles.ndim == 1:
        angles = angles[:, None]
    target = np.linspace(0.0, 1.0, points)
    waveforms = []
    for start, end in spans:
        cycle = angles[start : min(end + 1, angles.shape[0])]
        if cycle.shape[0] < _MIN_CYCLE_SAMPLES or not np.isfinite(cycle).all():
            continue
        source = np.linspace(0.0, 1.0, cycle.shape[0])
        waveforms.append(np.stack([np.interp(target, source, cycle[:, k]) for k in range(cycle.shape[1])], axis=1))
    return np.stack(waveforms) if waveforms else np.empty((0, points, angles.shape[1]))


def waveform_rms_deg(waveform: np.ndarray, reference: np.ndarray) -> float:
    """RMS difference of two curves sampled at the same points."""
    return float(np.sqrt(np.mean((np.asarray(waveform) - np.asarray(reference)) ** 2)))


def waveform_r(waveform: np.ndarray, reference: np.ndarray) -> float | None:
    """Pearson r of two curves; None when either is flat."""
    a = np.asarray(waveform, dtype=float) - np.mean(waveform)
    b = np.asarray(reference, dtype=float) - np.mean(reference)
    denominator = float(np.sqrt((a * a).sum() * (b * b).sum()))
    return float((a * b).sum() / denominator) if denominator > 1e-12 else None


def angle_between_normals_deg(u3: np.ndarray | list[float], reference_u3: np.ndarray | list[float]) -> float:
    """Angle (deg, 0-90) between two plane normals; a normal and its negative are the same plane."""
    a = np.asarray(u3, dtype=float)
    b = np.asarray(reference_u3, dtype=float)
    cosine = abs(float(a @ b)) / float(np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.degrees(np.arccos(min(cosine, 1.0))))


@dataclass(frozen=True)
class NormativeRange:
    """A published range for one measure, with its source."""

    low: float
    high: float
    source: str


@dataclass(frozen=True)
class KinematicReference:
    """The waveform and the scalar measures that a gait is compared against.

    ``mean_deg`` and ``sd_deg`` are (101, 3): thigh, shank, foot elevation per
    point of the cycle, over ``cycles`` cycles; ``knee_sd_deg`` (101,) the sd of
    knee flexion (its mean is thigh - shank of ``mean_deg``). ``measures`` holds the reference's
    own value (mean, sd) of each scalar measure; ``normative`` published ranges.
    """

    name: str
    mean_deg: np.ndarray
    sd_deg: np.ndarray
    knee_sd_deg: np.ndarray
    u3: np.ndarray
    cycles: int
    measures: dict[str, tuple[float, float]]
    normative: dict[str, NormativeRange] = field(default_factory=dict)
    attribution: str | None = None


def cycle_measures(waveforms: np.ndarray) -> dict[str, np.ndarray]:
    """Knee peak, knee at loading and hip range of each cycle waveform ``(C, 101, 3)``."""
    knee = knee_flexion_deg(waveforms)
    loading = knee[:, : int(round(LOADING_FRACTION * (waveforms.shape[1] - 1))) + 1]
    return {
        "knee_peak_deg": knee.max(axis=1),
        "knee_loading_deg": loading.max(axis=1),
        "hip_range_deg": np.ptp(waveforms[:, :, 0], axis=1),
    }


def leg_kinematics(
    elevation_deg: np.ndarray,
    spans: list[tuple[int, int]],
    toe_off: np.ndarray,
    u3: list[float] | None,
    reference: KinematicReference | None,
) -> dict:
    """The kinematic measures of one leg (keys as in ``gait.json``; None where they cannot be had).

    Args:
        elevation_deg: (T, 3) elevation angles of the leg.
        spans: its cycles (start, end), end exclusive.
        toe_off: (T,) bool toe-off events.
        u3: the leg's plane normal, or None.
        reference: what to compare against, or None for the measures alone.
    """
    waveforms = cycle_waveforms(elevation_deg, spans)
    toe_off_ankle = ankle_angle_deg(elevation_deg[np.asarray(toe_off, dtype=bool)])
    toe_off_ankle = toe_off_ankle[np.isfinite(toe_off_ankle)]
    result: dict = {
        "kinematic_cycles": int(waveforms.shape[0]),
        "waveform_deg": None,
        "waveform_rms_deg": None,
        "waveform_r": None,
        "knee_peak_deg": None,
        "knee_loading_deg": None,
        "hip_range_deg": None,
        "ankle_toe_off_deg": float(toe_off_ankle.mean()) if toe_off_ankle.size else None,
        "u3_reference_angle_deg": None,
    }
    if reference is not None and u3 is not None:
        result["u3_reference_angle_deg"] = angle_between_normals_deg(u3, reference.u3)
    if not waveforms.shape[0]:
        return result
    mean = waveforms.mean(axis=0)
    scalars = cycle_measures(mean[None])
    result.update(
        waveform_deg={name: mean[:, k].tolist() for k, name in enumerate(SEGMENT_NAMES)},
        knee_peak_deg=float(scalars["knee_peak_deg"][0]),
        knee_loading_deg=float(scalars["knee_loading_deg"][0]),
        hip_range_deg=float(scalars["hip_range_deg"][0]),
    )
    if reference is not None:
        result["waveform_rms_deg"] = {
            name: waveform_rms_deg(mean[:, k], reference.mean_deg[:, k]) for k, name in enumerate(SEGMENT_NAMES)
        }
        result["waveform_r"] = {
            name: waveform_r(mean[:, k], reference.mean_deg[:, k]) for k, name in enumerate(SEGMENT_NAMES)
        }
    return result


def torso_pitch_summary(torso_pitch_deg: np.ndarray | None) -> dict[str, float | None]:
    """Mean, min, max and range (max - min) of the torso pitch over the record."""
    keys = ("torso_pitch_mean_deg", "torso_pitch_min_deg", "torso_pitch_max_deg", "torso_pitch_range_deg")
    if torso_pitch_deg is None:
        return dict.fromkeys(keys)
    pitch = np.asarray(torso_pitch_deg, dtype=float)
    pitch = pitch[np.isfinite(pitch)]
    if not pitch.size:
        return dict.fromkeys(keys)
    low, high = float(pitch.min()), float(pitch.max())
    return dict(zip(keys, (float(pitch.mean()), low, high, high - low)))
