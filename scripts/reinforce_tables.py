"""Issue 14's tables, from committed records: the walkers, their gaits beside the paper's, the ablation.

Usage:
    .venv/bin/python scripts/reinforce_tables.py walkers "LABEL=RECORD" ...
    .venv/bin/python scripts/reinforce_tables.py paper "LABEL=RECORD" ...
    .venv/bin/python scripts/reinforce_tables.py ablation [--out STEM] SWEEP_FILE
(RECORD: a folder under results/records/)

walkers: per run, the env steps and episodes its record's policy trained for (a first walker: when it
first walked on the validation seeds), and its held-out episodes that walk (the full length, no fall,
at least 0.5 m/s; issue 14's test), stand (the full length, slower) and fall.

paper: the measures of the paper's Tables 5 and 6, each record beside the paper's column of its preset.

ablation: one row per condition of a sweep whose trials write records (results/records/<prefix>-<trial
id>; a trial without one is shown as not run). Per trial: the env steps to its first training episode
of the full length, the mean return and steps per episode over the last tenth of its env steps, and the
held-out walks, falls, distance and speed; each cell the seeds' values in order (``a ; b``, a dash for a
seed not recorded yet). With --out,
STEM.json (every number behind the table) and STEM.png/.svg (steps per episode, return and policy loss
against env steps, mean and spread across seeds per condition).
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from planargait.evaluate.records import record_name
from planargait.layout import RunLayout
from planargait.report.curves import read_metrics
from planargait.sim import MAX_EPISODE_STEPS
from planargait.sweep.spec import load_sweep

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"
WALK_SPEED_MPS = 0.5
LEGS = ("left", "right")


def _float(text: str | None) -> float:
    """A CSV cell as a number (an empty cell, as NaN is written, or a missing one: NaN)."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def _mean(values: list[float]) -> float | None:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else None


def trial_numbers(record: Path, episode_steps: int) -> dict[str, Any]:
    """One record's numbers; None where its data have none (no finite value), never NaN."""
    from planargait.errors import InputError

    metrics = read_metrics(RunLayout(record).metrics)
    steps, lengths, returns = metrics["env_steps"], metrics["episode_length"], metrics["return"]
    full = np.flatnonzero(lengths >= episode_steps)
    tail = steps >= steps[-1] * 0.9
    episodes_csv = RunLayout(record).evaluation.path / "episodes.csv"
    if not episodes_csv.is_file():
        raise InputError(f"{record}: no evaluation/episodes.csv; record the run again with scripts/record_run.py")
    with open(episodes_csv, newline="") as handle:
        episodes = list(csv.DictReader(handle))
    fell = [row["fell"] == "True" for row in episodes]
    walks = [not f and _float(row["steps"]) >= episode_steps and _float(row["speed_mps"]) >= WALK_SPEED_MPS
             for f, row in zip(fell, episodes)]
    return {
        "record": record.name,
        "env_steps": int(steps[-1]),
        "episodes": int(metrics["episodes"][-1]),
        "first_full_episode_env_steps": int(steps[full[0]]) if full.size else None,
        "final_return": _mean(list(returns[tail])),
        "final_steps_per_episode": _mean(list(lengths[tail])),
        "held_out_episodes": len(episodes),
        "held_out_falls": int(sum(fell)),
        "held_out_walks": int(sum(walks)),
        "walk_speeds_mps": [_float(row["speed_mps"]) for w, row in zip(walks, episodes) if w],
        "held_out_steps_mean": _mean([_float(r["steps"]) for r in episodes]),
        "held_out_distance_m": _mean([_float(r["distance_m"]) for r in episodes]),
        "held_out_speed_mps": _mean([_float(r["speed_mps"]) for r in episodes]),
    }


def _fmt(digits: int, scale: float = 1.0, none: str = "n/a"):
    return lambda v: none if v is None else f"{v / scale:.{digits}f}"


SEEDS = " ; "  # between the seeds of a condition, in the sweep's order
NOT_RUN = "–"


def columns(episode_steps: int, eval_episodes: int) -> list[tuple[str, str | None, Any]]:
    return [
        (f"first {episode_steps}-step training episode (M env steps)", "first_full_episode_env_steps",
         _fmt(2, 1e6, none="never")),
        ("return, last tenth", "final_return", _fmt(0)),
        ("steps per episode, last tenth", "final_steps_per_episode", _fmt(0)),
        (f"held out: walk / fall (of {eval_episodes})", None, lambda t: f"{t['held_out_walks']} / {t['held_out_falls']}"),
        ("held out: distance (m)", "held_out_distance_m", _fmt(1)),
        ("held out: speed (m/s)", "held_out_speed_mps", _fmt(2)),
    ]


