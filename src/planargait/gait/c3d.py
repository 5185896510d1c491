"""Reader for C3D motion-capture files, the format gait labs record, through ezc3d.

Gives the same :class:`~planargait.gait.trc.MarkerData` as the TRC reader, so the
marker mapping, gap filling and events are the same. Points flagged invalid (a
negative residual) are missing samples (NaN). C3D does not fix the vertical axis;
most lab systems (Vicon, Qualisys, Motion Analysis) write Z up, so the reader
suggests Z unless ``--up-axis`` says otherwise.

ezc3d runs in a child process with a time limit: a damaged parameter section can
send its parser into an endless loop (found by fuzzing), and a file from outside
must end in one line, not a hang or a crash.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planargait.errors import InputError
from planargait.gait.trc import UNIT_TO_M, MarkerData

C3D_UP_AXIS = "Z"
READ_TIMEOUT_S = 60.0


def read_c3d(path: str | Path) -> MarkerData:
    """Read the 3-D points of a ``.c3d`` file; positions are converted to metres.

    Raises:
        InputError: the file is missing, is not a C3D file, or holds no points.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file; check the path")
    if path.is_dir():
        raise InputError(f"{path}: is a folder; give a .c3d file")
    content = _parse_in_child(path)
    labels, units, rate_hz, points, residuals = (content[k] for k in ("labels", "units", "rate_hz", "points", "residuals"))
    if points.ndim != 3 or points.shape[1] == 0 or points.shape[2] == 0:
        raise InputError(f"{path}: the C3D file holds no 3-D points; it needs marker trajectories")
    labels = labels[: points.shape[1]] + [f"point{i + 1}" for i in range(len(labels), points.shape[1])]
    if units not in UNIT_TO_M:
        raise InputError(f"{path}: unknown POINT:UNITS {units!r}; valid: {', '.join(UNIT_TO_M)}")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise InputError(f"{path}: point rate is {rate_hz!r}; it must be a positive number")
    xyz = points[:3] * UNIT_TO_M[units]
    if residuals is not None and np.shape(residuals) == (1, *points.shape[1:]):
        xyz = np.where(np.asarray(residuals)[0][None] < 0, np.nan, xyz)
    markers = {}
    for index, label in enumerate(labels):
        markers.setdefault(label, xyz[:, index, :].T.copy())
    t_s = np.arange(points.shape[2]) / rate_hz
    return MarkerData(markers=markers, t_s=t_s, rate_hz=rate_hz, source=str(path), up_axis_hint=C3D_UP_AXIS)


def _parse(path: str) -> dict:
    import ezc3d

    c3d = ezc3d.c3d(path)
    point = c3d["parameters"]["POINT"]
    labels = [str(label).strip() for label in point["LABELS"]["value"]]
    for extra in ("LABELS2", "LABELS3", "LABELS4"):
        if extra in point:
            labels += [str(label).strip() for label in point[extra]["value"]]
    units = list(point["UNITS"]["value"]) if "UNITS" in point else []
    return {
        "labels": labels,
        "units": str(units[0]).strip() if units else "mm",
        "rate_hz": float(c3d["header"]["points"]["frame_rate"]),
        "points": np.asarray(c3d["data"]["points"], dtype=float),
        "residuals": c3d["data"].get("meta_points", {}).get("residuals"),
    }


def _child(path: str, connection) -> None:
    try:
        connection.send(("ok", _parse(path)))
    except Exception as error:  # noqa: BLE001 - any parser failure is one line in the parent
        connection.send(("error", str(error).split(":")[0].strip() or type(error).__name__))
    finally:
        connection.close()


def _parse_in_child(path: Path) -> dict:
    import multiprocessing

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    context = multiprocessing.get_context(method)
    receiver, sender = context.Pipe(duplex=False)
    process = context.Process(target=_child, args=(str(path), sender), daemon=True)
    process.start()
    sender.close()
    try:
        if not receiver.poll(READ_TIMEOUT_S):
            reason = (f"the C3D reader crashed on it (exit {process.exitcode})" if process.exitcode is not None
                      else f"the C3D reader did not finish within {READ_TIMEOUT_S:.0f} s")
            raise InputError(f"{path}: not a readable C3D file ({reason}); export the trial again as C3D or as "
                             "OpenSim .trc")
        status, content = receiver.recv()
    except EOFError:
        raise InputError(f"{path}: not a readable C3D file (the C3D reader crashed on it); export the trial again "
                         "as C3D or as OpenSim .trc") from None
    finally:
        if process.is_alive():
            process.kill()
        process.join()
        receiver.close()
    if status != "ok":
        raise InputError(f"{path}: not a readable C3D file ({content}); export the trial as C3D or as OpenSim .trc")
    return content
