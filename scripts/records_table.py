"""One column per record: training milestones, the gait, the kinematics and the targets it misses.

Usage: .venv/bin/python scripts/records_table.py [--lengths-at M,...] [--terms NAME,...] "LABEL=RECORD[,RECORD]" ...
       .venv/bin/python scripts/records_table.py --waveforms left "LABEL=RECORD" ...
(RECORD: a folder under results/records/ or a path, evaluated: RECORD/evaluation/gait.json; or
human:walk1, a bundled human trial, analysed here with the same measures; several records in one
column, e.g. the seeds of a recipe, give each cell their values in order, separated by " ; ")

The layout of RESULTS.md's recipe tables (issue 15): every number of one seed in its own column, the
target beside each row, and the last row naming the targets of issue 6, of a walk and of issue 15
(planargait.evaluate.targets.HUMAN_KINEMATICS_TARGETS) that the record misses (only issue 6's and a
walk's for a record older than the kinematic measures). Prints Markdown.

--lengths-at 0.5,1,2 adds the training episode length near those millions of env steps (the mean of
the metrics rows within 2 % of the run), --terms support,foot_slide the mean per training episode of
those reward terms over the last tenth of the run.

--waveforms left prints, in place of the measures, that leg's cycle-mean thigh and foot elevation, knee
flexion and ankle angle (foot - shank - 90 deg; heel strike to heel strike, every 10 % of the cycle) of each record, under the human
reference that the waveform RMS and r are measured against (the mean of every complete heel-strike
cycle in the bundled trials: planargait.gait.reference.human_kinematic_reference).
"""

from __future__ import annotations

import json
import sys
import tomllib
from collections.abc import Callable
from pathlib import Path

import numpy as np

from planargait.errors import InputError
from planargait.evaluate.targets import HUMAN_KINEMATICS_TARGETS, HUMANLIKE_WALK_TARGETS, unmet_targets
from planargait.gait.report import GaitReport
from planargait.layout import RunLayout
from planargait.report.curves import read_metrics
from planargait.sim import MAX_EPISODE_STEPS

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"
LEGS = ("left", "right")
SEEDS = " ; "  # between the records of one column (LABEL=RECORD,RECORD)


def _num(value, digits: int = 2) -> str:
    return "n/a" if value is None or (isinstance(value, float) and not np.isfinite(value)) else f"{round(value, digits) + 0.0:.{digits}f}"


def _legs(g: GaitReport, key: str, digits: int = 2) -> str:
    return " / ".join(_num(getattr(g.legs[leg], key), digits) for leg in LEGS)


def _waveform(g: GaitReport, segment: str) -> str:
    legs = [g.legs[leg] for leg in LEGS]
    if any(not leg.waveform_rms_deg for leg in legs):
        return "n/a"
    return ", ".join(f"{_num(leg.waveform_rms_deg[segment], 1)} / {_num(leg.waveform_r[segment])}" for leg in legs)


def _milestones(metrics: dict[str, np.ndarray] | None) -> str:
    if metrics is None:
        return ""
    steps = metrics["env_steps"]
    limit = metrics.get("train_episode_steps") or MAX_EPISODE_STEPS
    full = np.flatnonzero(metrics["episode_length"] >= limit)
    first = f"{steps[full[0]] / 1e6:.2f}M" if full.size else "never"
    if limit != MAX_EPISODE_STEPS:  # TrainConfig.train_episode_steps: the training episodes end sooner
        first += f" (at its {limit}-step limit)"
    gate = metrics.get("ramp_start_step")
    if gate is None:  # trained before the gated ramp existed
        return f"n/a / {first}"
    opened = gate[np.isfinite(gate) & (gate >= 0)]
    cell = f"{opened[-1] / 1e6:.2f}M / {first}" if opened.size else f"shut / {first}"
    starts = metrics.get("starts")
    if starts:
        key, unit, digits = ("speed_mps", "m/s", 2) if starts.get("start_speed_mps") else ("distance_m", "m", 1)
        values = ", ".join("n/a" if s[key] is None else f"{s[key]:.{digits}f}" for s in starts["starts"])
        judged = [s["waveform_rms_deg"] for s in starts["starts"] if "waveform_rms_deg" in s]  # the gait gate
        gait = ("; worst waveform RMS " + ", ".join("n/a" if v is None else f"{v:.0f}" for v in judged) + " deg"
                if judged else "")
        cell = f"start {starts['kept']} kept ({values} {unit}{gait} at {starts['start_steps'] / 1e6:.2f}M), {cell}"
    stand = metrics.get("stand_step")  # scales_until_stand's end, where a run has one
    if stand is None or not np.isfinite(stand).any():
        return cell
    stood = stand[np.isfinite(stand) & (stand >= 0)]
    return (f"stood {stood[-1] / 1e6:.2f}M, " if stood.size else "never stood, ") + cell


