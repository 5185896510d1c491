"""The verdict table of the paper's claims (issue 17) from committed records.

Usage: .venv/bin/python scripts/claims_table.py [--algo ppo] RECORD [RECORD ...]
(RECORD: a folder under results/records/ or a path; its condition is the sweep condition in its
name, as in matrix-ppo-condition-planar-deg-seed-0, else the preset of its config.toml; records of
another algorithm are left out)

Prints Markdown: per claim the conditions, the measure, the seeds, the effect with its
95 % bootstrap interval, the Mann-Whitney p and the verdict (planargait.evaluate.claims).
"""

from __future__ import annotations

import argparse
import json
import re
from collections import defaultdict
from pathlib import Path

from planargait.evaluate.claims import claims_table, markdown
from planargait.learn.config import load_config_file

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"


def condition_of(record_name: str, preset: str) -> str:
    """The sweep condition a record's name carries (record names turn its _ into -), else the preset."""
    match = re.search(r"-condition-(.+)-seed-\d+$", record_name)
    return match.group(1).replace("-", "_") if match else preset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("records", nargs="+")
    args = parser.parse_args()
    groups: dict[str, list[dict]] = defaultdict(list)
    for name in args.records:
        folder = Path(name) if Path(name).is_dir() else RECORDS / name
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
