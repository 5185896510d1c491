"""The gait report (SPEC 2.4), serialised as ``gait.json`` (SPEC 4).

Cycles are heel strike to next heel strike of the same leg. A leg that never
heel-strikes twice falls back to touchdown-to-touchdown cycles (simulation) and
the report says so in ``cycle_basis`` and ``notes``. With ``cycles="whole"``
(or ``require_cycles=False`` and no cycle at all) the whole record is analysed.

Definitions (beyond SPEC 2.3):

- ``eps_mean``: mean over cycles of each cycle's least-squares-plane residual,
  deg^2 (``eps_mean_rad2`` gives it in rad^2, the unit of the default reward).
- ``hs_spread_deg`` / ``to_spread_deg``: RMS distance, in the 3-D space of the
  three elevation angles, of the angles at each heel strike (toe off) from
  their mean; small means every step lands (leaves) the same way.
- step time of a leg: from the other leg's strike to this leg's strike; step
  length of a leg: forward distance from the other heel to this heel at this
  leg's strike; cadence = 60 / mean step time (steps per minute).
- duty factor: share of each cycle in stance (contact, or heel strike to toe
  off for marker data), averaged over cycles; above 0.5 means double support.
- cost of transport: sum |torque x joint speed| dt / (m g distance).
- kinematic likeness (SPEC 2.6, :mod:`planargait.gait.kinematics`): per leg the
  cycle-mean elevation waveforms and, against ``kinematic_reference`` (the bundled
  human trials unless told otherwise), their RMS difference and Pearson r per
  segment; knee peak and knee at loading, ankle at toe off, hip range, the angle of
  u3 from the reference's; torso pitch mean, min, max and range.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import MISSING, asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from planargait.atomic import atomic_write_text
from planargait.errors import DegenerateDataError, InputError, unknown_name
from planargait.gait.angles import LEG_NAMES
from planargait.gait.events import cycles_from_strikes
from planargait.gait.kinematics import KinematicReference, leg_kinematics, torso_pitch_summary
from planargait.gait.pca import MIN_TOTAL_VARIANCE_DEG2, pca
from planargait.gait.plane import DEG2_TO_RAD2
from planargait.gait.recording import GaitRecording

GRAVITY_MPS2 = 9.8
CYCLE_BASES = ("auto", "heel_strike", "touchdown", "whole")


@dataclass
class LegReport:
    """Per-leg part of the gait report; ``None`` where the data cannot tell."""

    pv: list[float] | None
    u3: list[float] | None
    u3t: float | None
    eps_mean: float | None
    cycles: int
    touchdowns: int | None
    liftoffs: int | None
    heel_strikes: int
    toe_offs: int
    flat_foot_strikes: int | None
    heel_strike_ratio: float | None
    toe_off_ratio: float | None
    flat_foot_ratio: float | None
    hs_spread_deg: float | None
    to_spread_deg: float | None
    # Beyond the SPEC 4 keys.
    cycle_basis: str = "heel_strike"
    eps_mean_rad2: float | None = None
    toe_strikes: int | None = None
    duty_factor: float | None = None
    step_time_s: float | None = None
    step_length_m: float | None = None
    samples: int = 0
    # Kinematic likeness (SPEC 2.6).
    kinematic_cycles: int = 0
    waveform_deg: dict[str, list[float]] | None = None
    waveform_rms_deg: dict[str, float] | None = None
    waveform_r: dict[str, float | None] | None = None
    knee_peak_deg: float | None = None
    knee_loading_deg: float | None = None
    ankle_toe_off_deg: float | None = None
    hip_range_deg: float | None = None
    u3_reference_angle_deg: float | None = None
    per_cycle: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class SymmetryReport:
    pv1_diff: float | None
    step_time_ratio: float | None
    step_length_ratio: float | None


@dataclass
class GaitReport:
    """Whole-gait report; :meth:`to_dict` gives exactly the ``gait.json`` object."""

    source: str
    steps: int
    duration_s: float
    fell: bool | None
    speed_mps: float | None
    distance_m: float | None
    cadence_spm: float | None
    cost_of_transport: float | None
    legs: dict[str, LegReport]
    symmetry: SymmetryReport
    kind: str = "simulation"
    step_length_m: float | None = None
    step_time_s: float | None = None
    duty_factor: float | None = None
    torso_pitch_mean_deg: float | None = None
    torso_pitch_min_deg: float | None = None
    torso_pitch_max_deg: float | None = None
    torso_pitch_range_deg: float | None = None
    kinematic_reference: str | None = None
    engine: str | None = None
    notes: list[str] = field(default_factory=list)
    # An aggregate over episodes only (planargait.evaluate.aggregate): left out of to_dict when None.
    episodes: int | None = None
    falls: int | None = None
    fall_rate: float | None = None
    spread: GaitReport | None = None

    def to_dict(self) -> dict[str, Any]:
        data = _json_safe(asdict(self))
        for key in _AGGREGATE_ONLY:
            if data.get(key) is None:
                data.pop(key, None)
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "gait report") -> GaitReport:
        """The report of a ``gait.json`` object (an episode's, an analysis' or an evaluation's aggregate).

        Keys it does not know (an aggregate's ``policy``, ``seeds``, ...) are left out; keys an older
        file lacks take their defaults, or None.

        Raises:
            InputError: ``data`` has no ``legs`` with ``left`` and ``right``.
        """
        legs = data.get("legs") if isinstance(data, Mapping) else None
        if not isinstance(legs, Mapping) or not all(isinstance(legs.get(name), Mapping) for name in LEG_NAMES):
            raise InputError(f"{source}: not a gait report (no 'legs' with 'left' and 'right'); "
                             "give a gait.json that planargait evaluate or analyze wrote")
        spread = data.get("spread")
        return _from_fields(cls, data, legs={name: _from_fields(LegReport, legs[name]) for name in LEG_NAMES},
                            symmetry=_from_fields(SymmetryReport, data.get("symmetry") or {}),
                            spread=cls.from_dict(spread, source) if isinstance(spread, Mapping) else None)

    @classmethod
    def load(cls, path: str | Path) -> GaitReport:
        """Read a ``gait.json``; InputError (one line) if it is missing, not JSON or not a gait report."""
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise InputError(f"{path}: no such file; give the gait.json of an evaluation or analysis") from None
        except (json.JSONDecodeError, UnicodeDecodeError):
            raise InputError(f"{path}: not valid JSON; evaluate or analyse again") from None
        return cls.from_dict(data, str(path))

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=False)

    def save(self, path: str | Path) -> Path:
        """Write ``gait.json`` atomically."""
        atomic_write_text(path, self.to_json() + "\n")
        return Path(path)


_AGGREGATE_ONLY = ("episodes", "falls", "fall_rate", "spread")


def _from_fields(kind, data: Mapping[str, Any], **given: Any):
    values = {}
    for item in fields(kind):
        if item.name in given:
            values[item.name] = given[item.name]
        elif item.name in data:
            values[item.name] = data[item.name]
        elif item.default is not MISSING:
            values[item.name] = item.default
        elif item.default_factory is not MISSING:
            values[item.name] = item.default_factory()
        else:
            values[item.name] = None
    return kind(**values)


def _json_safe(value: Any) -> Any:
    if isinstance(value, dict):
        return {key: _json_safe(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(item) for item in value]
    if isinstance(value, np.ndarray):
        return _json_safe(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def gait_report(
    recording: GaitRecording,
    cycles: str = "auto",
    require_cycles: bool = True,
    kinematic_reference: KinematicReference | str | None = "human",
) -> GaitReport:
    """Compute the gait report of a recording.

    Args:
        recording: the data.
        cycles: ``"auto"`` (heel-strike cycles, touchdown cycles for a leg without
            them), ``"heel_strike"``, ``"touchdown"`` or ``"whole"`` (the whole
            record as one stretch).
        require_cycles: raise when a leg has no complete cycle; otherwise that
            leg is analysed over the whole record and the report says so.
        kinematic_reference: what the waveforms are compared against: ``"human"``
            (the bundled trials), a :class:`KinematicReference`, or None (the
            kinematic measures without the comparison).

    Raises:
        DegenerateDataError: no complete cycle (with ``require_cycles``), or
            angles without variance.
    """
    if cycles not in CYCLE_BASES:
        raise unknown_name("cycle basis", cycles, CYCLE_BASES)
    if kinematic_reference == "human":
        from planargait.gait.reference import human_kinematic_reference

        kinematic_reference = human_kinematic_reference()
    elif isinstance(kinematic_reference, str):
        raise unknown_name("kinematic reference", kinematic_reference, ("human",))
    notes = list(recording.notes)
    strikes = np.zeros_like(recording.heel_strike)
    legs: dict[str, LegReport] = {}
    for leg, name in enumerate(LEG_NAMES):
        basis, leg_strikes = _cycle_strikes(recording, leg, cycles, require_cycles, notes)
        strikes[:, leg] = leg_strikes
        legs[name] = _leg_report(recording, leg, basis, leg_strikes, kinematic_reference)
    steps = _steps(recording, strikes)
    for leg, name in enumerate(LEG_NAMES):
        legs[name].step_time_s = _mean_or_none(steps["time"][leg])
        legs[name].step_length_m = _mean_or_none(steps["length"][leg])
    distance = _distance_m(recording)
    duration = recording.duration_s
    all_step_times = np.concatenate(steps["time"])
    step_time = _mean_or_none(all_step_times)
    all_lengths = np.concatenate(steps["length"])
    return GaitReport(
        source=recording.source,
        steps=recording.steps,
        duration_s=duration,
        fell=recording.fell,
        speed_mps=_speed_mps(recording, distance),
        distance_m=distance,
        cadence_spm=60.0 / step_time if step_time else None,
        cost_of_transport=_cost_of_transport(recording, distance),
        legs=legs,
        symmetry=SymmetryReport(
            pv1_diff=_abs_diff(legs["left"].pv, legs["right"].pv),
            step_time_ratio=_ratio(legs["left"].step_time_s, legs["right"].step_time_s),
            step_length_ratio=_ratio(legs["left"].step_length_m, legs["right"].step_length_m),
        ),
        kind=recording.kind,
        step_length_m=_mean_or_none(all_lengths),
        step_time_s=step_time,
        duty_factor=_mean_or_none([legs[n].duty_factor for n in LEG_NAMES if legs[n].duty_factor is not None]),
        **torso_pitch_summary(recording.torso_pitch_deg),
        kinematic_reference=kinematic_reference.name if kinematic_reference is not None else None,
        engine=recording.engine,
        notes=notes,
    )


def _cycle_strikes(
    recording: GaitRecording, leg: int, cycles: str, require_cycles: bool, notes: list[str]
) -> tuple[str, np.ndarray]:
    name = LEG_NAMES[leg]
    heel = recording.heel_strike[:, leg]
    touch = recording.touchdown[:, leg] if recording.touchdown is not None else None
    if cycles in ("auto", "heel_strike") and heel.sum() >= 2:
        return "heel_strike", heel
    if cycles in ("auto", "touchdown") and touch is not None and touch.sum() >= 2:
        if cycles == "auto":
            notes.append(f"{name} leg: fewer than two heel strikes; cycles run touchdown to touchdown")
        return "touchdown", touch
    if cycles != "whole" and require_cycles:
        kind = "touchdown" if cycles == "touchdown" else "heel strike"
        raise DegenerateDataError(
            f"{recording.source}: no complete gait cycle ({kind} to {kind}) in the {name} leg; "
            "record at least two strikes per leg, or analyse the whole record (--whole)"
        )
    if cycles != "whole":
        notes.append(f"{name} leg: no complete gait cycle; the whole record is analysed")
    return "whole", heel


def cycle_spans(recording: GaitRecording, leg: int, basis: str) -> list[tuple[int, int]]:
    """The ``(start, end)`` steps (end exclusive) analysed for ``leg`` on a cycle basis.

    ``basis`` is a leg's ``cycle_basis`` from the report: ``heel_strike``,
    ``touchdown`` or ``whole``.
    """
    if basis == "whole":
        return [(0, recording.steps)]
    strikes = recording.touchdown if basis == "touchdown" else recording.heel_strike
    if strikes is None:
        raise unknown_name("cycle basis for this recording", basis, ("heel_strike", "whole"))
    return cycles_from_strikes(strikes[:, leg])


def _leg_report(
    recording: GaitRecording, leg: int, basis: str, strikes: np.ndarray, reference: KinematicReference | None
) -> LegReport:
    angles = recording.elevation_deg[:, leg]
    spans = cycle_spans(recording, leg, basis)
    pooled = np.concatenate([angles[a:b] for a, b in spans])
    pooled_pca = pca(pooled)
    per_cycle = _cycle_metrics(recording, angles, leg, spans)
    eps_values = [c["eps_deg2"] for c in per_cycle if c["eps_deg2"] is not None]
    eps_mean = float(np.mean(eps_values)) if eps_values else None
    touchdowns = _count(recording.touchdown, leg)
    liftoffs = _count(recording.liftoff, leg)
    heel_strikes = int(recording.heel_strike[:, leg].sum())
    toe_offs = int(recording.toe_off[:, leg].sum())
    flats = _count(recording.flat_foot_strike, leg)
    duties = [c["duty_factor"] for c in per_cycle if c["duty_factor"] is not None]
    kinematic_spans = spans if basis != "whole" else []
    kinematics = leg_kinematics(angles, kinematic_spans, recording.toe_off[:, leg], pooled_pca.u3.tolist(), reference)
    return LegReport(
        pv=pooled_pca.pv.tolist(),
        u3=pooled_pca.u3.tolist(),
        u3t=pooled_pca.u3t,
        eps_mean=eps_mean,
        cycles=0 if basis == "whole" else len(spans),
        touchdowns=touchdowns,
        liftoffs=liftoffs,
        heel_strikes=heel_strikes,
        toe_offs=toe_offs,
        flat_foot_strikes=flats,
        heel_strike_ratio=_ratio(heel_strikes, touchdowns),
        toe_off_ratio=_ratio(toe_offs, liftoffs),
        flat_foot_ratio=_ratio(flats, touchdowns),
        hs_spread_deg=_spread_deg(angles[recording.heel_strike[:, leg]]),
        to_spread_deg=_spread_deg(angles[recording.toe_off[:, leg]]),
        cycle_basis=basis,
        eps_mean_rad2=eps_mean * DEG2_TO_RAD2 if eps_mean is not None else None,
        toe_strikes=_count(recording.toe_strike, leg),
        duty_factor=float(np.mean(duties)) if duties else None,
        samples=pooled_pca.n,
        per_cycle=per_cycle,
        **kinematics,
    )


def _cycle_metrics(recording: GaitRecording, angles: np.ndarray, leg: int, spans: list[tuple[int, int]]) -> list[dict[str, Any]]:
    """PV1-3 and plane residual eps of every cycle at once, from prefix sums of moments.

    eps is the residual of the least-squares plane foot = A thigh + B shank + C,
    computed in closed form from the cycle's covariance (the Schur complement
    S_ff - s_f,ts S_ts^-1 s_ts,f), which equals :func:`fit_plane`'s LU solution
    (tested) at a fraction of the cost for many cycles.
    """
    finite = np.isfinite(angles).all(axis=1)
    # Centring first keeps the prefix sums small, so differences lose no precision.
    centre = angles[finite].mean(axis=0) if finite.any() else np.zeros(3)
    clean = np.where(finite[:, None], angles - centre, 0.0)
    zero = np.zeros((1, 3))
    first = np.concatenate([zero, np.cumsum(clean, axis=0)])
    second = np.concatenate([np.zeros((1, 3, 3)), np.cumsum(clean[:, :, None] * clean[:, None, :], axis=0)])
    counts = np.concatenate([[0], np.cumsum(finite)])
    starts = np.array([a for a, _ in spans])
    ends = np.array([b for _, b in spans])
    n = (counts[ends] - counts[starts]).astype(float)
    safe_n = np.maximum(n, 1.0)
    mean = (first[ends] - first[starts]) / safe_n[:, None]
    covariance = (second[ends] - second[starts]) / safe_n[:, None, None] - mean[:, :, None] * mean[:, None, :]
    variances = np.clip(np.linalg.eigvalsh(covariance)[:, ::-1], 0.0, None)
    total = variances.sum(axis=1)
    usable = (n >= 3) & (total > MIN_TOTAL_VARIANCE_DEG2)
    pv = variances / np.where(usable, total, 1.0)[:, None] * 100.0
    eps = _plane_residual(covariance)
    metrics = []
    for index, (start, end) in enumerate(spans):
        ok = bool(usable[index]) and np.isfinite(eps[index])
        metrics.append({
            "start_s": float(recording.t_s[start]),
            "duration_s": float((end - start) * recording.dt_s),
            "samples": int(n[index]),
            "pv": pv[index].tolist() if ok else None,
            "eps_deg2": float(max(eps[index], 0.0)) if ok else None,
            "duty_factor": _duty_factor(recording, leg, start, end),
        })
    return metrics


def _plane_residual(covariance: np.ndarray) -> np.ndarray:
    """Mean squared residual of foot on (thigh, shank, 1) for stacked covariances (C, 3, 3)."""
    s_ts = covariance[:, :2, :2]
    s_tf = covariance[:, :2, 2]
    determinant = np.linalg.det(s_ts)
    scale = np.maximum(np.abs(s_ts).max(axis=(1, 2)) ** 2, 1e-300)
    regular = np.abs(determinant) > 1e-12 * scale
    eps = np.full(covariance.shape[0], np.nan)
    if regular.any():
        coef = np.linalg.solve(s_ts[regular], s_tf[regular][:, :, None])[:, :, 0]
        eps[regular] = covariance[regular, 2, 2] - (s_tf[regular] * coef).sum(axis=1)
    return eps


def _duty_factor(recording: GaitRecording, leg: int, start: int, end: int) -> float | None:
    if end - start < 2:
        return None
    if recording.contact is not None:
        return float(recording.contact[start:end, leg].mean())
    offs = np.flatnonzero(recording.toe_off[start:end, leg])
    if recording.kind == "markers" and offs.size and recording.heel_strike[start, leg]:
        return float(offs[0] / (end - start))
    return None


def _steps(recording: GaitRecording, strikes: np.ndarray) -> dict[str, list[np.ndarray]]:
    """Step times and lengths per leg from the alternation of both legs' strikes."""
    events = sorted((int(t), leg) for leg in range(2) for t in np.flatnonzero(strikes[:, leg]))
    times: list[list[float]] = [[], []]
    lengths: list[list[float]] = [[], []]
    for (t_prev, leg_prev), (t, leg) in zip(events[:-1], events[1:]):
        if leg == leg_prev:
            continue
        times[leg].append(float(recording.t_s[t] - recording.t_s[t_prev]))
        if recording.points_m is not None:
            length = recording.points_m[t, leg, 3, 0] - recording.points_m[t, 1 - leg, 3, 0]
            if np.isfinite(length):
                lengths[leg].append(float(length))
    return {"time": [np.array(x) for x in times], "length": [np.array(x) for x in lengths]}


def _distance_m(recording: GaitRecording) -> float | None:
    if recording.torso_xyz_m is None:
        return None
    forward = recording.torso_xyz_m[:, 0]
    finite = forward[np.isfinite(forward)]
    return float(finite[-1] - finite[0]) if finite.size >= 2 else None


def _speed_mps(recording: GaitRecording, distance: float | None) -> float | None:
    span_s = float(recording.t_s[-1] - recording.t_s[0])
    return distance / span_s if distance is not None and span_s > 0 else None


def _cost_of_transport(recording: GaitRecording, distance: float | None) -> float | None:
    if recording.torques is None or recording.joint_speeds is None or not recording.mass_kg:
        return None
    if distance is None or distance <= 0:
        return None
    work_j = float(np.abs(recording.torques * recording.joint_speeds).sum() * recording.dt_s)
    return work_j / (recording.mass_kg * GRAVITY_MPS2 * distance)


def _spread_deg(angles: np.ndarray) -> float | None:
    angles = angles[np.isfinite(angles).all(axis=1)]
    if angles.shape[0] < 2:
        return None
    deviation = angles - angles.mean(axis=0)
    return float(np.sqrt((deviation**2).sum(axis=1).mean()))


def _count(events: np.ndarray | None, leg: int) -> int | None:
    return None if events is None else int(events[:, leg].sum())


def _ratio(numerator: float | None, denominator: float | None) -> float | None:
    if numerator is None or not denominator:
        return None
    return float(numerator) / float(denominator)


def _abs_diff(left: list[float] | None, right: list[float] | None) -> float | None:
    return None if left is None or right is None else abs(left[0] - right[0])


def _mean_or_none(values) -> float | None:
    values = np.asarray(values, dtype=float)
    return float(values.mean()) if values.size else None
