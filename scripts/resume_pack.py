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
metrics.csv gzipped, and note.json (steps, episodes, when).
"""

from __future__ import annotations

import argparse
import gzip
import json
import shutil
import time
from pathlib import Path

from planargait.layout import checkpoint_step
from planargait.learn.runs import RunDir

PACKS = Path(__file__).resolve().parent.parent / "results" / "resume"


def pack(run: Path, name: str | None = None) -> Path:
    found = RunDir(run).latest_checkpoint()
    if found is None:
        raise SystemExit(f"{run}: no valid checkpoint to pack")
    checkpoint, _ = found
    target = PACKS / (name or run.name)
    if target.exists():
        shutil.rmtree(target)
    (target / "checkpoints").mkdir(parents=True)
    shutil.copyfile(run / "config.toml", target / "config.toml")
    shutil.copyfile(checkpoint, target / "checkpoints" / checkpoint.name)
    with open(run / "metrics.csv", "rb") as source, gzip.open(target / "metrics.csv.gz", "wb", compresslevel=9) as out:
        shutil.copyfileobj(source, out)
    note = {"run": run.name, "checkpoint": checkpoint.name, "env_steps": checkpoint_step(checkpoint),
            "packed": time.strftime("%Y-%m-%d %H:%M:%S")}
    (target / "note.json").write_text(json.dumps(note, indent=2) + "\n")
    return target


def unpack(name: str, runs: Path) -> Path:
    source = PACKS / name
    target = runs / name
    if target.exists():
        raise SystemExit(f"{target} exists; resume it as it is, or move it away first")
    (target / "checkpoints").mkdir(parents=True)
    shutil.copyfile(source / "config.toml", target / "config.toml")
    for checkpoint in (source / "checkpoints").iterdir():
        shutil.copyfile(checkpoint, target / "checkpoints" / checkpoint.name)
    with gzip.open(source / "metrics.csv.gz", "rb") as packed, open(target / "metrics.csv", "wb") as out:
        shutil.copyfileobj(packed, out)
    return target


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
