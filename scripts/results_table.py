"""The RESULTS.md table: per method and learner, mean ± sd across seeds, beside the paper and human values.

Usage: .venv/bin/python scripts/results_table.py [--method=LABEL] RUN [RUN ...] [--method=LABEL RUN ...]
       .venv/bin/python scripts/results_table.py --sweep=PREFIX
(each run evaluated: RUN/evaluation/gait.json; --sweep=PREFIX takes every complete record under
results/records/ named PREFIX-*, one column per sweep condition)

Runs are grouped by method (preset, algo, target speed, weight overrides) from
their config.toml, or by the --method=LABEL given before them; each group's seeds are
aggregated with planargait.evaluate.aggregate (means, spread = sd across seeds).
Prints Markdown.
"""

from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

from planargait.evaluate import aggregate
from planargait.evaluate.records import condition_of, sweep_records
from planargait.gait.angles import LEG_NAMES as LEGS
from planargait.gait.report import GaitReport
from planargait.gait.reference import PAPER_PV, human_kinematic_reference, human_reference_pv
from planargait.layout import RunLayout
from planargait.learn.config import load_config_file

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"

ROWS = [
    ("PV1 / PV2 / PV3 left (%)", lambda g: g.legs["left"].pv),
    ("PV1 / PV2 / PV3 right (%)", lambda g: g.legs["right"].pv),
    ("PV1 asymmetry (left − right)", lambda g: g.symmetry.pv1_diff),
    ("heel-strike ratio L / R", lambda g: [g.legs[k].heel_strike_ratio for k in LEGS]),
    ("toe-off ratio L / R", lambda g: [g.legs[k].toe_off_ratio for k in LEGS]),
    ("flat-foot ratio L / R", lambda g: [g.legs[k].flat_foot_ratio for k in LEGS]),
    ("speed (m/s)", lambda g: g.speed_mps),
    ("distance (m)", lambda g: g.distance_m),
    ("duty factor", lambda g: g.duty_factor),
    ("cadence (steps/min)", lambda g: g.cadence_spm),
    # Far from 1 when the feet land unevenly, as in a two-footed hop that meets every event target.
    ("step-time ratio L / R", lambda g: g.symmetry.step_time_ratio),
    ("cost of transport", lambda g: g.cost_of_transport),
    # Kinematic likeness against the bundled human trials (SPEC 2.6).
    *((f"{segment} waveform RMS (deg) / r, L / R",
       (lambda seg: lambda g: [v for k in LEGS
                               for v in (g.legs[k].waveform_rms_deg[seg], g.legs[k].waveform_r[seg])])(segment))
      for segment in ("thigh", "shank", "foot")),
    ("knee peak (deg) L / R", lambda g: [g.legs[k].knee_peak_deg for k in LEGS]),
    ("torso pitch mean / range (deg)", lambda g: [g.torso_pitch_mean_deg, g.torso_pitch_range_deg]),
]
"""(label, value of a GaitReport): each row reads the mean report and its spread with the same getter."""


def _fmt(mean, spread) -> str:
    if isinstance(mean, list) and all(m is None for m in mean):
        return "n/a"
    if isinstance(mean, list):
        return " / ".join(_fmt(m, s) for m, s in zip(mean, spread or [None] * len(mean)))
    if mean is None:
        return "n/a"
    return f"{mean:.2f}" + (f" ± {spread:.2f}" if spread else "")


def _method(config) -> str:
    """Preset, learner and whatever departs from the preset's defaults (target speed, weights)."""
    extras = [f"{k}={v:g}" for k, v in sorted(config.reward_weights.items())]
    speed = config.env.target_speed_mps
    if speed is not None:
        extras.insert(0, f"{speed:g} m/s")
    if config.env.backend != "pybullet":
        extras.insert(0, config.env.backend)
    return f"{config.preset} ({config.algo}{', ' if extras else ''}{', '.join(extras)})"


def main(args: list[str]) -> None:
    groups: dict[str, list[GaitReport]] = defaultdict(list)
    label = None
    for arg in args:
        if arg.startswith("--method="):
            label = arg.split("=", 1)[1]
            continue
        if arg.startswith("--sweep="):
            prefix = arg.split("=", 1)[1]
            folders = sweep_records(RECORDS, prefix)
            if not folders:
                sys.exit(f"no complete record named {prefix}-* under {RECORDS}; run the sweep with --records")
            for record in map(RunLayout, folders):
                config = load_config_file(record.config)
                groups[condition_of(record.path.name, config.preset)].append(GaitReport.load(record.evaluation.gait))
            continue
        run = RunLayout(Path(arg))
        if not run.evaluation.is_evaluation():
            sys.exit(f"{run.path}: not evaluated yet; run: planargait evaluate {run.path} --episodes 5 --seed 0")
        config = load_config_file(run.config)
        groups[label or _method(config)].append(GaitReport.load(run.evaluation.gait))
    columns = sorted(groups)
    print("| measure | " + " | ".join(f"{c}, {len(groups[c])} seed{'s' if len(groups[c]) > 1 else ''}" for c in columns) + " |")
    print("|---|" + "---|" * len(columns))
    # Seeds of one method: the mean of their evaluations' means, spread = sd across seeds.
    summaries = {c: GaitReport.from_dict(aggregate([g.to_dict() for g in groups[c]], source=c)) for c in columns}
    engines = [summaries[c].engine or "pybullet (before 0.3: not recorded)" for c in columns]
    print("| physics engine | " + " | ".join(engines) + " |")
    for label, get in ROWS:
        cells = []
        for column in columns:
            summary = summaries[column]
            try:
                cells.append(_fmt(get(summary), get(summary.spread)))
            except (KeyError, TypeError, AttributeError):
                cells.append("n/a")
        print(f"| {label} | " + " | ".join(cells) + " |")
    falls = []
    for column in columns:
        counts = [g.falls for g in groups[column]]
        falls.append(" + ".join(str(c) for c in counts) + f" of {sum(g.episodes for g in groups[column])}")
    print("| episodes that fell (per seed) | " + " | ".join(falls) + " |")
    print()
    for key, table in (("proposed", 5), ("comparative", 6), ("human_hard", 1), ("human_soft", 1)):
        pv = PAPER_PV[key]
        print(f"- paper {key} (its Table {table}): left {pv['left']}, right {pv['right']}")
    for name in ("walk1", "walk2"):
        print(f"- bundled {name} (whole trial): " + ", ".join(
            f"{leg} {tuple(round(v, 1) for v in values)}" for leg, values in human_reference_pv(name).items()))
    reference = human_kinematic_reference()
    print(f"- kinematic reference, {reference.name}: " + ", ".join(
        f"{key} {mean:.0f} ± {sd:.0f}" for key, (mean, sd) in reference.measures.items()))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    from planargait.errors import run_script

    run_script(main, sys.argv[1:])
