"""Wall time of ``planargait demo`` (the shipped walkers evaluated, figures, video, report).

Target: within about a minute on this 2-core machine after set-up.
Run: .venv/bin/python benchmarks/demo.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for args, label in ((["--no-video"], "without video"), ([], "with video")):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "planargait.cli", "demo", "--out", str(Path(tmp) / label), *args],
                           check=True, capture_output=True)
            print(f"planargait demo, {label:14s} {time.perf_counter() - start:6.1f} s (target: about 60 s)")


if __name__ == "__main__":
    main()
