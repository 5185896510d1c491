"""Cost of evaluating one 1000-step episode with all figures and the report.

Prints the wall time of ``evaluate`` (rollout with recording, gait report,
every figure, the motion replay) plus ``write_report``, as a ratio to the bare
simulation of the same 1000 control steps (benchmarks/common.py), measured in
the same run. Target: <= 15x without video. The walker is a briefly trained
REINFORCE policy in an env that does not end episodes at a fall, so the episode
lasts 1000 steps.

Run: .venv/bin/python benchmarks/evaluate.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from common import bare_seconds

from planargait.pipelines import evaluate
from planargait.learn import TrainConfig, train
from planargait.report.document import write_report


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        train(TrainConfig(episodes=1, env={"terminate_when_unhealthy": False}), out=run)
        timings = {}
        runs = (("rollout + gait reports only", False), ("all figures + report, cold (imports)", True),
                ("all figures + report, warm", True))
        for number, (label, figures) in enumerate(runs):
            start = time.perf_counter()
            result = evaluate(run, out=Path(tmp) / f"eval_{number}", episodes=1, figures=figures)
            if figures:
                write_report([result.out], Path(tmp) / f"report_{number}")
            timings[label] = time.perf_counter() - start
        steps = result.episodes[0].steps
        bare = bare_seconds(steps)
    print(f"bare simulation of {steps} control steps: {bare:6.2f} s")
    for label, seconds in timings.items():
        print(f"evaluate, {label:34s} {seconds:6.2f} s = {seconds / bare:5.1f}x")
    print("target: <= 15x with all figures and the report, no video (warm: a process evaluating many episodes,"
          " as a sweep does; the cold run adds the one-time import of matplotlib)")


if __name__ == "__main__":
    main()
