"""Reader for OpenSim ``.trc`` marker files.

The TRC layout: a ``PathFileType`` line, a line of header names and one of their
values (``DataRate``, ``Units``, ...), a line ``Frame# Time NAME1 NAME2 ...``
(each marker spans three columns), a line ``X1 Y1 Z1 ...``, then one row per
frame, tab-separated. Empty cells are missing samples and become NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planargait.errors import InputError

UNIT_TO_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


@dataclass
class MarkerData:
    """Marker trajectories as read from a file.

    Attributes:
        markers: name -> (T, 3) positions in metres, in the file's axes.
        t_s: (T,) times in seconds.
        rate_hz: sampling rate.
        source: the file path.
        up_axis_hint: the vertical axis that the format usually has (TRC from
            OpenSim: Y; C3D: Z), used when the options say ``up_axis="auto"``.
    """

    markers: dict[str, np.ndarray]
    t_s: np.ndarray
    rate_hz: float
    source: str
    up_axis_hint: str = "Y"


def read_trc(path: str | Path) -> MarkerData:
    """Read an OpenSim ``.trc`` file; positions are converted to metres.

    Raises:
        InputError: the file is missing or is not a readable TRC file.
    """
    path = Path(path)
    lines = _read_lines(path)
    if len(lines) < 6 or not lines[0].startswith("PathFileType"):
        raise InputError(f"{path}: not a TRC file (no 'PathFileType' header); export markers as OpenSim .trc")
    header = dict(zip(lines[1].rstrip("\r\n").split("\t"), lines[2].rstrip("\r\n").split("\t")))
    rate_hz = _positive_float(header.get("DataRate"), path, "DataRate")
    units = header.get("Units", "mm").strip()
    if units not in UNIT_TO_M:
        raise InputError(f"{path}: unknown Units {units!r}; valid: {', '.join(UNIT_TO_M)}")
    names_row = lines[3].rstrip("\r\n").split("\t")
    if len(names_row) < 3 or names_row[0].strip() != "Frame#":
        raise InputError(f"{path}: line 4 must start with 'Frame#' and 'Time' then marker names")
    names = [name.strip() for name in names_row[2::3]]
    names = [name for name in names if name]
    table = _parse_rows(lines[5:], 2 + 3 * len(names), path)
    table[~np.isfinite(table)] = np.nan
    scale = UNIT_TO_M[units]
    markers = {
        name: table[:, 2 + 3 * index : 5 + 3 * index] * scale for index, name in enumerate(names)
    }
    t_s = table[:, 1]
    if not np.isfinite(t_s).all():
        t_s = np.arange(table.shape[0]) / rate_hz
    return MarkerData(markers=markers, t_s=t_s, rate_hz=rate_hz, source=str(path))


def _read_lines(path: Path) -> list[str]:
    if not path.exists():
        raise InputError(f"{path}: no such file; check the path")
    if path.is_dir():
        raise InputError(f"{path}: is a folder; give a .trc file")
    try:
        return path.read_text(encoding="utf-8", errors="strict").splitlines()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file; a .trc file is tab-separated text") from None
    except OSError as error:
        raise InputError(f"{path}: cannot be read ({error.strerror}); check its permissions") from None


def _positive_float(value: str | None, path: Path, name: str) -> float:
    try:
        number = float(value) if value is not None else float("nan")
    except ValueError:
        number = float("nan")
    if not np.isfinite(number) or number <= 0:
        raise InputError(f"{path}: header {name} is {value!r}; it must be a positive number")
    return number


def _parse_rows(lines: list[str], width: int, path: Path) -> np.ndarray:
    rows = []
    for number, line in enumerate(lines, start=6):
        if not line.strip():
            continue
        cells = line.rstrip("\r\n").split("\t")[:width]
        cells += [""] * (width - len(cells))
        try:
            rows.append([float(cell) if cell.strip() else np.nan for cell in cells])
        except ValueError:
            raise InputError(f"{path}: line {number} has a cell that is not a number") from None
    if not rows:
        raise InputError(f"{path}: no data rows after the header")
    return np.array(rows, dtype=float)
