"""Carry an unfinished run to another machine through git: its config, newest checkpoint and metrics.

Long REINFORCE runs (issue 14: 20M steps, 2-3 h each) outlive a session, and a later
session may start on a machine without runs/. A resume pack is what ``--resume``
needs and nothing else; it is not a record (records hold no checkpoints) and is
deleted once the run is finished and recorded.

    .venv/bin/python scripts/resume_pack.py pack runs/rf-paper-proposed-s0     # -> results/resume/rf-paper-proposed-s0/
    .venv/bin/python scripts/resume_pack.py unpack rf-paper-proposed-s0 runs/  # -> runs/rf-paper-proposed-s0/
    .venv/bin/planargait train --resume runs/rf-paper-proposed-s0

A sweep's unfinished trial packs under its sweep's name, and unpacks where a new sweep of the same
file resumes it (a recorded trial is skipped, a trial folder with a checkpoint continues from it):

    .venv/bin/python scripts/resume_pack.py pack SWEEPS/reinforce-ablation/trials/TRIAL --name reinforce-ablation/trials/TRIAL
    .venv/bin/python scripts/resume_pack.py unpack reinforce-ablation/trials/TRIAL sweeps_out/
    .venv/bin/planargait sweep sweeps/reinforce_ablation.toml --out sweeps_out/reinforce-ablation --cpus 2

A pack holds config.toml, the newest valid checkpoint (safetensors: never code),
metrics.csv gzipped, starts.json if the run has chosen its start, and note.json (steps, when).
A run still training its starts (``starts`` > 1) packs each start the same way under starts/.

A recipe's folder (``planargait train --recipe``, a sweep trial of a recipe) packs its recipe.json and each
stage under stages/ (and each alternative under alternatives/) the same way; a finished stage keeps its
policy.safetensors, which the next stage starts from, and the last finished one every checkpoint, which the
recipe's choice reads; a finished recipe (an alternative that is a run of its choice) keeps its own files and
only the config, metrics and starts of its stages.
The same command (or sweep) then goes on with it where it was unpacked.
"""

from __future__ import annotations

import argparse
import gzip
import json
import shutil
import time
from pathlib import Path

from planargait.errors import InputError
from planargait.layout import (ALTERNATIVES_DIR, CHECKPOINTS_DIR, CONFIG_FILE, METRICS_FILE, POLICY_FILE,
                               RECIPE_FILE, STAGES_DIR, STARTS_DIR, STARTS_FILE, checkpoint_step)
from planargait.learn.runs import RunDir

PACKS = Path(__file__).resolve().parent.parent / "results" / "resume"
PACKED_METRICS = "metrics.csv.gz"


def pack(run: Path, name: str | None = None) -> Path:
    """Pack ``run`` under ``results/resume/NAME``; a run still training its starts (``starts`` > 1, no
    checkpoint of its own yet) packs each start's folder, which its resume goes on from."""
    if (run / RECIPE_FILE).is_file():
        return _pack_recipe(run, name)
    checkpoint, started = _newest_checkpoint(run), _started(run)
    if checkpoint is None and not started:
        raise InputError(f"{run}: no valid checkpoint to pack; train it until it writes one, or pack another run")
    target = PACKS / (name or run.name)
    if target.exists():
        shutil.rmtree(target)
    _copy_run(run, target, checkpoint)
    note = {"run": run.name, "packed": time.strftime("%Y-%m-%d %H:%M:%S")}
    if checkpoint is not None:
        note.update(checkpoint=checkpoint.name, env_steps=checkpoint_step(checkpoint))
    else:
        note["starts"] = {}
        for start in started:
            found = _newest_checkpoint(start)
            _copy_run(start, target / STARTS_DIR / start.name, found)
            note["starts"][start.name] = 0 if found is None else checkpoint_step(found)
    (target / "note.json").write_text(json.dumps(note, indent=2) + "\n")
    return target


def _pack_recipe(run: Path, name: str | None) -> Path:
    target = PACKS / (name or run.name)
    if target.exists():
        shutil.rmtree(target)
    steps = _copy_recipe(run, target)
    if not any(steps.values()):
        shutil.rmtree(target)
        raise InputError(f"{run}: no stage of this recipe has a valid checkpoint yet; train it until one does")
    (target / "note.json").write_text(json.dumps({"run": run.name, "packed": time.strftime("%Y-%m-%d %H:%M:%S"),
                                                  "stages": steps}, indent=2) + "\n")
    return target


