"""The verdict table of the paper's claims (issue 17) from committed records.

Usage: .venv/bin/python scripts/claims_table.py [--algo ppo] RECORD [RECORD ...]
       .venv/bin/python scripts/claims_table.py [--algo ppo] --sweep PREFIX
(RECORD: a folder under results/records/ or a path; its condition is the sweep condition in its
name, as in matrix-ppo-condition-planar-deg-seed-0, else the preset of its config.toml; --sweep
PREFIX takes every complete record under results/records/ named PREFIX-*, so the table grows as a
sweep's trials land; records of another algorithm are left out)

Prints Markdown: per claim the conditions, the measure, the seeds, the effect with its
95 % bootstrap interval, the Mann-Whitney p and the verdict (planargait.evaluate.claims).
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

from planargait.errors import InputError
from planargait.evaluate.claims import claims_table, markdown
from planargait.evaluate.records import condition_of, sweep_records
from planargait.learn.config import load_config_file

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("--sweep", metavar="PREFIX", help="every complete record named PREFIX-*")
    parser.add_argument("records", nargs="*")
    args = parser.parse_args()
    if bool(args.sweep) == bool(args.records):
        raise InputError("give either record folders or --sweep PREFIX (as in --sweep matrix-ppo)")
    folders = sweep_records(RECORDS, args.sweep) if args.sweep else [
        Path(name) if Path(name).is_dir() else RECORDS / name for name in args.records]
    if not folders:
        raise InputError(f"no complete record named {args.sweep}-* under {RECORDS}; run the sweep with --records")
    groups: dict[str, list[dict]] = defaultdict(list)
    for folder in folders:
        config = load_config_file(folder / "config.toml")
        if config.algo != args.algo:
            continue
        groups[condition_of(folder.name, config.preset)].append(json.loads((folder / "evaluation" / "gait.json").read_text()))
    print(markdown(claims_table(groups)))
    print()
    print("seeds per condition: " + ", ".join(f"{k} {len(v)}" for k, v in sorted(groups.items())))


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
