"""Make the compact, committed record of a run: the data behind every number, without checkpoints.

Usage: .venv/bin/python scripts/record_run.py RUN NAME [--episodes 20 --seed 1000] [--backend mujoco] [--no-evaluate]

Writes results/records/NAME/:
  config.toml               the run's full TrainConfig (preset, algo, seed, every override)
  metrics.csv               thinned to at most 2,000 rows (evenly, always keeping the first and last)
  evaluation/episodes.csv   from an evaluation on held-out reset seeds (default 1000-1019)
  evaluation/gait.json      its aggregate gait report
  pipeline.json             env steps, wall time and steps/s of the training

An existing RUN/evaluation-SEED-EPISODES (RUN/evaluation-BACKEND-SEED-EPISODES with --backend) is reused.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from planargait.evaluate.records import write_record
from planargait.layout import EvaluationLayout, RunLayout

RECORDS = Path(__file__).resolve().parent.parent / "results" / "records"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path)
    parser.add_argument("name")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--backend", default=None, help="evaluate on this physics engine (default: the training one)")
    parser.add_argument("--no-evaluate", action="store_true", help="record training only (curves, no gait)")
    args = parser.parse_args()
    target = RECORDS / args.name
    # The evaluation comes first, so that an interrupted or failed one leaves no partial record.
    evaluation = None
    if not args.no_evaluate:
        evaluation = RunLayout(args.run).named_evaluation(args.seed, args.episodes, args.backend).path
        if not EvaluationLayout(evaluation).is_evaluation():
            from planargait.pipelines import evaluate

            evaluate(args.run, out=evaluation, episodes=args.episodes, seed=args.seed, figures=False,
                     backend=args.backend)
    write_record(args.run, target, evaluation)
    if evaluation is None:
        print(f"recorded {args.run} as {target} (training only)")
    else:
        print(f"recorded {args.run} as {target} (evaluated on seeds {args.seed}-{args.seed + args.episodes - 1})")


if __name__ == "__main__":
    from planargait.errors import run_script

    run_script(main)
