"""Recipes: a walker trained in stages, each warm-started from the policy of the one before, and optionally
a checkpoint of the last stage chosen on validation reset seeds (``planargait train --recipe``).

A recipe file (``recipes/``)::

    [[stage]]
    name = "first"                                     # letters, digits, - and _
    config = "../configs/humanlike_pd37_fast_ppo.toml" # a --config file, relative to the recipe
    [[stage]]
    name = "second"
    config = "../configs/humanlike_pd38_fast_ppo.toml"
    [choose]                  # optional: the last stage's checkpoint that misses the fewest targets
    seed = 500                # on reset seeds seed..seed+episodes-1, never the held-out 1000-1019
    episodes = 20
    targets = "kinematics"    # planargait.evaluate.targets.TARGET_SETS

A recipe of alternatives trains each of several recipes and keeps the one whose walker misses the fewest
targets on the validation seeds of its ``[choose]`` (required), then falls least, then has the lowest mean
waveform RMS; of equals, the first::

    [[alternative]]
    name = "target-1.19"
    recipe = "kinematics_58.toml"   # a recipe of stages, relative to this file
    [[alternative]]
    name = "target-1.3"
    recipe = "kinematics_51.toml"
    [choose]
    seed = 500
    episodes = 20

The seed and any ``--set`` override apply to every stage. The recipe's folder::

    OUT/
      recipe.json             the plan (each stage's full settings, the choice) and the stages finished
      stages/NAME/            each stage, a run folder (stage 2 on starts from stage 1's policy.safetensors)
      alternatives/NAME/      or, for a recipe of alternatives, each alternative's recipe folder ...
      alternatives.csv        ... and each one's row on the validation seeds, the choice marked
      config.toml, policy.safetensors, metrics.csv, ...
                              once every stage is done: a run of the chosen checkpoint (or of the last
                              stage's policy, or of the chosen alternative), so that evaluate,
                              scripts/record_run.py and a sweep read it as any finished run;
                              selected_from.txt and validation.csv say which

Run the same command again to continue after a stop: finished stages are kept, a started one resumes
from its newest checkpoint.
"""

from __future__ import annotations

import copy
import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planargait.atomic import atomic_write_text
from planargait.errors import InputError, unknown_name
from planargait.layout import RECIPE_FILE, RunLayout
from planargait.learn.config import TrainConfig, apply_overrides, apply_values, config_from_dict, \
    load_config_file, read_toml_file

CHOOSE_KEYS = ("seed", "episodes", "targets", "every")


@dataclass
class Choice:
    """``[choose]``: validation reset seeds ``seed``..``seed+episodes-1``, the targets to rank by."""

    seed: int = 500
    episodes: int = 20
    targets: str = "kinematics"
    every: int = 1


@dataclass
class Stage:
    name: str
    config: TrainConfig


@dataclass
class Recipe:
    stages: list[Stage]
    choose: Choice | None = None
    source: str = "recipe"
    alternatives: dict[str, Recipe] = field(default_factory=dict)  # instead of stages: recipes to choose among

    def plan(self) -> dict[str, Any]:
        """What ``recipe.json`` holds (besides the stages finished): every stage's full settings, the choice."""
        plan = {"source": self.source,
                "stages": [{"name": s.name, "config": s.config.to_dict()} for s in self.stages],
                "choose": None if self.choose is None else dict(vars(self.choose))}
        if self.alternatives:
            plan["alternatives"] = {name: recipe.plan() for name, recipe in self.alternatives.items()}
        return plan

    @property
    def last_config(self) -> TrainConfig:
        """The settings of the last stage (of the first alternative's, for a recipe of alternatives)."""
        return self.stages[-1].config if self.stages else next(iter(self.alternatives.values())).last_config

    def stage_config(self, index: int, out: Path) -> TrainConfig:
        """Stage ``index``'s settings as it trains: after the first, warm-started from the stage before."""
        config = copy.deepcopy(self.stages[index].config)
        if index:
            config.init_from = str(stage_folder(out, self.stages[index - 1].name))
        return config


@dataclass
class RecipeResult:
    run: Path
    finished: bool
    stopped_by: str | None = None
    stages_trained: list[str] = field(default_factory=list)


def stage_folder(out: Path, name: str) -> Path:
    return RunLayout(Path(out)).stages / name


def load_recipe(path: str | Path, overrides: list[str] | None = None, values: dict[str, Any] | None = None) -> Recipe:
    """The recipe in ``path``, with ``values`` (e.g. ``{"seed": 2}``) and ``overrides`` (``--set`` items) on every
    stage; every stage's settings are checked before anything trains."""
    path = Path(path)
    data = read_toml_file(path, "recipe", " (shipped: recipes/)")
    return recipe_from_dict(data, path.parent, str(path), overrides or [], values or {})


