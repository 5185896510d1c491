"""What ``planargait analyze`` writes beside its figures: the human reference curves and the cycle table.

The pipeline itself is :func:`planargait.pipelines.analyze`.
"""

from __future__ import annotations

import csv
import io

from planargait.gait.angles import LEG_NAMES
from planargait.gait.loading import load_recording
from planargait.gait.recording import GaitRecording
from planargait.gait.reference import HUMAN_ATTRIBUTION, HUMAN_TRIALS, human_trial_path
from planargait.gait.report import GaitReport, gait_report


def human_reference(name: str = "walk1") -> tuple[GaitRecording, GaitReport]:
    """A bundled human trial and its report, as the reference curves of a figure."""
    if name not in HUMAN_TRIALS:
        raise ValueError(name)
    recording = load_recording(human_trial_path(name))
    recording.attribution = HUMAN_ATTRIBUTION
    return recording, gait_report(recording, require_cycles=False)


def cycles_csv(report: GaitReport) -> str:
    """One row per analysed cycle: leg, start, duration, samples, PV1-3, eps, duty factor."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["leg", "cycle", "basis", "start_s", "duration_s", "samples", "pv1", "pv2", "pv3", "eps_deg2", "duty_factor"])
    for leg in LEG_NAMES:
        leg_report = report.legs[leg]
        for index, cycle in enumerate(leg_report.per_cycle):
            pv = cycle["pv"] or [None] * 3
            writer.writerow(
                [leg, index, leg_report.cycle_basis, _fmt(cycle["start_s"]), _fmt(cycle["duration_s"]), cycle["samples"]]
                + [_fmt(v) for v in pv]
                + [_fmt(cycle["eps_deg2"]), _fmt(cycle["duty_factor"])]
            )
    return buffer.getvalue()


def _fmt(value: float | None) -> str:
    return "" if value is None else f"{value:.6g}"
