"""Gait analysis: elevation angles, gait events, planar covariation, gait reports.

NumPy/SciPy (and ezc3d to read C3D): nothing here imports a simulator. The main entry points:

- :func:`elevation_angles_deg` (SPEC 2.1)
- :func:`detect_contact_events`, :class:`StreamingContactEvents`, :func:`zeni_events` (SPEC 2.2)
- :func:`fit_plane`, :func:`planar_reward`, :class:`PlanarAccumulator` (SPEC 1.3)
- :func:`pca` (SPEC 2.3)
- :func:`load_recording` (``.trc``, ``.c3d``, ``trajectory.npz``), :func:`gait_report` (SPEC 2.4, ``gait.json``)
- :func:`human_kinematic_reference` and the kinematic measures of every report (SPEC 2.6)
"""

from planargait.gait.accumulator import CycleScore, PlanarAccumulator
from planargait.gait.angles import LEG_NAMES, POINT_NAMES, SEGMENT_NAMES, elevation_angles_deg
from planargait.gait.events import (
    ContactEvents,
    StreamingContactEvents,
    classify_strike,
    cycles_from_strikes,
    debounce_contact,
    detect_contact_events,
    zeni_events,
)
from planargait.gait.c3d import read_c3d
from planargait.gait.kinematics import KinematicReference, ankle_angle_deg, knee_flexion_deg
from planargait.gait.loading import load_recording
from planargait.gait.markers import MarkerOptions, default_marker_map, recording_from_markers
from planargait.gait.pca import PCAResult, pca
from planargait.gait.plane import PlaneFit, fit_plane, planar_reward
from planargait.gait.recording import GaitRecording
from planargait.gait.reference import human_kinematic_reference
from planargait.gait.report import GaitReport, LegReport, gait_report
from planargait.gait.trajectory import load_trajectory, recording_from_trajectory, save_trajectory
from planargait.gait.trc import MarkerData, read_trc

__all__ = [
    "CycleScore",
    "ContactEvents",
    "GaitRecording",
    "GaitReport",
    "KinematicReference",
    "LEG_NAMES",
    "LegReport",
    "MarkerData",
    "MarkerOptions",
    "PCAResult",
    "POINT_NAMES",
    "PlanarAccumulator",
    "PlaneFit",
    "SEGMENT_NAMES",
    "StreamingContactEvents",
    "ankle_angle_deg",
    "classify_strike",
    "cycles_from_strikes",
    "debounce_contact",
    "default_marker_map",
    "detect_contact_events",
    "elevation_angles_deg",
    "fit_plane",
    "gait_report",
    "human_kinematic_reference",
    "knee_flexion_deg",
    "load_recording",
    "load_trajectory",
    "pca",
    "planar_reward",
    "read_c3d",
    "read_trc",
    "recording_from_markers",
    "recording_from_trajectory",
    "save_trajectory",
    "zeni_events",
]
