"""Experiment records: the compact data behind every published number, without checkpoints.

A record ``results/records/<name>/`` holds ``config.toml`` (the full TrainConfig),
``metrics.csv`` thinned to at most 2,000 rows (evenly, keeping the first and last),
``pipeline.json`` (env steps, wall time and steps/s of the training) and, when the
run was evaluated, ``evaluation/episodes.csv`` and ``evaluation/gait.json``.
"""

from __future__ import annotations

import csv
import io
import json
import re
import shutil
from pathlib import Path

from planargait.errors import InputError
from planargait.atomic import atomic_write_text
from planargait.layout import EvaluationLayout, RunLayout

MAX_ROWS = 2000
HELD_OUT_SEEDS = range(1000, 1020)  # the reset seeds that records report on, never chosen on


def refuse_held_out_seeds(seed: int, episodes: int, default: str) -> None:
    """An InputError if the reset seeds ``seed``..``seed + episodes - 1`` reach the held-out ones
    (``default``: the validation seeds to suggest instead)."""
    if seed <= HELD_OUT_SEEDS[-1] and seed + episodes - 1 >= HELD_OUT_SEEDS[0]:
        raise InputError(f"--seed {seed} --episodes {episodes} reaches the held-out seeds {HELD_OUT_SEEDS[0]}-"
                         f"{HELD_OUT_SEEDS[-1]}; {default}")


def thin_metrics(text: str, max_rows: int = MAX_ROWS) -> str:
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], [r for r in rows[1:] if r]
    if len(body) > max_rows:
        step = (len(body) - 1) / (max_rows - 1)
        body = [body[round(i * step)] for i in range(max_rows)]
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows([header, *body])
    return buffer.getvalue()


def record_name(prefix: str, trial_id: str) -> str:
    """A record folder name for a sweep trial: ``prefix-condition-walks-seed-0``."""
    return re.sub(r"[^A-Za-z0-9.-]+", "-", f"{prefix}-{trial_id}").strip("-")


def condition_of(record_name: str, preset: str) -> str:
    """The sweep condition a record's name carries (record names turn its _ into -), else the preset."""
    match = re.search(r"-condition-(.+)-seed-\d+$", record_name)
    return match.group(1).replace("-", "_") if match else preset


def sweep_records(records: Path, prefix: str) -> list[Path]:
    """The complete records of the sweep whose record prefix is ``prefix``, in name order.

    Records still being written (no ``evaluation/gait.json`` yet) are left out."""
    return sorted(p for p in records.glob(f"{prefix}-*") if is_recorded(p))


def is_recorded(target: Path) -> bool:
    record = RunLayout(target)
    return record.evaluation.gait.is_file() and record.config.is_file()


def _copy_recipe(source: RunLayout, record: RunLayout) -> None:
    """A recipe's run: its plan, each stage's settings, starts and thinned curves, and for a recipe of
    alternatives, each alternative's the same way and the table of the choice."""
    if not source.recipe.is_file():
        return
    record.path.mkdir(parents=True, exist_ok=True)
    atomic_write_text(record.recipe, source.recipe.read_text())
    for stage in sorted(p for p in source.stages.glob("*") if RunLayout(p).config.is_file()):
        made, kept = RunLayout(stage), RunLayout(record.stages / stage.name)
        kept.path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(kept.config, made.config.read_text())
        atomic_write_text(kept.metrics, thin_metrics(made.metrics.read_text()))
        if made.starts_summary.is_file():
            atomic_write_text(kept.starts_summary, made.starts_summary.read_text())
    if source.alternatives_table.is_file():
        atomic_write_text(record.alternatives_table, source.alternatives_table.read_text())
    for alternative in sorted(p for p in source.alternatives.glob("*") if p.is_dir()):
        made, kept = RunLayout(alternative), RunLayout(record.alternatives / alternative.name)
        _copy_recipe(made, kept)
        for choice in (made.selected_from, made.selection):
            if choice.is_file():
                atomic_write_text(kept.path / choice.name, choice.read_text())


def write_record(run: Path, target: Path, evaluation: Path | None) -> Path:
    """Copy the record of ``run`` (and of its ``evaluation`` folder, if any) into ``target``.

    The evaluation's files are written last, so a record with ``evaluation/gait.json``
    is complete (what :func:`is_recorded` checks)."""
    source, record = RunLayout(run), RunLayout(target)
    target.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source.config, record.config)
    metrics = source.metrics.read_text()
    atomic_write_text(record.metrics, thin_metrics(metrics))
    rows = list(csv.DictReader(io.StringIO(metrics)))
    if rows:
        steps, wall = float(rows[-1]["env_steps"]), float(rows[-1]["wall_time_s"])
        first_steps, first_wall = float(rows[0]["env_steps"]), float(rows[0]["wall_time_s"])
        atomic_write_text(target / "pipeline.json", json.dumps({
            "env_steps": steps, "wall_time_s": wall,
            "steps_per_s": (steps - first_steps) / max(wall - first_wall, 1e-9)}, indent=2) + "\n")
    for choice in (source.starts_summary, source.selected_from, source.selection):  # which start, which checkpoint
        if choice.is_file():
            atomic_write_text(record.path / choice.name, choice.read_text())
    _copy_recipe(source, record)
    if evaluation is not None:
        evaluated, kept = EvaluationLayout(evaluation), record.evaluation
        kept.path.mkdir(exist_ok=True)
        atomic_write_text(kept.episodes_csv, evaluated.episodes_csv.read_text())
        atomic_write_text(kept.gait, evaluated.gait.read_text())
    return target