ROWS: list[tuple[str, Callable[[GaitReport], str], str]] = [
    ("cadence (steps/min), duty factor, step length (m), step-time ratio L/R",
     lambda g: f"{_num(g.cadence_spm, 1)}, {_num(g.duty_factor)}, {_num(g.step_length_m)}, "
               f"{_num(g.symmetry.step_time_ratio)}", "80-180, >= 0.55, 0.8-1.25"),
    ("speed (m/s), falls", lambda g: f"{_num(g.speed_mps)}, " + ("n/a" if g.episodes is None else f"{g.falls} of {g.episodes}"),
     "0.8-1.8, 0"),
    ("heel strike L / R, toe off L / R",
     lambda g: f"{_legs(g, 'heel_strike_ratio')}, {_legs(g, 'toe_off_ratio')}", ">= 0.9"),
    ("PV1 / PV2 / PV3 left (%), PV1 asymmetry",
     lambda g: " / ".join(_num(v, 1) for v in (g.legs["left"].pv or [None] * 3)) + f", {_num(g.symmetry.pv1_diff, 1)}",
     "PV3 <= 2.9, asymmetry <= 5"),
    ("u3 angle from the human's L / R (deg)", lambda g: _legs(g, "u3_reference_angle_deg", 1), ""),
    *((f"{segment} RMS (deg) / r, L and R", (lambda s: lambda g: _waveform(g, s))(segment), "<= 10 / >= 0.9")
      for segment in ("thigh", "shank", "foot")),
    ("knee peak L / R, at loading L / R (deg)",
     lambda g: f"{_legs(g, 'knee_peak_deg', 1)}, {_legs(g, 'knee_loading_deg', 0)}", "45-75, human 14-20"),
    ("torso pitch mean, min..max (deg)",
     lambda g: f"{_num(g.torso_pitch_mean_deg, 1)}, {_num(g.torso_pitch_min_deg, 1)}..{_num(g.torso_pitch_max_deg, 1)}",
     "within ±10"),
    ("hip range L / R (deg), cost of transport",
     lambda g: f"{_legs(g, 'hip_range_deg', 1)}, {_num(g.cost_of_transport)}", ""),
]


def _near(metrics: dict[str, np.ndarray] | None, key: str, at_steps: float) -> float:
    if metrics is None:
        return float("nan")
    steps = metrics["env_steps"]
    window = np.abs(steps - at_steps) <= 0.02 * steps[-1]
    return float(np.nanmean(metrics[key][window])) if window.any() else float("nan")


def _tail(metrics: dict[str, np.ndarray], key: str) -> float:
    if metrics is None or key not in metrics:
        return float("nan")
    tail = metrics["env_steps"] >= 0.9 * metrics["env_steps"][-1]
    return float(np.nanmean(metrics[key][tail]))


def _option(args: list[str], name: str) -> list[str]:
    if name not in args:
        return []
    at = args.index(name)
    if at + 1 >= len(args):
        raise InputError(f"{name} needs a comma-separated list, e.g. {name} 0.5,1,2")
    values = args[at + 1].split(",")
    del args[at:at + 2]
    return values


def _human_report(name: str) -> GaitReport:
    from planargait.gait.events import DEFAULT_MIN_HOLD_STEPS
    from planargait.gait.loading import load_recording
    from planargait.gait.report import gait_report
    from planargait.pipelines.analysis import resolve_input

    return gait_report(load_recording(resolve_input(name), None, DEFAULT_MIN_HOLD_STEPS), cycles="auto")


