"""The folders planargait writes and reads (SPEC 4): one place for every file name in them.

::

    RUN/                          a training run (RunLayout)
      config.toml                 the full TrainConfig
      metrics.csv                 one row per update
      tb/                         TensorBoard events
      checkpoints/ckpt_<steps>.safetensors
      policy.safetensors          the final policy
      starts/start-<k>/           with TrainConfig.starts > 1: each start, a run folder of its own
      starts.json                 which start was kept, and each one's distance
      selected_from.txt           in a run of one chosen checkpoint of another: which one ...
      validation.csv              ... and every checkpoint's validation row (scripts/validate_checkpoints.py)
      recipe.json, stages/NAME/   a recipe's run (planargait train --recipe): its plan, each stage's run
      alternatives/NAME/          a recipe of alternatives: each one's recipe folder (alternatives.csv: which)
      evaluation/                 the default evaluation (EvaluationLayout)
      evaluation-[ENGINE-]SEED-EPISODES/   a named one (scripts/record_run.py)

    EVALUATION/
      gait.json                   the aggregate gait report (means, spread)
      episodes.csv                one row per episode
      evaluation.json             what was evaluated, how (policy, seeds, config)
      episode_000/trajectory.npz  each episode's recording (SPEC 4) ...
      episode_000/gait.json       ... and its gait report
      figures/                    figures of the featured episode
      video.mp4 / video.gif

An analysis folder (``planargait analyze``) holds ``gait.json``, ``cycles.csv`` and its
figures; a record (``results/records/NAME``) is a run folder without checkpoints whose
``evaluation/`` holds only ``gait.json`` and ``episodes.csv``.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

CONFIG_FILE = "config.toml"
RECIPE_FILE = "recipe.json"
STAGES_DIR = "stages"
ALTERNATIVES_DIR = "alternatives"
METRICS_FILE = "metrics.csv"
TENSORBOARD_DIR = "tb"
CHECKPOINTS_DIR = "checkpoints"
CHECKPOINT_PREFIX = "ckpt_"
POLICY_FILE = "policy.safetensors"
LEGACY_POLICY_FILE = "policy.pt"
EVALUATION_DIR = "evaluation"
GAIT_FILE = "gait.json"
EPISODES_FILE = "episodes.csv"
EVALUATION_FILE = "evaluation.json"
TRAJECTORY_FILE = "trajectory.npz"
FIGURES_DIR = "figures"
VIDEO_STEM = "video"
CYCLES_FILE = "cycles.csv"
STARTS_DIR = "starts"
STARTS_FILE = "starts.json"


@dataclass(frozen=True)
class EvaluationLayout:
    """An evaluation folder's files."""

    path: Path

    @property
    def gait(self) -> Path:
        return self.path / GAIT_FILE

    @property
    def episodes_csv(self) -> Path:
        return self.path / EPISODES_FILE

    @property
    def meta(self) -> Path:
        return self.path / EVALUATION_FILE

    @property
    def figures(self) -> Path:
        return self.path / FIGURES_DIR

    @property
    def video(self) -> Path:
        return self.path / VIDEO_STEM

    def episode(self, index: int) -> Path:
        return self.path / f"episode_{index:03d}"

    def trajectory(self, index: int) -> Path:
        return self.episode(index) / TRAJECTORY_FILE

    def episode_gait(self, index: int) -> Path:
        return self.episode(index) / GAIT_FILE

    def is_evaluation(self) -> bool:
        return self.gait.is_file()


@dataclass(frozen=True)
class RunLayout:
    """A run folder's files (also a record's: config, metrics and evaluation)."""

    path: Path

    @property
    def config(self) -> Path:
        return self.path / CONFIG_FILE

    @property
    def metrics(self) -> Path:
        return self.path / METRICS_FILE

    @property
    def tensorboard(self) -> Path:
        return self.path / TENSORBOARD_DIR

    @property
    def checkpoints(self) -> Path:
        return self.path / CHECKPOINTS_DIR

    @property
    def policy(self) -> Path:
        return self.path / POLICY_FILE

    @property
    def legacy_policy(self) -> Path:
        return self.path / LEGACY_POLICY_FILE

    @property
    def starts_summary(self) -> Path:
        return self.path / STARTS_FILE

    @property
    def selected_from(self) -> Path:
        """In a run made of one checkpoint of another (``learn.runs.checkpoint_as_run``): which one."""
        return self.path / "selected_from.txt"

    @property
    def selection(self) -> Path:
        """Beside ``selected_from``: every checkpoint's validation row, the choice marked
        (``scripts/validate_checkpoints.py --select``)."""
        return self.path / "validation.csv"

    @property
    def recipe(self) -> Path:
        """In a recipe's folder (``planargait train --recipe``): its plan and the stages finished."""
        return self.path / RECIPE_FILE

    @property
    def stages(self) -> Path:
        """In a recipe's folder: one run folder per stage, by its name."""
        return self.path / STAGES_DIR

    @property
    def alternatives(self) -> Path:
        """In a recipe of alternatives' folder: each alternative's recipe folder, by its name."""
        return self.path / ALTERNATIVES_DIR

    @property
    def alternatives_table(self) -> Path:
        """Beside ``alternatives``: each one's row on the validation seeds, the choice marked."""
        return self.path / "alternatives.csv"

    def start(self, index: int) -> Path:
        return self.path / STARTS_DIR / f"start-{index}"

    @property
    def evaluation(self) -> EvaluationLayout:
        """The default evaluation folder (``planargait evaluate RUN``)."""
        return EvaluationLayout(self.path / EVALUATION_DIR)

    def named_evaluation(self, seed: int, episodes: int, backend: str | None = None) -> EvaluationLayout:
        """``evaluation-[ENGINE-]SEED-EPISODES``: one per set of reset seeds (and engine), kept side by side."""
        engine = f"{backend}-" if backend else ""
        return EvaluationLayout(self.path / f"{EVALUATION_DIR}-{engine}{seed}-{episodes}")

    def checkpoint(self, env_steps: int, suffix: str) -> Path:
        return self.checkpoints / f"{CHECKPOINT_PREFIX}{env_steps:012d}{suffix}"

    def is_run(self) -> bool:
        return self.config.is_file()

    def algo(self) -> str | None:
        """The learner named in ``config.toml`` (None if the file is missing or unreadable)."""
        try:
            value = tomllib.loads(self.config.read_text()).get("algo")
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            return None
        return value if isinstance(value, str) else None

    @staticmethod
    def of_source(source: Path) -> RunLayout | None:
        """The run a policy source belongs to: the run folder itself, a checkpoint in it, or a file beside its config."""
        source = Path(source)
        for candidate in (source, source.parent.parent if source.parent.name == CHECKPOINTS_DIR else None,
                          source.parent):
            if candidate is not None and candidate.is_dir() and (candidate / CONFIG_FILE).is_file():
                return RunLayout(candidate)
        return None


def checkpoint_step(path: Path) -> int:
    """The env steps in a checkpoint's name (``ckpt_<steps>.safetensors``)."""
    return int(Path(path).name[len(CHECKPOINT_PREFIX):].split(".")[0])