def _copy_recipe(recipe: Path, target: Path, prefix: str = "") -> dict[str, int]:
    """``recipe``'s plan and stages (and alternatives) into ``target``; each stage's packed env steps."""
    target.mkdir(parents=True)
    shutil.copyfile(recipe / RECIPE_FILE, target / RECIPE_FILE)
    finished = json.loads((recipe / RECIPE_FILE).read_text()).get("finished_stages", [])
    done = (recipe / CONFIG_FILE).is_file()  # a finished recipe is a run of its choice: its stages are history
    stages = sorted(p for p in (recipe / STAGES_DIR).glob("*") if (p / CONFIG_FILE).is_file())
    steps = {}
    for stage in stages:
        packed = target / STAGES_DIR / stage.name
        if done:
            _copy_run(stage, packed, None)
        elif stage.name in finished:  # the next stage starts from its policy; the choice reads the last one's
            kept = RunDir(stage).checkpoints() if stage.name == finished[-1] else [_newest_checkpoint(stage)]
            _copy_run(stage, packed, None)
            for checkpoint in kept:
                shutil.copyfile(checkpoint, packed / CHECKPOINTS_DIR / checkpoint.name)
            shutil.copyfile(stage / POLICY_FILE, packed / POLICY_FILE)
        else:
            checkpoint = _newest_checkpoint(stage)
            _copy_run(stage, packed, checkpoint)
            for start in _started(stage):
                _copy_run(start, packed / STARTS_DIR / start.name, _newest_checkpoint(start))
        found = _newest_checkpoint(stage if done else packed)
        steps[f"{prefix}{stage.name}"] = 0 if found is None else checkpoint_step(found)
    for alternative in sorted(p for p in (recipe / ALTERNATIVES_DIR).glob("*") if (p / RECIPE_FILE).is_file()):
        steps.update(_copy_recipe(alternative, target / ALTERNATIVES_DIR / alternative.name, f"{alternative.name}/"))
        for path in alternative.iterdir():  # a finished alternative is a run of its choice: its files come too
            if path.is_file() and path.name not in (RECIPE_FILE, METRICS_FILE):
                shutil.copyfile(path, target / ALTERNATIVES_DIR / alternative.name / path.name)
        if (alternative / METRICS_FILE).is_file() and (alternative / CONFIG_FILE).is_file():
            _gzip(alternative / METRICS_FILE, target / ALTERNATIVES_DIR / alternative.name / PACKED_METRICS)
    return steps


def _restore_recipe(source: Path, target: Path) -> None:
    target.mkdir(parents=True)
    for path in source.iterdir():
        if path.is_file() and path.name not in ("note.json", PACKED_METRICS):
            shutil.copyfile(path, target / path.name)
    if (source / PACKED_METRICS).is_file():
        _gunzip(source / PACKED_METRICS, target / METRICS_FILE)
    for stage in sorted((source / STAGES_DIR).glob("*")):
        _restore_run(stage, target / STAGES_DIR / stage.name)
        if (stage / POLICY_FILE).is_file():
            shutil.copyfile(stage / POLICY_FILE, target / STAGES_DIR / stage.name / POLICY_FILE)
        for start in sorted((stage / STARTS_DIR).glob("*")):
            _restore_run(start, target / STAGES_DIR / stage.name / STARTS_DIR / start.name)
    for alternative in sorted((source / ALTERNATIVES_DIR).glob("*")):
        _restore_recipe(alternative, target / ALTERNATIVES_DIR / alternative.name)


def unpack(name: str, runs: Path) -> Path:
    source = PACKS / name
    target = runs / name
    if (source / RECIPE_FILE).is_file():
        if target.exists():
            raise InputError(f"{target} exists; resume it as it is, or move it away first")
        _restore_recipe(source, target)
        return target
    if not (source / CONFIG_FILE).is_file():
        raise InputError(f"no pack {name!r} in {PACKS}; name one of its folders (ls {PACKS})")
    if target.exists():
        raise InputError(f"{target} exists; resume it as it is, or move it away first")
    _restore_run(source, target)
    if (source / STARTS_DIR).is_dir():
        for start in sorted((source / STARTS_DIR).iterdir()):
            _restore_run(start, target / STARTS_DIR / start.name)
    return target


def _newest_checkpoint(run: Path) -> Path | None:
    found = RunDir(run).latest_checkpoint()
    return None if found is None else found[0]


def _started(run: Path) -> list[Path]:
    """The start folders of a multi-start run that have a config (a start begun, perhaps not checkpointed)."""
    folder = run / STARTS_DIR
    return sorted(p for p in folder.iterdir() if (p / CONFIG_FILE).is_file()) if folder.is_dir() else []


def _copy_run(run: Path, target: Path, checkpoint: Path | None) -> None:
    (target / CHECKPOINTS_DIR).mkdir(parents=True)
    shutil.copyfile(run / CONFIG_FILE, target / CONFIG_FILE)
    if checkpoint is not None:
        shutil.copyfile(checkpoint, target / CHECKPOINTS_DIR / checkpoint.name)
    if (run / STARTS_FILE).is_file():
        shutil.copyfile(run / STARTS_FILE, target / STARTS_FILE)
    if (run / METRICS_FILE).is_file():
        _gzip(run / METRICS_FILE, target / PACKED_METRICS)


def _gzip(source: Path, target: Path) -> None:
    with open(source, "rb") as plain, gzip.open(target, "wb", compresslevel=9) as out:
        shutil.copyfileobj(plain, out)


def _gunzip(source: Path, target: Path) -> None:
    with gzip.open(source, "rb") as packed, open(target, "wb") as out:
        shutil.copyfileobj(packed, out)


def _restore_run(source: Path, target: Path) -> None:
    (target / CHECKPOINTS_DIR).mkdir(parents=True)
    shutil.copyfile(source / CONFIG_FILE, target / CONFIG_FILE)
    for checkpoint in (source / CHECKPOINTS_DIR).iterdir():
        shutil.copyfile(checkpoint, target / CHECKPOINTS_DIR / checkpoint.name)
    if (source / STARTS_FILE).is_file():
        shutil.copyfile(source / STARTS_FILE, target / STARTS_FILE)
    if (source / PACKED_METRICS).is_file():
        _gunzip(source / PACKED_METRICS, target / METRICS_FILE)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("pack")
    p.add_argument("run", type=Path)
    p.add_argument("--name", help="the pack's path under results/resume/ (default: the run folder's name); a "
                                  "sweep trial keeps its place: SWEEP/trials/TRIAL, unpacked into the sweeps folder")
    u = sub.add_parser("unpack")
    u.add_argument("name")
    u.add_argument("runs", type=Path)
    args = parser.parse_args()
    print(pack(args.run, args.name) if args.command == "pack" else unpack(args.name, args.runs))


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
