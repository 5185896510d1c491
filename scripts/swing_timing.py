"""When the stance thigh stops extending, across the humanlike walkers of every record (issue 15's early swing).

Usage: .venv/bin/python scripts/swing_timing.py [--match REGEX] [--csv OUT.csv]

Takes every record under results/records/ of the humanlike preset evaluated on the held-out reset seeds
(1000-1019) that walks near the human's pace: at most 20 % of episodes fallen, 1.1-1.5 m/s, steps of
0.55-0.8 m, 95-125 steps/min. Records whose gait report equals an earlier one (the same policy recorded
twice) count once. For each, from the cycle-mean thigh elevation (mean of legs, heel strike to heel strike):
the thigh at 60 % of the cycle (the start gate's measure), its minimum (the end of the hip's extension) and
where in the cycle it falls; beside them the hip range, the knee at loading, the ankle at toe off and the
duty factor, and whether the record meets every target of issues 6 and 15. Prints one line per measure:
its Pearson r with the thigh at 60 % over the records, and its range among the records that meet every
target and among those that miss the thigh's waveform target (RMS <= 10 deg, r >= 0.9), beside the
human reference's.
With --match, only the records whose names match REGEX (re.search); with --csv, writes one row per record.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import re
from pathlib import Path

import numpy as np

from planargait.atomic import atomic_write_text
from planargait.errors import InputError
from planargait.evaluate.records import HELD_OUT_SEEDS
from planargait.evaluate.targets import HUMAN_KINEMATICS_TARGETS, unmet_targets
from planargait.gait.reference import human_kinematic_reference
from planargait.gait.report import GaitReport
from planargait.layout import RunLayout
from planargait.learn.rollout import thigh_at_60pct_deg

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"
LEGS = ("left", "right")
MEASURES = ("thigh_min_deg", "thigh_min_pct", "hip_range_deg", "knee_loading_deg", "ankle_toe_off_deg",
            "duty_factor", "speed_mps")


def _row(name: str, data: dict) -> dict | None:
    if data.get("preset") != "humanlike" or data.get("seeds", [None])[0] != HELD_OUT_SEEDS[0]:
        return None
    report = GaitReport.from_dict(data)
    legs = [report.legs[leg] for leg in LEGS]
    if any(not leg.waveform_deg for leg in legs):
        return None
    if not (report.fall_rate <= 0.2 and 1.1 <= report.speed_mps <= 1.5 and 0.55 <= report.step_length_m <= 0.8
            and 95 <= report.cadence_spm <= 125):
        return None
    thigh = np.mean([leg.waveform_deg["thigh"] for leg in legs], axis=0)
    missed = unmet_targets(report, HUMAN_KINEMATICS_TARGETS)
    return {
        "record": name,
        "thigh_at_60pct_deg": thigh_at_60pct_deg([report]),
        "thigh_min_deg": float(thigh.min()),
        "thigh_min_pct": int(np.argmin(thigh)),
        "hip_range_deg": float(np.mean([leg.hip_range_deg for leg in legs])),
        "knee_loading_deg": float(np.mean([leg.knee_loading_deg for leg in legs])),
        "ankle_toe_off_deg": float(np.mean([leg.ankle_toe_off_deg for leg in legs])),
        "duty_factor": report.duty_factor,
        "speed_mps": report.speed_mps,
        "meets_every_target": not missed,
        "misses_thigh_waveform": "thigh_waveform" in missed,
    }


def walkers(match: str = "") -> list[dict]:
    rows, seen = [], set()
    for folder in sorted(RECORDS.iterdir()):
        gait = RunLayout(folder).evaluation.gait
        if not re.search(match, folder.name) or not gait.is_file():
            continue
        data = json.loads(gait.read_text())
        fingerprint = json.dumps({k: v for k, v in data.items() if k not in ("source", "policy")}, sort_keys=True)
        if fingerprint in seen:
            continue
        seen.add(fingerprint)
        row = _row(folder.name, data)
        if row is not None:
            rows.append(row)
    return rows


def _span(values: list[float], digits: int) -> str:
    return f"{min(values):.{digits}f}..{max(values):.{digits}f}" if values else "n/a"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--match", default="", help="only records whose names match this regular expression")
    parser.add_argument("--csv", type=Path, default=None)
    args = parser.parse_args()
    try:
        re.compile(args.match)
    except re.error as error:
        raise InputError(f"--match {args.match!r} is not a regular expression ({error}); give e.g. 'pd3[0-9]-'") from None
    rows = walkers(args.match)
    if len(rows) < 3:
        raise InputError(f"{len(rows)} walkers match {args.match!r}; give a pattern that matches at least 3")
    human = human_kinematic_reference()
    human_thigh = human.mean_deg[:, 0]
    human_values = {"thigh_min_deg": float(human_thigh.min()), "thigh_min_pct": float(np.argmin(human_thigh)),
                    "hip_range_deg": human.measures["hip_range_deg"][0],
                    "knee_loading_deg": human.measures["knee_loading_deg"][0],
                    "ankle_toe_off_deg": human.measures["ankle_toe_off_deg"][0]}
    within = [r for r in rows if r["meets_every_target"]]
    off = [r for r in rows if r["misses_thigh_waveform"]]
    thigh = np.array([r["thigh_at_60pct_deg"] for r in rows])
    print(f"{len(rows)} walkers ({len(within)} within every target, {len(off)} that miss the thigh's waveform "
          f"target); the human's thigh at 60 %: {human_thigh[60]:.1f} deg")
    print("measure, r with the thigh at 60 %, within every target, missing the thigh's waveform, human")
    for key in MEASURES:
        values = np.array([r[key] for r in rows], dtype=float)
        digits = 0 if key == "thigh_min_pct" else 2 if key in ("duty_factor", "speed_mps") else 1
        r = float(np.corrcoef(thigh, values)[0, 1])
        human_value = f"{human_values[key]:.{digits}f}" if key in human_values else "n/a"
        print(f"{key}, {r:+.2f}, {_span([w[key] for w in within], digits)}, {_span([w[key] for w in off], digits)}, "
              f"{human_value}")
    if args.csv is not None:
        table = io.StringIO()
        writer = csv.DictWriter(table, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows({k: round(v, 3) if isinstance(v, float) else v for k, v in r.items()} for r in rows)
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.csv, table.getvalue())


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
