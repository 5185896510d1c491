"""``planargait analyze``: a gait file in, ``gait.json``, a cycle table and figures out.

All outputs are written to a staging folder first and moved into place only when
everything has been computed and written, so bad input never leaves a partial
result behind.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from planargait.atomic import atomic_write_text, staged_folder
from planargait.gait.events import DEFAULT_MIN_HOLD_STEPS
from planargait.gait.loading import load_recording
from planargait.gait.markers import MarkerOptions
from planargait.gait.recording import GaitRecording
from planargait.gait.reference import HUMAN_ATTRIBUTION, human_kinematic_reference, human_trial_path
from planargait.gait.report import GaitReport, gait_report
from planargait.layout import CYCLES_FILE, GAIT_FILE
from planargait.report.analysis import cycles_csv, human_reference
from planargait.report.figures import cycle_angles_figure, elevation_loop_figure, kinematics_figure, save_figure

BUNDLED_PREFIX = "human:"


@dataclass
class Analysis:
    recording: GaitRecording
    report: GaitReport
    files: list[Path]


def resolve_input(path: str) -> Path:
    """A path, or ``human:walk1`` / ``human:walk2`` for a bundled trial."""
    if path.startswith(BUNDLED_PREFIX):
        return human_trial_path(path[len(BUNDLED_PREFIX) :])
    return Path(path)


def analyze(
    path: str | Path,
    out_dir: str | Path,
    marker_options: MarkerOptions | None = None,
    min_hold_steps: int = DEFAULT_MIN_HOLD_STEPS,
    cycles: str = "auto",
    figures: bool = True,
    reference: tuple[GaitRecording, GaitReport] | None = None,
    human_curves: bool = True,
) -> Analysis:
    """Analyse one file and write its results into ``out_dir``.

    For a simulated trajectory the cycle figure also shows the bundled human
    trial's curves (``human_curves``), unless another ``reference`` is given.
    """
    source = resolve_input(str(path))
    recording = load_recording(source, marker_options, min_hold_steps)
    if source.parent == human_trial_path("walk1").parent:
        recording.notes.append(HUMAN_ATTRIBUTION)
        recording.attribution = HUMAN_ATTRIBUTION
    report = gait_report(recording, cycles=cycles)
    if reference is None and human_curves and recording.kind == "simulation":
        reference = human_reference("walk1")
    out_dir = Path(out_dir)
    with staged_folder(out_dir) as staging:
        report.save(staging / GAIT_FILE)
        atomic_write_text(staging / CYCLES_FILE, cycles_csv(report))
        if figures:
            save_figure(elevation_loop_figure(recording, report), staging / "elevation_loop")
            save_figure(cycle_angles_figure(recording, report, reference), staging / "elevation_cycle")
            save_figure(kinematics_figure(report, human_kinematic_reference(),
                                          f"Kinematics against the human reference: {Path(report.source).name}"),
                        staging / "kinematics")
        names = sorted(p.name for p in staging.iterdir())
    return Analysis(recording, report, [out_dir / name for name in names])
