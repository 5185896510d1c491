"""Reference values: the paper's tables and the bundled human trials.

The bundled trials (``planargait/data/human``) are two overground walking trials
of one adult from the BMC project of the Biomechanics and Motor Control
Laboratory (Marcos Duarte), repository BMClab/BMC, licensed CC BY 4.0; keep that
attribution wherever the data or figures derived from it are shown.
"""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from planargait.errors import unknown_name

HUMAN_ATTRIBUTION = (
    "Human trials: BMC project, Biomechanics and Motor Control Laboratory "
    "(Marcos Duarte), BMClab/BMC, CC BY 4.0"
)
HUMAN_TRIALS = ("walk1", "walk2")

# PV1, PV2, PV3 in % (Yamano et al. 2024): Table 1 (human), Tables 5 and 6 (robot).
PAPER_PV = {
    "human_hard": {"left": (77.4, 22.0, 0.6), "right": (77.4, 22.0, 0.6)},
    "human_soft": {"left": (72.0, 27.4, 0.6), "right": (72.0, 27.4, 0.6)},
    "proposed": {"left": (70.0, 27.1, 2.9), "right": (72.8, 24.0, 3.2)},
    "comparative": {"left": (64.9, 33.3, 1.8), "right": (78.8, 17.8, 3.4)},
}
PAPER_LABELS = {
    "human_hard": "Human, hard surface (paper Table 1)",
    "human_soft": "Human, soft surface (paper Table 1)",
    "proposed": "Proposed method (paper Table 5)",
    "comparative": "Comparative method (paper Table 6)",
}


def human_trial_path(name: str = "walk1") -> Path:
    """Path of a bundled human trial (``"walk1"`` or ``"walk2"``)."""
    if name not in HUMAN_TRIALS:
        raise unknown_name("human trial", name, HUMAN_TRIALS)
    with resources.as_file(resources.files("planargait") / "data" / "human" / f"{name}.trc") as path:
        return Path(path)


@functools.lru_cache(maxsize=None)
def human_reference_pv(name: str) -> dict[str, tuple[float, float, float]]:
    """PV1..PV3 (%) per leg of a bundled trial, whole trial, mean removed (SPEC 2.3)."""
    from planargait.gait.markers import recording_from_markers
    from planargait.gait.pca import pca
    from planargait.gait.trc import read_trc

    recording = recording_from_markers(read_trc(human_trial_path(name)))
    return {
        leg: tuple(float(v) for v in pca(recording.elevation_deg[:, index]).pv)
        for index, leg in enumerate(("left", "right"))
    }
