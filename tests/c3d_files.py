"""C3D files with known contents, written with ezc3d, for the tests."""

import ezc3d
import numpy as np

from planargait.gait.markers import default_marker_map
from planargait.gait.synthetic import planar_angles_deg, points_from_angles

RATE_HZ = 100.0


def write_c3d(path, markers: dict[str, np.ndarray], rate_hz: float = RATE_HZ, units: str = "mm") -> None:
    """``markers``: name -> (T, 3) positions in ``units``, already in the file's axes."""
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate_hz]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(markers)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = [units]
    frames = next(iter(markers.values())).shape[0]
    points = np.ones((4, len(markers), frames))
    for index, xyz in enumerate(markers.values()):
        points[:3, index] = xyz.T
    c3d["data"]["points"] = points
    c3d.write(str(path))


def walking_markers(seconds: float = 4.0, cycle_s: float = 1.1, pitch_deg: float = 6.0):
    """A gait with known elevation angles, Z up and walking along +X, in mm; its angles (T, 2, 3)."""
    t = np.arange(int(seconds * RATE_HZ)) / RATE_HZ
    phase = 2 * np.pi * t[:, None] / cycle_s - np.array([0.0, np.pi])[None, :]
    angles = planar_angles_deg(phase)  # (T, 2, 3)
    hip = np.stack([1.2 * t, np.zeros_like(t), np.full_like(t, 0.95)], axis=-1)
    points = points_from_angles(angles, hip[:, None, :])  # (T, 2, 5, 3) m
    points[:, :, 3, 0] -= 0.05  # the heel marker behind the ankle, as on a foot
    names = default_marker_map()
    markers = {names[f"{leg}.{point}"]: points[:, i, k] * 1000.0
               for i, leg in enumerate(("left", "right")) for k, point in enumerate(("hip", "knee", "ankle", "heel", "toe"))}
    sacrum = hip - [0.1, 0.0, 0.0]
    markers["L.PSIS"] = markers["R.PSIS"] = sacrum * 1000.0
    lean = np.array([np.sin(np.radians(pitch_deg)), 0.0, np.cos(np.radians(pitch_deg))])
    markers["C7"] = (sacrum + 0.55 * lean) * 1000.0
    return markers, angles


def walk1_as_c3d(path) -> None:
    """The bundled walk1 (TRC, Y up) as a C3D file in Z-up axes: (x, y, z) -> (x, -z, y), in mm."""
    from planargait.gait.reference import human_trial_path
    from planargait.gait.trc import read_trc

    trc = read_trc(human_trial_path("walk1"))
    markers = {name: np.stack([xyz[:, 0], -xyz[:, 2], xyz[:, 1]], axis=1) * 1000.0 for name, xyz in trc.markers.items()}
    write_c3d(path, markers, rate_hz=trc.rate_hz)
