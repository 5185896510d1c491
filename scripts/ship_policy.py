"""Ship a trained run inside the package as a named walker.

Usage: .venv/bin/python scripts/ship_policy.py RUN NAME [--episodes 5]

Evaluates RUN (deterministic, seeds 0..episodes-1, no figures) and copies its
policy.safetensors, config.toml, metrics.csv and the evaluation's gait.json,
evaluation.json and episodes.csv into src/planargait/data/policies/NAME/.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
from pathlib import Path

from planargait.pipelines import evaluate
from planargait.layout import CONFIG_FILE, METRICS_FILE, POLICY_FILE

TARGET = Path(__file__).resolve().parent.parent / "src" / "planargait" / "data" / "policies"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path)
    parser.add_argument("name")
    parser.add_argument("--episodes", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        result = evaluate(args.run, out=Path(tmp) / "evaluation", episodes=args.episodes, seed=0, figures=False)
        target = TARGET / args.name
        staging = TARGET / f".{args.name}.staging"
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir(parents=True)
        for name in (POLICY_FILE, CONFIG_FILE, METRICS_FILE):
            shutil.copyfile(args.run / name, staging / name)
        for name in ("gait.json", "evaluation.json"):
            data = json.loads((result.out / name).read_text())
            data["source"] = args.name
            if isinstance(data.get("policy"), dict):
                data["policy"]["source"] = args.name
            elif "policy" in data:
                data["policy"] = args.name
            (staging / name).write_text(json.dumps(data, indent=2) + "\n")
        shutil.copyfile(result.out / "episodes.csv", staging / "episodes.csv")
        shutil.rmtree(target, ignore_errors=True)
        staging.rename(target)
    print(f"shipped {args.run} as {args.name}: {target}")


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