def recipe_from_dict(data: dict[str, Any], folder: Path, source: str, overrides: list[str],
                     values: dict[str, Any], nested: bool = False) -> Recipe:
    for key in data:
        if key not in ("stage", "alternative", "choose"):
            raise unknown_name(f"recipe table in {source}:", key, ("stage", "alternative", "choose"))
    if "alternative" in data:
        if "stage" in data or nested:
            raise InputError(f"{source}: a recipe has [[stage]] tables or [[alternative]] recipes of stages, not both "
                             "and not alternatives of alternatives")
        return _alternatives(data, folder, source, overrides, values)
    tables = data.get("stage")
    if not isinstance(tables, list) or not tables:
        raise InputError(f"{source}: no [[stage]]; give each stage as [[stage]] with a name and a config file")
    stages = []
    for number, table in enumerate(tables, start=1):
        where = f"{source}: stage {number}"
        name, config_file = _named_file(table, "config", "a --config file", where, {s.name for s in stages})
        config = load_config_file(folder / config_file)
        apply_values(config, values, "the command line")
        config = apply_overrides(config, overrides)
        if stages:
            if config.algo not in ("ppo", "sac"):
                raise InputError(f"{where}: a stage after the first starts from the one before, which is for ppo "
                                 f"and sac; its config has algo {config.algo!r}")
            if config.init_from:
                raise InputError(f"{where}: init_from is {config.init_from!r}; a stage after the first starts from "
                                 "the stage before, so leave it out of its config")
        stages.append(Stage(name, config))
    return Recipe(stages, _choice(data, source), source)


def _alternatives(data: dict[str, Any], folder: Path, source: str, overrides: list[str],
                  values: dict[str, Any]) -> Recipe:
    tables = data["alternative"]
    if not isinstance(tables, list) or len(tables) < 2:
        raise InputError(f"{source}: give two or more [[alternative]] tables, each with a name and a recipe file")
    alternatives: dict[str, Recipe] = {}
    for number, table in enumerate(tables, start=1):
        where = f"{source}: alternative {number}"
        name, path = _named_file(table, "recipe", "a recipe file of stages", where, alternatives)
        path = folder / path
        inner = read_toml_file(path, "recipe", f" (named by {source})")
        alternatives[name] = recipe_from_dict(inner, path.parent, str(path), overrides, values, nested=True)
    choose = _choice(data, source)
    if choose is None:
        raise InputError(f"{source}: a recipe of alternatives needs a [choose] table: the validation seeds to choose on")
    return Recipe([], choose, source, alternatives)


def _named_file(table: Any, key: str, kind: str, where: str, taken) -> tuple[str, str]:
    """A ``[[stage]]`` or ``[[alternative]]`` table's name (new among ``taken``) and file (under ``key``)."""
    if not isinstance(table, dict) or set(table) != {"name", key}:
        raise InputError(f"{where} must have exactly a name and a {key} ({kind}), "
                         f"got {sorted(table) if isinstance(table, dict) else table!r}")
    name, path = table["name"], table[key]
    if not isinstance(name, str) or not name or not name.replace("_", "").replace("-", "").replace(".", "").isalnum():
        raise InputError(f"{where}: name {name!r} must be letters, digits, ., - and _")
    if name in taken:
        raise InputError(f"{where}: the name {name!r} is taken; give each its own name")
    if not isinstance(path, str):
        raise InputError(f"{where}: {key} must be a file name, got {path!r}")
    return name, path


def _choice(data: dict[str, Any], source: str) -> Choice | None:
    choose = None
    if "choose" in data:
        table = data["choose"]
        if not isinstance(table, dict):
            raise InputError(f"{source}: [choose] must be a table")
        for key in table:
            if key not in CHOOSE_KEYS:
                raise unknown_name(f"[choose] key in {source}:", key, CHOOSE_KEYS)
        choose = Choice(**table)
        for key in ("seed", "episodes", "every"):
            value = getattr(choose, key)
            if not isinstance(value, int) or isinstance(value, bool):
                raise InputError(f"{source}: choose.{key} must be a whole number, got {value!r}")
        if choose.episodes < 1:
            raise InputError(f"{source}: choose.episodes must be 1 or more, got {choose.episodes}")
        from planargait.pipelines.selection import check_validation_settings

        try:
            check_validation_settings(choose.seed, choose.episodes, choose.targets, choose.every)
        except InputError as error:
            raise InputError(f"{source}: choose: {error}") from None
    return choose


