"""Reader for C3D motion-capture files, the format gait labs record, through ezc3d.

Gives the same :class:`~planargait.gait.trc.MarkerData` as the TRC reader, so the
marker mapping, gap filling and events are the same. Points flagged invalid (a
negative residual) are missing samples (NaN). C3D does not fix the vertical axis;
most lab systems (Vicon, Qualisys, Motion Analysis) write Z up, so the reader
suggests Z unless ``--up-axis`` says otherwise.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planargait.errors import InputError
from planargait.gait.trc import UNIT_TO_M, MarkerData

C3D_UP_AXIS = "Z"


def read_c3d(path: str | Path) -> MarkerData:
    """Read the 3-D points of a ``.c3d`` file; positions are converted to metres.

    Raises:
        InputError: the file is missing, is not a C3D file, or holds no points.
    """
    import ezc3d

    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file; check the path")
    if path.is_dir():
        raise InputError(f"{path}: is a folder; give a .c3d file")
    try:
        c3d = ezc3d.c3d(str(path))
    except (OSError, RuntimeError, ValueError) as error:
        raise InputError(f"{path}: not a readable C3D file ({str(error).split(':')[0].strip()}); "
                         "export the trial as C3D or as OpenSim .trc") from None
    point = c3d["parameters"]["POINT"]
    labels = [str(label).strip() for label in point["LABELS"]["value"]]
    for extra in ("LABELS2", "LABELS3", "LABELS4"):
        if extra in point:
            labels += [str(label).strip() for label in point[extra]["value"]]
    points = np.asarray(c3d["data"]["points"], dtype=float)  # (4, markers, frames)
    if points.ndim != 3 or points.shape[1] == 0 or points.shape[2] == 0:
        raise InputError(f"{path}: the C3D file holds no 3-D points; it needs marker trajectories")
    labels = labels[: points.shape[1]] + [f"point{i + 1}" for i in range(len(labels), points.shape[1])]
    units = (list(point["UNITS"]["value"]) or ["mm"])[0].strip() if "UNITS" in point else "mm"
    if units not in UNIT_TO_M:
        raise InputError(f"{path}: unknown POINT:UNITS {units!r}; valid: {', '.join(UNIT_TO_M)}")
    rate_hz = float(c3d["header"]["points"]["frame_rate"])
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise InputError(f"{path}: point rate is {rate_hz!r}; it must be a positive number")
    xyz = points[:3] * UNIT_TO_M[units]
    residuals = c3d["data"].get("meta_points", {}).get("residuals")
    if residuals is not None and np.shape(residuals) == (1, *points.shape[1:]):
        xyz = np.where(np.asarray(residuals)[0][None] < 0, np.nan, xyz)
    markers = {}
    for index, label in enumerate(labels):
        markers.setdefault(label, xyz[:, index, :].T.copy())
    t_s = np.arange(points.shape[2]) / rate_hz
    return MarkerData(markers=markers, t_s=t_s, rate_hz=rate_hz, source=str(path), up_axis_hint=C3D_UP_AXIS)