def main(args: list[str]) -> None:
    args = list(args)
    lengths_at = _option(args, "--lengths-at")
    terms = _option(args, "--terms")
    waveform_leg = _option(args, "--waveforms")
    try:
        lengths_at_steps = [float(v) * 1e6 for v in lengths_at]
    except ValueError:
        raise InputError(f"--lengths-at {','.join(lengths_at)}: give millions of env steps, e.g. 0.5,1,2") from None
    columns: list[tuple[str, list[tuple[GaitReport, dict | None]]]] = []
    for item in args:
        if item.startswith("--"):
            raise InputError(f"{item}: not an option of this script; it has --lengths-at M,... and --terms NAME,...")
        label, sep, names = item.partition("=")
        if not sep:
            raise InputError(f"{item!r} is not LABEL=RECORD; give e.g. \"clock4 s0=ppo-humanlike-clock4-fast-s0\"")
        columns.append((label, [_load(name) for name in names.split(",")]))
    if not columns:
        raise InputError("no LABEL=RECORD given; give at least one, e.g. \"clock4 s0=ppo-humanlike-clock4-fast-s0\"")
    if waveform_leg:
        _print_waveforms(waveform_leg[0], columns)
        return

    def row(label: str, cell: Callable[[GaitReport, dict | None], str], target: str = "") -> None:
        print(f"| {label} | " + " | ".join(SEEDS.join(cell(g, m) for g, m in members) for _, members in columns)
              + f" | {target} |")

    print("| measure | " + " | ".join(label for label, _ in columns) + " | target |")
    print("| --- | " + " | ".join("---" for _ in columns) + " | --- |")
    row("gate opened / first 1000-step episode (training)", lambda g, m: _milestones(m))
    if lengths_at_steps:
        row(f"training episode length at {' / '.join(lengths_at)}M env steps",
            lambda g, m: " / ".join(_num(_near(m, "episode_length", at), 0) for at in lengths_at_steps))
    if terms:
        row(f"training, last tenth: {' / '.join(f'`{t}`' for t in terms)} per episode",
            lambda g, m: " / ".join(_num(_tail(m, f"reward_{t}"), 1) for t in terms))
    for label, get, target in ROWS:
        row(label, lambda g, m, get=get: get(g), target)

    def unmet(g: GaitReport, m: dict | None) -> str:
        if m is None:
            return ""
        measured = all(g.legs[leg].waveform_rms_deg for leg in LEGS)
        names = unmet_targets(g, HUMAN_KINEMATICS_TARGETS if measured else HUMANLIKE_WALK_TARGETS)
        return (", ".join(names) if names else "**none**") + ("" if measured else " (kinematics not measured)")

    row("targets unmet (issue 6, a walk, issue 15)", unmet)


WAVEFORM_POINTS = range(0, 101, 10)


def _print_waveforms(leg: str, columns: list[tuple[str, list[tuple[GaitReport, dict | None]]]]) -> None:
    from planargait.gait.kinematics import ankle_angle_deg, knee_flexion_deg
    from planargait.gait.reference import human_kinematic_reference

    if leg not in LEGS:
        raise InputError(f"--waveforms {leg}: give a leg, left or right")
    elevations = {"human": human_kinematic_reference().mean_deg}  # (101, 3): thigh, shank, foot
    for label, members in columns:
        if len(members) != 1 or not members[0][0].legs[leg].waveform_deg:
            raise InputError(f"{label}: --waveforms needs one record with kinematic measures per column")
        waveform = members[0][0].legs[leg].waveform_deg
        elevations[label] = np.column_stack([waveform[segment] for segment in ("thigh", "shank", "foot")])
    series = {label: (e[:, 0], e[:, 2], knee_flexion_deg(e), ankle_angle_deg(e)) for label, e in elevations.items()}
    print("| % of cycle | " + " | ".join(str(point) for point in WAVEFORM_POINTS) + " |")
    print("| --- |" + " --- |" * len(WAVEFORM_POINTS))
    for index, quantity in enumerate(("thigh", "foot", "knee flexion", "ankle, dorsiflexion +")):
        for label, values in series.items():
            cells = " | ".join(_num(float(values[index][point]), 0) for point in WAVEFORM_POINTS)
            print(f"| {quantity}, {label} (deg) | {cells} |")


def _load(name: str) -> tuple[GaitReport, dict | None]:
    if name.startswith("human:"):
        return _human_report(name), None
    folder = Path(name) if Path(name).is_dir() else RECORDS / name
    record = RunLayout(folder)
    if not record.evaluation.gait.is_file():
        raise InputError(f"{folder}: no evaluation/gait.json; record it with scripts/record_run.py")
    metrics = read_metrics(record.metrics)
    if metrics is not None and record.starts_summary.is_file():  # TrainConfig.starts: which start was kept
        metrics["starts"] = json.loads(record.starts_summary.read_text())
    if metrics is not None and record.config.is_file():
        metrics["train_episode_steps"] = int(tomllib.loads(record.config.read_text()).get("train_episode_steps", 0))
    return GaitReport.load(record.evaluation.gait), metrics


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    from planargait.errors import run_script

    run_script(main, sys.argv[1:])
