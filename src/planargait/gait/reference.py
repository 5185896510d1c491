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

import numpy as np

from planargait.errors import unknown_name
from planargait.gait.kinematics import (
    KinematicReference,
    NormativeRange,
    ankle_angle_deg,
    cycle_measures,
    cycle_waveforms,
    knee_flexion_deg,
)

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


NORMATIVE_KINEMATICS = {
    "knee_peak_deg": NormativeRange(
        55.0, 65.0, "level walking: Perry & Burnfield (2010), Gait Analysis: Normal and Pathological Function, "
                    "2nd ed., about 60 deg in initial swing"),
    "knee_loading_deg": NormativeRange(
        15.0, 20.0, "loading response: Perry & Burnfield (2010), 15-20 deg"),
}
"""Published ranges beside the bundled trials, which are two trials of one adult."""


@functools.lru_cache(maxsize=None)
def human_kinematic_reference() -> KinematicReference:
    """Cycle-mean elevation waveforms (mean and sd per point) of every complete
    heel-strike cycle of both legs of the bundled trials, with their scalar measures."""
    from planargait.gait.events import cycles_from_strikes
    from planargait.gait.markers import recording_from_markers
    from planargait.gait.pca import pca
    from planargait.gait.trc import read_trc

    waveforms, normals, ankles, contributors = [], [], [], []
    for name in HUMAN_TRIALS:
        recording = recording_from_markers(read_trc(human_trial_path(name)))
        for leg in range(2):
            angles = recording.elevation_deg[:, leg]
            spans = cycles_from_strikes(recording.heel_strike[:, leg])
            if not spans:
                continue
            contributors.append(f"{name} {('left', 'right')[leg]}")
            waveforms.append(cycle_waveforms(angles, spans))
            pooled = np.concatenate([angles[a:b] for a, b in spans])
            normals.append(pca(pooled[np.isfinite(pooled).all(axis=1)]).u3)
            ankles.extend(ankle_angle_deg(angles[recording.toe_off[:, leg]]))
    cycles = np.concatenate(waveforms)
    u3 = np.mean(normals, axis=0)
    measures = {key: (float(values.mean()), float(values.std())) for key, values in cycle_measures(cycles).items()}
    ankles = np.asarray(ankles, dtype=float)
    ankles = ankles[np.isfinite(ankles)]
    measures["ankle_toe_off_deg"] = (float(ankles.mean()), float(ankles.std()))
    return KinematicReference(
        name=f"human: {cycles.shape[0]} cycles ({', '.join(contributors)})",
        mean_deg=cycles.mean(axis=0),
        sd_deg=cycles.std(axis=0),
        knee_sd_deg=knee_flexion_deg(cycles).std(axis=0),
        u3=u3 / np.linalg.norm(u3),
        cycles=int(cycles.shape[0]),
        measures=measures,
        normative=NORMATIVE_KINEMATICS,
        attribution=HUMAN_ATTRIBUTION,
    )
