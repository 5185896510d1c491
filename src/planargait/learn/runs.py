"""The run folder (SPEC 4): config, metrics, TensorBoard, checkpoints, final policy.

::

    RUN/
      config.toml        everything needed to rerun (written first, atomically)
      metrics.csv        one row per update: counters, episodes (length, distance), losses, each reward term
      tb/                TensorBoard events
      checkpoints/       ckpt_<env steps>.safetensors, checksummed, written atomically
      policy.safetensors the final policy, loadable by planargait.load_policy

Checkpoints and policies are data only (:mod:`planargait.learn.artifacts`).

A checkpoint records how many metrics rows existed when it was written; a
resumed run cuts ``metrics.csv`` back to that many rows, so a kill never leaves
duplicated or torn rows, and TensorBoard is told to purge events past that step.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import signal
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from planargait.atomic import atomic_write_text, staged_folder
from planargait.errors import InputError
from planargait.layout import CHECKPOINT_PREFIX, RunLayout
from planargait.learn import artifacts
from planargait.learn.config import TrainConfig, load_config_file
from planargait.sim.rewards import TERM_NAMES

METRIC_COLUMNS = (
    "env_steps", "episodes", "updates", "return", "episode_length", "episode_distance_m", "policy_loss", "value_loss",
    *(f"reward_{term}" for term in TERM_NAMES), "ramp_start_step", "stand_step", "wall_time_s",
)  # ramp_start_step: where a gated ramp began; stand_step: where scales_until_stand ended (-1: not yet; empty: unused)


class RunDir:
    """Paths and files of one run folder."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.layout = RunLayout(self.path)
        self.config_path = self.layout.config
        self.metrics_path = self.layout.metrics
        self.tb_path = self.layout.tensorboard
        self.checkpoints_path = self.layout.checkpoints
        self.policy_path = self.layout.policy
        self.legacy_policy_path = self.layout.legacy_policy
        self._metrics_handle = None
        self._metrics_writer = None
        # Rows this instance has written or cut to; None: not writing, read the file
        # (another process may be appending to it).
        self._row_count: int | None = None
        self._file_columns: tuple[str, ...] | None = None

    def is_run(self) -> bool:
        return self.config_path.is_file()

    def create(self, config: TrainConfig) -> None:
        """Make a new run folder; refuses one that already holds a run."""
        if self.is_run():
            raise InputError(f"{self.path} already holds a run; resume it with --resume {self.path} or pick another --out")
        self.checkpoints_path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.config_path, config.to_toml())
        atomic_write_text(self.metrics_path, ",".join(METRIC_COLUMNS) + "\n")
        self._row_count = 0

    def load_config(self) -> TrainConfig:
        if not self.is_run():
            raise InputError(f"{self.path}: not a run folder (no config.toml); give the folder a training run wrote")
        return load_config_file(self.config_path)

    # -- metrics -------------------------------------------------------------

    def append_metrics(self, row: dict[str, Any]) -> None:
        """Append one row and hand it to the OS (a killed process loses nothing written).

        The file is fsynced at each checkpoint (:meth:`sync_metrics`), not per row:
        a resume cuts the file back to the checkpoint's row count anyway.
        """
        if self._metrics_handle is None:
            self._metrics_handle = open(self.metrics_path, "a", newline="")
            self._metrics_writer = csv.writer(self._metrics_handle, lineterminator="\n")
        self._metrics_writer.writerow([_cell(row.get(c)) for c in self._columns()])
        self._metrics_handle.flush()
        self._row_count = (self._count_file_rows() if self._row_count is None else self._row_count) + 1

    def _columns(self) -> tuple[str, ...]:
        """The file's own header (a run begun by an older version keeps its columns)."""
        if self._file_columns is None:
            header = ""
            if self.metrics_path.exists():
                with open(self.metrics_path, newline="") as handle:
                    header = handle.readline().strip()
            self._file_columns = tuple(header.split(",")) if header else METRIC_COLUMNS
        return self._file_columns

    def sync_metrics(self) -> None:
        if self._metrics_handle is not None:
            os.fsync(self._metrics_handle.fileno())

    def close(self) -> None:
        if self._metrics_handle is not None:
            self._metrics_handle.close()
            self._metrics_handle = None

    def metrics_rows(self) -> int:
        """Rows in metrics.csv (kept count while this instance writes, else read from the file)."""
        return self._count_file_rows() if self._row_count is None else self._row_count

    def _count_file_rows(self) -> int:
        if not self.metrics_path.exists():
            return 0
        with open(self.metrics_path, newline="") as handle:
            return max(sum(1 for _ in handle) - 1, 0)

    def truncate_metrics(self, rows: int) -> None:
        """Keep the header and the first ``rows`` complete rows (drops a torn last line)."""
        self.close()
        lines = self.metrics_path.read_text().splitlines(keepends=True) if self.metrics_path.exists() else []
        header = lines[0] if lines and lines[0].endswith("\n") else ",".join(METRIC_COLUMNS) + "\n"
        kept = [line for line in lines[1 : rows + 1] if line.endswith("\n")]
        atomic_write_text(self.metrics_path, header + "".join(kept))
        self._row_count = len(kept)

    # -- checkpoints -----------------------------------------------------------

    def save_checkpoint(self, state: dict[str, Any], step: int, keep: int) -> Path:
        """Write ``state`` as ``checkpoints/ckpt_<step>.safetensors`` (checksummed, atomic); prune old ones."""
        self.sync_metrics()
        path = artifacts.write(self.layout.checkpoint(step, artifacts.CHECKPOINT_SUFFIX), state,
                               artifacts.CHECKPOINT_KIND)
        for old in self.checkpoints()[:-keep]:
            old.unlink(missing_ok=True)
        return path

    def checkpoints(self) -> list[Path]:
        return self._glob(artifacts.CHECKPOINT_SUFFIX)

    def legacy_checkpoints(self) -> list[Path]:
        """Checkpoints in the pickle format of planargait < 0.2 (never read, only named)."""
        return self._glob(artifacts.LEGACY_CHECKPOINT_SUFFIX)

    def _glob(self, suffix: str) -> list[Path]:
        return sorted(self.checkpoints_path.glob(f"{CHECKPOINT_PREFIX}*{suffix}")) if self.checkpoints_path.exists() else []

    def refuse_legacy(self) -> None:
        """A run folder written before 0.2 (pickled files only) ends here, with the command that converts it."""
        if self.legacy_policy_path.is_file() or self.legacy_checkpoints():
            raise artifacts.LegacyFormatError(
                f"{self.path}: a run folder in the pickle format of planargait < 0.2 (policy.pt, ckpt_*.pt), which "
                f"could run code when opened; if you trust where it came from, convert it: "
                f"planargait convert {self.path} NEW --trust-pickle")

    def latest_checkpoint(self, warn=print) -> tuple[Path, dict[str, Any]] | None:
        """The newest checkpoint that passes its checksum; damaged ones are reported and skipped."""
        checkpoints = self.checkpoints()
        for path in reversed(checkpoints):
            try:
                return path, read_checkpoint(path)
            except InputError as error:
                warn(f"warning: {error}; trying an older checkpoint")
        if not checkpoints:
            self.refuse_legacy()
        return None


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """Load a checkpoint written by :meth:`RunDir.save_checkpoint`, verifying its checksum."""
    return artifacts.read(path, artifacts.CHECKPOINT_KIND)[1]