def recipe_from_plan(plan: dict[str, Any]) -> Recipe:
    """The recipe a ``recipe.json`` (or a sweep trial) holds."""
    stages = [Stage(s["name"], config_from_dict(copy.deepcopy(s["config"]), source=f"recipe stage {s['name']}"))
              for s in plan["stages"]]
    choose = None if plan.get("choose") is None else Choice(**plan["choose"])
    alternatives = {name: recipe_from_plan(inner) for name, inner in plan.get("alternatives", {}).items()}
    return Recipe(stages, choose, plan.get("source", "recipe"), alternatives)


def _settings(plan: dict[str, Any]) -> dict[str, Any]:
    """What must match for a recipe's folder to go on: the stages' settings and the choices, at every level (not
    the files' paths, which differ between a sweep and the command line)."""
    return {"stages": plan.get("stages"), "choose": plan.get("choose"),
            "alternatives": {name: _settings(inner) for name, inner in (plan.get("alternatives") or {}).items()}}


def train_recipe(recipe: Recipe, out: str | Path) -> RecipeResult:
    """Train ``recipe`` into ``out``, or go on with it there (the same plan); see the module's docstring."""
    from planargait.learn.runs import RunDir
    from planargait.learn.trainer import train

    out = Path(out)
    state_path = RunLayout(out).recipe
    plan = recipe.plan()
    if state_path.is_file():
        state = json.loads(state_path.read_text())
        if _settings(state) != _settings(plan):
            raise InputError(f"{out} holds another recipe (its {RECIPE_FILE} differs: a stage's settings, the seed or "
                             "the choice); give a new --out, or the same recipe and settings to continue it")
    elif out.exists() and any(out.iterdir()):
        raise InputError(f"{out} exists and is not a recipe's folder; give a new --out")
    else:
        state = {**plan, "finished_stages": []}
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(state_path, json.dumps(state, indent=2) + "\n")
    if RunLayout(out).config.is_file():
        return RecipeResult(out, True)
    if recipe.alternatives:
        return _train_alternatives(recipe, out)
    trained = []
    for index, stage in enumerate(recipe.stages):
        if stage.name in state["finished_stages"]:
            continue
        folder, config = stage_folder(out, stage.name), recipe.stage_config(index, out)
        run = RunDir(folder)
        if run.is_run() and (run.checkpoints() or config.starts > 1):
            result = train(config, resume=folder)
        else:
            if folder.exists():
                shutil.rmtree(folder)  # stopped before its first checkpoint: it starts again
            result = train(config, out=folder)
        trained.append(stage.name)
        if not result.finished:
            return RecipeResult(out, False, result.stopped_by, trained)
        state["finished_stages"].append(stage.name)
        atomic_write_text(state_path, json.dumps(state, indent=2) + "\n")
    _make_the_run(recipe, out)
    return RecipeResult(out, True, None, trained)


def _make_the_run(recipe: Recipe, out: Path) -> None:
    """``out`` becomes a run of the chosen checkpoint of the last stage (or of its newest)."""
    from planargait.learn.runs import RunDir, checkpoint_as_run
    from planargait.pipelines.selection import select_checkpoint, validate_checkpoints

    last = stage_folder(out, recipe.stages[-1].name)
    if recipe.choose is None:
        newest, _ = RunDir(last).latest_checkpoint()
        checkpoint_as_run(last, newest, out, into=True)
        return
    choose = recipe.choose
    validation = validate_checkpoints(last, choose.seed, choose.episodes, choose.targets, choose.every)
    select_checkpoint(last, validation, out, into=True)


def _train_alternatives(recipe: Recipe, out: Path) -> RecipeResult:
    """Each alternative into ``out/alternatives/NAME``, then ``out`` a run of the one chosen on validation seeds."""
    from planargait.pipelines.selection import choose_among

    runs, trained = {}, []
    for name, alternative in recipe.alternatives.items():
        runs[name] = RunLayout(out).alternatives / name
        result = train_recipe(alternative, runs[name])
        trained += [f"{name}/{stage}" for stage in result.stages_trained]
        if not result.finished:
            return RecipeResult(out, False, result.stopped_by, trained)
    choose = recipe.choose
    validation = choose_among(runs, out, choose.seed, choose.episodes, choose.targets)
    chosen = RunLayout(runs[validation.best["alternative"]])
    made = RunLayout(out)
    for path in sorted(chosen.path.iterdir()):  # the chosen run's files; config.toml, which makes out a run, last
        if path.is_file() and path.name not in (made.recipe.name, made.config.name):
            shutil.copyfile(path, out / path.name)
    atomic_write_text(made.config, chosen.config.read_text())
    return RecipeResult(out, True, None, trained)
