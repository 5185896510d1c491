"""The in-memory form of one gait recording, whatever its source.

A :class:`GaitRecording` is what the gait report is computed from: time, the
elevation angles of both legs, the gait events, and whatever else the source
has (segment end points, torso path, torques). Fields the source cannot give
are ``None``, and the report then says null instead of inventing a value.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class GaitRecording:
    """One recording of T samples and 2 legs (index 0 = left, 1 = right).

    Attributes:
        source: where it came from (a path or a name), copied into the report.
        kind: ``"markers"`` (motion capture) or ``"simulation"``.
        t_s: (T,) sample times in seconds.
        elevation_deg: (T, 2, 3) thigh, shank, foot elevation angles; NaN allowed.
        heel_strike, toe_off: (T, 2) bool events.
        touchdown, liftoff, flat_foot_strike, toe_strike: (T, 2) bool, or None
            where the source has no foot contact (marker data).
        contact: (T, 2) bool debounced stance, or None.
        points_m: (T, 2, 5, 3) hip, knee, ankle, heel, toe positions, or None.
        torso_xyz_m: (T, 3) torso or pelvis position, or None.
        torso_pitch_deg: (T,) torso pitch (+ = leaning forward), or None.
        joint_speeds: (T, 6) rad/s, torques: (T, 6) N m, or None.
        mass_kg: total body mass for the cost of transport, or None.
        fell: whether the recording ended in a fall, or None if unknown.
        engine: the physics engine of a simulation (pybullet, mujoco), or None.
        notes: remarks carried into the report (choices made, data fixed up).
        attribution: credit line the data's licence asks for, shown on figures.
    """

    source: str
    kind: str
    t_s: np.ndarray
    elevation_deg: np.ndarray
    heel_strike: np.ndarray
    toe_off: np.ndarray
    touchdown: np.ndarray | None = None
    liftoff: np.ndarray | None = None
    flat_foot_strike: np.ndarray | None = None
    toe_strike: np.ndarray | None = None
    contact: np.ndarray | None = None
    points_m: np.ndarray | None = None
    torso_xyz_m: np.ndarray | None = None
    torso_pitch_deg: np.ndarray | None = None
    joint_speeds: np.ndarray | None = None
    torques: np.ndarray | None = None
    mass_kg: float | None = None
    fell: bool | None = None
    engine: str | None = None
    notes: list[str] = field(default_factory=list)
    attribution: str | None = None

    @property
    def steps(self) -> int:
        return int(self.t_s.shape[0])

    @property
    def dt_s(self) -> float:
        """Mean sample interval in seconds (robust to times printed with few digits)."""
        return float((self.t_s[-1] - self.t_s[0]) / (self.steps - 1)) if self.steps > 1 else 0.0

    @property
    def duration_s(self) -> float:
        """Recorded time span: T sample intervals."""
        return self.steps * self.dt_s