def checkpoint_as_run(run: Path, checkpoint: Path, out: Path, selection: str | None = None,
                      into: bool = False) -> int:
    """Make ``out`` a run folder of one checkpoint of ``run`` (one chosen on validation seeds): its policy,
    ``run``'s config, the metrics rows up to its step, ``selected_from.txt`` and, if given, the ``selection``
    table (``validation.csv``: why this one); its env steps.

    ``out`` must be new, or with ``into`` a folder that is not yet a run (a recipe's, which holds its stages):
    its other files stay, and ``config.toml``, which makes it a run, comes last.
    ``planargait evaluate``, ``scripts/record_run.py`` and ``scripts/ship_policy.py`` then treat it like
    any finished run."""
    state = read_checkpoint(checkpoint)
    steps = int(state["counters"]["env_steps"])
    if out.exists() and not into:
        raise InputError(f"{out} exists; give a new folder for the selected checkpoint")
    if into and RunLayout(out).config.exists():
        raise InputError(f"{out} already holds a run; give a folder without config.toml")
    source = RunLayout(run)
    if not (source.config.is_file() and source.metrics.is_file()):
        raise InputError(f"{run}: not the checkpoint's run folder (no config.toml and metrics.csv); give the run it came from")
    header, *rows = source.metrics.read_text().splitlines(keepends=True)
    kept = [row for row in rows if row.endswith("\n") and int(float(row.split(",", 1)[0])) <= steps]
    with staged_folder(out, replace=not into) as staging:
        target = RunLayout(staging)
        artifacts.write_policy(target.policy, artifacts.checkpoint_policy_payload(state))
        if not into:
            atomic_write_text(target.config, source.config.read_text())
        atomic_write_text(target.metrics, header + "".join(kept))
        atomic_write_text(target.selected_from,
                          f"run: {run}\ncheckpoint: {checkpoint.name}\nenv_steps: {steps}\n")
        if selection is not None:
            atomic_write_text(target.selection, selection)
    if into:
        atomic_write_text(RunLayout(out).config, source.config.read_text())
    return steps


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return str(value)


class StopFlag:
    """Set by SIGINT or SIGTERM while installed: the learner finishes its update, checkpoints, exits."""

    def __init__(self) -> None:
        self.requested = False
        self.signal_name: str | None = None

    def _handler(self, signum, frame) -> None:
        self.requested = True
        self.signal_name = signal.Signals(signum).name

    @contextlib.contextmanager
    def installed(self) -> Iterator[StopFlag]:
        """Install the handlers (only possible in the main thread; elsewhere, as in a
        Ray worker, the host process handles signals and this does nothing)."""
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
        for sig in previous:
            signal.signal(sig, self._handler)
        try:
            yield self
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
