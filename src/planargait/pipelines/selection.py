"""A run's checkpoints evaluated on validation reset seeds, and the most human one chosen (issue 15).

Each checkpoint is evaluated on the reset seeds SEED..SEED+EPISODES-1 (validation seeds, never the held-out
1000-1019 that records report) into ``RUN/validation-SEED-EPISODES/<checkpoint>/``, reused when it is there,
and gets one row of ``validation.csv``: its env steps, the targets it misses (a set of
:data:`planargait.evaluate.targets.TARGET_SETS`), its falls, its mean waveform RMS, and how its gait moves
along training (:func:`gait_along_training`). The chosen checkpoint misses the fewest targets, then falls
least, then has the lowest mean RMS (:func:`planargait.evaluate.targets.target_rank`); of equals, the later.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planargait.atomic import atomic_write_text
from planargait.errors import InputError
from planargait.evaluate.records import refuse_held_out_seeds
from planargait.evaluate.targets import TARGET_SETS, target_rank, torso_pitch_reading, unmet_targets
from planargait.gait.report import GaitReport
from planargait.layout import EvaluationLayout, checkpoint_step
from planargait.learn.rollout import thigh_at_60pct_deg, worst_pv3_percent, worst_waveform_rms_deg
from planargait.learn.runs import RunDir, checkpoint_as_run


@dataclass
class Validation:
    """Every checkpoint's row (``rows``), the chosen one (``best``) and the table as written (``table``)."""

    rows: list[dict[str, Any]]
    best: dict[str, Any]
    table: str
    path: Path


def _rounded(value: float | None) -> float | str:
    return "" if value is None or not math.isfinite(value) else round(value, 2)


def gait_along_training(summary: GaitReport) -> dict[str, float | str]:
    """The columns that follow a gait along training: speed, the start gate's measures (the worst segment's
    and leg's waveform RMS, the worse leg's PV3), the cycle-mean thigh elevation at 60 % of the cycle over
    both legs (the human's is -13 deg, still behind the hip before toe off; a walker that swings early has it
    ahead), and the torso's pitch range (episode means of each episode's min and max, as the torso target
    reads them)."""
    return {"speed_mps": _rounded(summary.speed_mps),
            "worst_waveform_rms_deg": _rounded(worst_waveform_rms_deg([summary])),
            "worst_pv3_percent": _rounded(worst_pv3_percent([summary])),
            "thigh_at_60pct_deg": _rounded(thigh_at_60pct_deg([summary])),
            **dict(zip(("torso_pitch_min_deg", "torso_pitch_max_deg"), map(_rounded, torso_pitch_reading(summary))))}


def check_validation_settings(seed: int, episodes: int, targets: str, every: int) -> None:
    """Refuse held-out seeds, an unknown set of targets and a bad ``every``, each in one line."""
    refuse_held_out_seeds(seed, episodes, "validate on others (default 100-109)")
    if targets not in TARGET_SETS:
        raise InputError(f"targets {targets!r}: no such set of targets; give one of {', '.join(TARGET_SETS)}")
    if every < 1:
        raise InputError(f"every {every}: give a whole number of 1 or more (1 evaluates every checkpoint)")


def validate_checkpoints(run: Path, seed: int = 100, episodes: int = 10, targets: str = "kinematics",
                         every: int = 1, progress: bool = True) -> Validation:
    """Evaluate each ``every``-th checkpoint of ``run`` (counted back from the newest, which is always one)
    and choose; writes ``RUN/validation-SEED-EPISODES/validation.csv``."""
    check_validation_settings(seed, episodes, targets, every)
    checkpoints = RunDir(run).checkpoints() if run.is_dir() else []
    if not checkpoints:
        raise InputError(f"{run}: no checkpoints (RUN/checkpoints/ckpt_*.safetensors); give a training run's folder")
    checkpoints = checkpoints[::-1][::every][::-1]
    from rich.progress import track

    folder = run / f"validation-{seed}-{episodes}"
    rows = [{"env_steps": checkpoint_step(checkpoint), "checkpoint": checkpoint.name,
             **validation_row(checkpoint, folder / checkpoint.stem, seed, episodes, targets)}
            for checkpoint in track(checkpoints, description=f"validating {len(checkpoints)} checkpoints",
                                    disable=not progress)]
    best = min(reversed(rows), key=rank)
    return Validation(rows, best, *_write_table(rows, best, folder / "validation.csv"))


def validation_row(policy: Path, out: Path, seed: int, episodes: int, targets: str) -> dict[str, Any]:
    """One policy (a checkpoint or a run folder) evaluated into ``out`` (reused when it is there): the targets
    it misses, its falls, its mean waveform RMS and :func:`gait_along_training`."""
    from planargait.pipelines.evaluation import evaluate

    if not EvaluationLayout(out).is_evaluation():
        evaluate(policy, out=out, episodes=episodes, seed=seed, figures=False)
    summary = GaitReport.load(EvaluationLayout(out).gait)  # parsed once for the rank and the names
    missed, falls, mean_rms = target_rank(summary, TARGET_SETS[targets])
    return {"targets_missed": missed, "falls": falls, "mean_waveform_rms_deg": round(mean_rms, 2),
            "missed": " ".join(unmet_targets(summary, TARGET_SETS[targets])), **gait_along_training(summary)}


def rank(row: dict[str, Any]) -> tuple:
    """The order of the choice: fewest targets missed, then fewest falls, then the lowest mean waveform RMS."""
    return row["targets_missed"], row["falls"], row["mean_waveform_rms_deg"]


def _write_table(rows: list[dict[str, Any]], best: dict[str, Any], path: Path) -> tuple[str, Path]:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=[*rows[0], "chosen"], lineterminator="\n")
    writer.writeheader()
    writer.writerows({**row, "chosen": row is best} for row in rows)
    atomic_write_text(path, buffer.getvalue())
    return buffer.getvalue(), path


def choose_among(runs: dict[str, Path], folder: Path, seed: int, episodes: int, targets: str) -> Validation:
    """Each named run's policy evaluated on the validation seeds (into ``RUN/validation-SEED-EPISODES-final``), and
    the one that misses the fewest targets chosen, then falls least, then has the lowest mean RMS; of equals, the
    first; the table is ``FOLDER/alternatives.csv``."""
    check_validation_settings(seed, episodes, targets, 1)
    rows = [{"alternative": name, **validation_row(run, run / f"validation-{seed}-{episodes}-final", seed, episodes,
                                                   targets)} for name, run in runs.items()]
    best = min(rows, key=rank)
    return Validation(rows, best, *_write_table(rows, best, folder / "alternatives.csv"))


def select_checkpoint(run: Path, validation: Validation, out: Path, into: bool = False) -> int:
    """Make ``out`` a run folder of the chosen checkpoint, its validation table beside it; its env steps."""
    return checkpoint_as_run(run, run / "checkpoints" / validation.best["checkpoint"], out,
                             selection=validation.table, into=into)