def markdown(table: dict[str, list[dict[str, Any] | None]], episode_steps: int = MAX_EPISODE_STEPS,
             eval_episodes: int = 20) -> str:
    """Each cell the seeds' values in the sweep's order, a seed not yet recorded as a dash."""
    layout = columns(episode_steps, eval_episodes)
    lines = ["| condition | seeds | " + " | ".join(c[0] for c in layout) + " |",
             "| --- | --- | " + " | ".join("---" for _ in layout) + " |"]
    for condition, trials in table.items():
        done = [t for t in trials if t is not None]
        cells = []
        for _, key, fmt in layout:
            if not done:
                cells.append("not run")
                continue
            cells.append(SEEDS.join(NOT_RUN if t is None else fmt(t) if key is None else fmt(t[key]) for t in trials))
        lines.append(f"| `{condition}` | {len(done)} of {len(trials)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _records(items: list[str], records: Path) -> list[tuple[str, Path]]:
    from planargait.errors import InputError

    out = []
    for item in items:
        label, sep, name = item.partition("=")
        if not sep or not RunLayout(records / name).evaluation.gait.is_file():
            raise InputError(f"{item!r}: give LABEL=RECORD, RECORD an evaluated folder under {records}")
        out.append((label, records / name))
    return out


def walkers(args) -> None:
    print("| run | its record ends at (env steps) | episodes (share of 500,000) | held out: walk (their speeds, m/s) "
          "| full length, < 0.5 m/s | fall |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, record in _records(args.records_, args.records):
        numbers = trial_numbers(record, MAX_EPISODE_STEPS)
        speeds = numbers["walk_speeds_mps"]
        spread = f" ({min(speeds):.2f}-{max(speeds):.2f})" if speeds else ""
        stand = numbers["held_out_episodes"] - numbers["held_out_walks"] - numbers["held_out_falls"]  # full, slow
        print(f"| {label} | {numbers['env_steps'] / 1e6:.2f}M | {numbers['episodes']:,} "
              f"({numbers['episodes'] / 5000:.1f} %) | {numbers['held_out_walks']} of {numbers['held_out_episodes']}"
              f"{spread} | {stand} | {numbers['held_out_falls']} |")


def paper(args) -> None:
    from planargait.gait.reference import PAPER_PV
    from planargait.gait.report import GaitReport
    from planargait.learn.config import load_config_file

    columns = []
    for label, record in _records(args.records_, args.records):
        preset = load_config_file(RunLayout(record).config).preset
        table = {"proposed": "Table 5", "comparative": "Table 6"}.get(preset)
        columns.append((label, GaitReport.load(RunLayout(record).evaluation.gait), preset, table))
    header = []
    for label, _, preset, table in columns:
        header += [label] + ([f"paper {table} ({preset})"] if table else [])
    print("| measure | " + " | ".join(header) + " |")
    print("| --- | " + " | ".join("---" for _ in header) + " |")

    def fmt(values, digits=1):
        return " / ".join("n/a" if v is None else f"{v:.{digits}f}" for v in values)

    rows = [
        ("PV1 / PV2 / PV3 left (%)", lambda g: fmt(g.legs["left"].pv), lambda pv: fmt(pv["left"])),
        ("PV1 / PV2 / PV3 right (%)", lambda g: fmt(g.legs["right"].pv), lambda pv: fmt(pv["right"])),
        ("PV1 asymmetry (points)", lambda g: fmt([g.symmetry.pv1_diff]),
         lambda pv: fmt([abs(pv["left"][0] - pv["right"][0])])),
        ("heel-strike ratio L / R", lambda g: fmt([g.legs[k].heel_strike_ratio for k in LEGS], 2), None),
        ("toe-off ratio L / R", lambda g: fmt([g.legs[k].toe_off_ratio for k in LEGS], 2), None),
        ("speed (m/s), all episodes", lambda g: fmt([g.speed_mps], 2), None),
        ("cadence (steps/min)", lambda g: fmt([g.cadence_spm], 0), None),
        ("knee peak L / R (deg)", lambda g: fmt([g.legs[k].knee_peak_deg for k in LEGS], 0), None),
    ]
    for name, ours, theirs in rows:
        cells = []
        for _, report, preset, table in columns:
            cells.append(ours(report))
            if table:
                cells.append(theirs(PAPER_PV[preset]) if theirs else "")
        print(f"| {name} | " + " | ".join(cells) + " |")


def ablation(args) -> None:
    spec = load_sweep(args.sweep_file)
    if not spec.records_prefix:
        from planargait.errors import InputError

        raise InputError(f"{args.sweep_file} has no [records] prefix; give a sweep whose trials write records")
    table: dict[str, list[dict[str, Any] | None]] = {}
    episode_steps = spec.trials[0].config.env.max_episode_steps or MAX_EPISODE_STEPS
    curves: dict[str, list[dict[str, np.ndarray]]] = {}
    for trial in spec.trials:
        condition = str(trial.params.get("condition", trial.trial_id))
        record = args.records / record_name(spec.records_prefix, trial.trial_id)
        done = RunLayout(record).evaluation.gait.is_file()
        table.setdefault(condition, []).append(trial_numbers(record, episode_steps) if done else None)
        if done:
            curves.setdefault(condition, []).append(read_metrics(RunLayout(record).metrics))
    print(markdown(table, episode_steps, spec.eval_episodes))
    if args.out:
        from planargait.atomic import atomic_write_text
        from planargait.report.curves import learning_curves_figure
        from planargait.report.figures import save_figure

        args.out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out.with_suffix(".json"), json.dumps(table, indent=2) + "\n")
        if curves:
            save_figure(learning_curves_figure(curves, x_key="env_steps"), args.out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--records", type=Path, default=RECORDS)
    commands = parser.add_subparsers(dest="command", required=True)
    for name, run in (("walkers", walkers), ("paper", paper)):
        command = commands.add_parser(name)
        command.add_argument("records_", nargs="+", metavar="LABEL=RECORD")
        command.set_defaults(run=run)
    command = commands.add_parser("ablation")
    command.add_argument("--out", type=Path)
    command.add_argument("sweep_file", type=Path)
    command.set_defaults(run=ablation)
    args = parser.parse_args()
    args.run(args)


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
