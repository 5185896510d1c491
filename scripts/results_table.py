"""The RESULTS.md table: per method and learner, mean ± sd across seeds, beside the paper and human values.

Usage: .venv/bin/python scripts/results_table.py [--method=LABEL] RUN [RUN ...] [--method=LABEL RUN ...]
(each run evaluated: RUN/evaluation/gait.json)

Runs are grouped by method (preset, algo, target speed, weight overrides) from
their config.toml, or by the --method=LABEL given before them; each group's seeds are
aggregated with planargait.evaluate.aggregate (means, spread = sd across seeds).
Prints Markdown.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

from planargait.evaluate import aggregate
from planargait.gait.reference import PAPER_PV, human_kinematic_reference, human_reference_pv
from planargait.learn.config import load_config_file

ROWS = [
    ("PV1 / PV2 / PV3 left (%)", lambda g: g["legs"]["left"]["pv"], lambda s: s["legs"]["left"]["pv"]),
    ("PV1 / PV2 / PV3 right (%)", lambda g: g["legs"]["right"]["pv"], lambda s: s["legs"]["right"]["pv"]),
    ("PV1 asymmetry (left − right)", lambda g: g["symmetry"]["pv1_diff"], lambda s: s["symmetry"]["pv1_diff"]),
    ("heel-strike ratio L / R", lambda g: [g["legs"][k]["heel_strike_ratio"] for k in ("left", "right")],
     lambda s: [s["legs"][k]["heel_strike_ratio"] for k in ("left", "right")]),
    ("toe-off ratio L / R", lambda g: [g["legs"][k]["toe_off_ratio"] for k in ("left", "right")],
     lambda s: [s["legs"][k]["toe_off_ratio"] for k in ("left", "right")]),
    ("flat-foot ratio L / R", lambda g: [g["legs"][k]["flat_foot_ratio"] for k in ("left", "right")],
     lambda s: [s["legs"][k]["flat_foot_ratio"] for k in ("left", "right")]),
    ("speed (m/s)", lambda g: g["speed_mps"], lambda s: s["speed_mps"]),
    ("distance (m)", lambda g: g["distance_m"], lambda s: s["distance_m"]),
    ("duty factor", lambda g: g["duty_factor"], lambda s: s["duty_factor"]),
    ("cadence (steps/min)", lambda g: g["cadence_spm"], lambda s: s["cadence_spm"]),
    # Far from 1 when the feet land unevenly, as in a two-footed hop that meets every event target.
    ("step-time ratio L / R", lambda g: g["symmetry"]["step_time_ratio"], lambda s: s["symmetry"]["step_time_ratio"]),
    ("cost of transport", lambda g: g["cost_of_transport"], lambda s: s["cost_of_transport"]),
    # Kinematic likeness against the bundled human trials (SPEC 2.6).
    *((f"{segment} waveform RMS (deg) / r, L / R",
       (lambda seg: lambda g: [v for k in ("left", "right")
                               for v in (g["legs"][k]["waveform_rms_deg"][seg], g["legs"][k]["waveform_r"][seg])])(segment),
       (lambda seg: lambda s: [v for k in ("left", "right")
                               for v in (s["legs"][k]["waveform_rms_deg"][seg], s["legs"][k]["waveform_r"][seg])])(segment))
      for segment in ("thigh", "shank", "foot")),
    ("knee peak (deg) L / R", lambda g: [g["legs"][k]["knee_peak_deg"] for k in ("left", "right")],
     lambda s: [s["legs"][k]["knee_peak_deg"] for k in ("left", "right")]),
    ("torso pitch mean / range (deg)", lambda g: [g["torso_pitch_mean_deg"], g["torso_pitch_range_deg"]],
     lambda s: [s["torso_pitch_mean_deg"], s["torso_pitch_range_deg"]]),
]


def _fmt(mean, spread) -> str:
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
    groups: dict[str, list[dict]] = defaultdict(list)
    label = None
    for arg in args:
        if arg.startswith("--method="):
            label = arg.split("=", 1)[1]
            continue
        path = Path(arg)
        if not (path / "evaluation" / "gait.json").is_file():
            sys.exit(f"{path}: not evaluated yet; run: planargait evaluate {path} --episodes 5 --seed 0")
        config = load_config_file(path / "config.toml")
        groups[label or _method(config)].append(json.loads((path / "evaluation" / "gait.json").read_text()))
    columns = sorted(groups)
    print("| measure | " + " | ".join(f"{c}, {len(groups[c])} seed{'s' if len(groups[c]) > 1 else ''}" for c in columns) + " |")
    print("|---|" + "---|" * len(columns))
    engines = [aggregate(groups[c], source=c).get("engine") or "pybullet (before 0.3: not recorded)" for c in columns]
    print("| physics engine | " + " | ".join(engines) + " |")
    for label, get, get_spread in ROWS:
        cells = []
        for column in columns:
            summary = aggregate(groups[column], source=column)
            try:
                cells.append(_fmt(get(summary), get_spread(summary["spread"])))
            except (KeyError, TypeError):
                cells.append("n/a")
        print(f"| {label} | " + " | ".join(cells) + " |")
    falls = []
    for column in columns:
        counts = [g["falls"] for g in groups[column]]
        falls.append(" + ".join(str(c) for c in counts) + f" of {sum(g['episodes'] for g in groups[column])}")
    print("| episodes that fell (per seed) | " + " | ".join(falls) + " |")
    print()
    for key in ("proposed", "comparative", "human_hard", "human_soft"):
        pv = PAPER_PV[key]
        print(f"- paper {key}: left {pv['left']}, right {pv['right']}")
    for name in ("walk1", "walk2"):
        print(f"- bundled {name} (whole trial): " + ", ".join(
            f"{leg} {tuple(round(v, 1) for v in values)}" for leg, values in human_reference_pv(name).items()))
    reference = human_kinematic_reference()
    print(f"- kinematic reference, {reference.name}: " + ", ".join(
        f"{key} {mean:.0f} ± {sd:.0f}" for key, (mean, sd) in reference.measures.items()))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
