"""Make a run folder of one checkpoint of a run (a checkpoint chosen on validation seeds).

Usage: .venv/bin/python scripts/select_checkpoint.py RUN CHECKPOINT OUT

OUT gets the checkpoint's policy as policy.safetensors, RUN's config.toml, the metrics.csv
rows up to the checkpoint's step, and selected_from.txt naming RUN and the
checkpoint, so that `planargait evaluate OUT`, scripts/results_table.py and
scripts/ship_policy.py treat it like any finished run.
"""

from __future__ import annotations

import csv
import io
import shutil
import sys
from pathlib import Path

from planargait.atomic import atomic_write_text
from planargait.layout import RunLayout
from planargait.learn import artifacts
from planargait.learn.runs import read_checkpoint


def main(run: Path, checkpoint: Path, out: Path) -> None:
    state = read_checkpoint(checkpoint)
    steps = int(state["counters"]["env_steps"])
    out.mkdir(parents=True, exist_ok=False)
    source, target = RunLayout(run), RunLayout(out)
    artifacts.write_policy(target.policy, artifacts.checkpoint_policy_payload(state))
    shutil.copyfile(source.config, target.config)
    rows = list(csv.reader(io.StringIO(source.metrics.read_text())))
    kept = [rows[0]] + [r for r in rows[1:] if r and int(float(r[0])) <= steps]
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(kept)
    atomic_write_text(target.metrics, buffer.getvalue())
    atomic_write_text(out / "selected_from.txt", f"run: {run}\ncheckpoint: {checkpoint.name}\nenv_steps: {steps}\n")
    print(f"{out}: policy of {checkpoint} ({steps} steps of {run})")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    from planargait.errors import run_script

    run_script(main, Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3]))
