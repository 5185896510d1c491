"""What every learner's training loop shares: progress bar, metrics, TensorBoard, checkpoint timing."""

from __future__ import annotations

import math
import time
from typing import Any

from torch.utils.tensorboard import SummaryWriter
from tqdm import tqdm

from planargait.learn.config import TrainConfig
from planargait.learn.runs import RunDir, StopFlag

TB_ROWS_PER_S = 10.0


class TrainingSession:
    """Bookkeeping of one (possibly resumed) training run.

    Args:
        run: the run folder.
        config: the run's configuration.
        total: the budget (episodes for reinforce, env steps for ppo/sac).
        done: how much of it a resumed run has already done.
        unit: ``"episodes"`` or ``"steps"``.
        wall_time_s: training wall time before this session (from a checkpoint).
        tb_step: the step a resumed run continues from (TensorBoard purges later events).
    """

    def __init__(self, run: RunDir, config: TrainConfig, total: int, done: int, unit: str,
                 wall_time_s: float = 0.0, tb_step: int | None = None) -> None:
        self.run = run
        self.config = config
        self.unit = unit
        self.writer = SummaryWriter(log_dir=str(run.tb_path), purge_step=tb_step)
        self.bar = tqdm(total=total, initial=done, unit=unit[:-1] if unit.endswith("s") else unit,
                        dynamic_ncols=True, smoothing=0.1, desc=f"{config.algo} {config.preset}")
        self.stop = StopFlag()
        self._wall_before = wall_time_s
        self._started = time.perf_counter()
        self._last_checkpoint = time.perf_counter()
        self._last_tb = 0.0
        self._checkpoint_block: int | None = None  # env_steps // checkpoint_every_steps at the last checkpoint
        self.checkpoint_s = 0.0

    @property
    def wall_time_s(self) -> float:
        return self._wall_before + time.perf_counter() - self._started

    def record(self, row: dict[str, Any], advance: int) -> None:
        """Append a metrics row, write it to TensorBoard, advance the bar."""
        row["wall_time_s"] = self.wall_time_s
        self.run.append_metrics(row)
        # metrics.csv keeps every row; TensorBoard gets at most TB_ROWS_PER_S of them,
        # so thousands of short early episodes do not cost more than simulating them.
        now = time.perf_counter()
        if now - self._last_tb >= 1.0 / TB_ROWS_PER_S:
            self._last_tb = now
            step = int(row["env_steps"])
            for key, value in row.items():
                if key not in ("env_steps", "wall_time_s") and isinstance(value, (int, float)) and math.isfinite(value):
                    self.writer.add_scalar(_tb_name(key), value, step)
        if row.get("return") is not None and math.isfinite(row["return"]):
            self.bar.set_postfix(ret=f"{row['return']:.1f}", len=f"{row.get('episode_length', 0):.0f}", refresh=False)
        self.bar.update(advance)

    def checkpoint_due(self, env_steps: int) -> bool:
        """Whether a checkpoint is due: ``checkpoint_every_s`` since the last, or ``env_steps`` past the next
        multiple of ``checkpoint_every_steps``."""
        every = self.config.checkpoint_every_steps
        if every:
            if self._checkpoint_block is None:
                self._checkpoint_block = env_steps // every
            if env_steps // every > self._checkpoint_block:
                return True
        return time.perf_counter() - self._last_checkpoint >= self.config.checkpoint_every_s

    def save_checkpoint(self, state: dict[str, Any], step: int) -> None:
        start = time.perf_counter()
        state.update(
            config=self.config.to_dict(),
            wall_time_s=self.wall_time_s,
            metrics_rows=self.run.metrics_rows(),
        )
        self.run.save_checkpoint(state, step, self.config.keep_checkpoints)
        self.writer.flush()
        self._last_checkpoint = time.perf_counter()
        if self.config.checkpoint_every_steps:
            self._checkpoint_block = step // self.config.checkpoint_every_steps
        self.checkpoint_s += self._last_checkpoint - start

    def close(self) -> None:
        self.bar.close()
        self.writer.close()
        self.run.close()


def _tb_name(key: str) -> str:
    if key.startswith("reward_"):
        return f"reward/{key[7:]}"
    if key in ("policy_loss", "value_loss"):
        return f"loss/{key[:-5]}"
    return f"rollout/{key}"
