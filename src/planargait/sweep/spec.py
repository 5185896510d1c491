"""Sweep files: a grid (and random samples) over any training setting, checked before anything starts.

::

    name = "paper"
    [base]                      # any TrainConfig fields, as in a --config file
    algo = "ppo"
    steps = 2000000
    [grid]                      # every combination; dotted keys reach nested settings
    preset = ["proposed", "comparative"]
    seed = [0, 1, 2, 3, 4]
    [conditions]                # optional: named sets of settings, each crossed with the grid
    default = {}                # (an ablation that changes one thing at a time)
    no_bootstrap = { "reinforce.bootstrap_truncation" = false }
    [random]                    # optional: `samples` draws, crossed with the grid
    samples = 4
    seed = 0
    "ppo.learning_rate" = { loguniform = [1e-5, 1e-4] }
    [evaluate]                  # after training, every trial is evaluated
    episodes = 5
    seed = 0
    [records]                   # optional: every finished trial writes its record, named
    prefix = "paper"            # prefix-<trial id>, into --records; a recorded trial is skipped
                                # (not with --smoke, which records nothing)
    [smoke]                     # --smoke: these settings on top, for a run in minutes
    steps = 2048
    grid = { seed = [0, 1] }

A top-level ``recipe = "../recipes/NAME.toml"`` (relative to the sweep file) makes every trial that recipe
(``planargait train --recipe``): [base], the grid, the conditions and [smoke] are then settings on every
stage, over each stage's own config file.
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planargait.errors import InputError, unknown_name
from planargait.learn.config import TrainConfig, apply_overrides, config_from_dict, read_toml_file

TOP_KEYS = ("name", "recipe", "base", "grid", "conditions", "random", "evaluate", "records", "smoke")
DISTRIBUTIONS = ("uniform", "loguniform", "choice", "randint")


@dataclass
class Trial:
    """One point of the sweep: its id, the swept values and the full training config."""

    trial_id: str
    params: dict[str, Any]
    config: TrainConfig  # with a recipe: its last stage's
    recipe: dict[str, Any] | None = None  # planargait.pipelines.recipe.Recipe.plan(), every setting applied


@dataclass
class SweepSpec:
    name: str
    trials: list[Trial]
    swept: list[str]
    eval_episodes: int = 5
    eval_seed: int = 0
    source: str = ""
    records_prefix: str | None = None
    notes: list[str] = field(default_factory=list)


def load_sweep(path: str | Path, smoke: bool = False) -> SweepSpec:
    data = read_toml_file(path, "sweep", " (shipped: sweeps/paper.toml, sweeps/ablation.toml)")
    return parse_sweep(data, source=str(path), smoke=smoke)


def parse_sweep(data: dict[str, Any], source: str = "sweep", smoke: bool = False) -> SweepSpec:
    for key in data:
        if key not in TOP_KEYS:
            raise unknown_name(f"sweep table in {source}:", key, TOP_KEYS)
    data = copy.deepcopy(data)
    if smoke:
        data = _apply_smoke(data, source)
    base = _table(data, "base", source)
    grid = _table(data, "grid", source)
    random_table = _table(data, "random", source)
    evaluate = _table(data, "evaluate", source)
    for key in evaluate:
        if key not in ("episodes", "seed"):
            raise unknown_name(f"[evaluate] key in {source}:", key, ("episodes", "seed"))
    episodes = evaluate.get("episodes", 5)
    seed = evaluate.get("seed", 0)
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise InputError(f"{source}: evaluate.episodes must be an integer >= 1, got {episodes!r}")
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise InputError(f"{source}: evaluate.seed must be an integer, got {seed!r}")
    recipe_path = _recipe_path(data, source)
    base_config = config_from_dict({} if recipe_path else base, source=f"{source} [base]")
    for key, values in grid.items():
        if not isinstance(values, list):
            raise InputError(f"{source}: grid.{key} must be a list of values, got {values!r}")
        if not values:
            raise InputError(f"{source}: grid.{key} is empty; give at least one value")
    samples = _random_samples(random_table, source)
    conditions = _conditions(_table(data, "conditions", source), source)
    swept = (["condition"] if conditions else []) + list(grid) + ([k for k in samples[0]] if samples else [])
    trials = []
    combos = list(itertools.product(*grid.values())) if grid else [()]
    for condition, settings in (conditions or {"": {}}).items():
        if recipe_path is None:
            condition_config = _trial_config(base_config, settings, f"{source} [conditions] {condition}")
        for combo in combos:
            for sample in samples or [{}]:
                params = ({"condition": condition} if conditions else {}) | dict(zip(grid, combo)) | sample
                swept_values = {k: v for k, v in params.items() if k != "condition"}
                if recipe_path is not None:
                    trials.append(_recipe_trial(recipe_path, {**_flatten(base), **settings, **swept_values},
                                                params, f"{source} [conditions] {condition}" if condition else source))
                    continue
                config = _trial_config(condition_config, swept_values, source)
                trials.append(Trial(trial_id=_trial_id(params), params=params, config=config))
    ids = [t.trial_id for t in trials]
    if len(set(ids)) != len(ids):
        raise InputError(f"{source}: two trials have the same settings; remove duplicate grid values")
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise InputError(f"{source}: name must be a non-empty string")
    records = _table(data, "records", source)
    for key in records:
        if key != "prefix":
            raise unknown_name(f"[records] key in {source}:", key, ("prefix",))
    prefix = records.get("prefix")
    if prefix is not None and (not isinstance(prefix, str) or not prefix.strip()):
        raise InputError(f"{source}: records.prefix must be a non-empty string, got {prefix!r}")
    return SweepSpec(name=name, trials=trials, swept=swept, eval_episodes=episodes, eval_seed=seed, source=source,
                     records_prefix=prefix)


def _recipe_path(data: dict[str, Any], source: str) -> Path | None:
    recipe = data.get("recipe")
    if recipe is None:
        return None
    if not isinstance(recipe, str) or not recipe:
        raise InputError(f"{source}: recipe must be a recipe file's path, relative to the sweep file, got {recipe!r}")
    return Path(source).parent / recipe


def _recipe_trial(path: Path, settings: dict[str, Any], params: dict[str, Any], source: str) -> Trial:
    """A trial that trains the recipe in ``path`` with ``settings`` (dotted keys) on every stage."""
    from planargait.pipelines.recipe import load_recipe

    items = [f"{key}={_toml_literal(value)}" for key, value in settings.items()]
    try:
        recipe = load_recipe(path, items)
    except InputError as error:
        raise InputError(f"{source}: {error}") from None
    return Trial(trial_id=_trial_id(params), params=params, config=recipe.last_config, recipe=recipe.plan())


def _conditions(table: dict[str, Any], source: str) -> dict[str, dict[str, Any]]:
    """``name -> {dotted key: value}`` of the [conditions] table (checked: names and settings)."""
    for name, settings in table.items():
        if not isinstance(settings, dict):
            raise InputError(f"{source}: conditions.{name} must be a table of settings, e.g. "
                             "{ \"reinforce.gamma\" = 0.99 }, got " + repr(settings))
        if not name.replace("_", "").replace("-", "").isalnum():
            raise InputError(f"{source}: condition name {name!r} must be letters, digits, - and _")
    return {name: _flatten(settings) for name, settings in table.items()}


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def _table(data: dict[str, Any], key: str, source: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise InputError(f"{source}: [{key}] must be a table, got {value!r}")
    return value


def _apply_smoke(data: dict[str, Any], source: str) -> dict[str, Any]:
    """The ``[smoke]`` settings on top; a smoke run writes no records (a committed record
    makes the real sweep skip its trial)."""
    smoke = _table(data, "smoke", source)
    data.pop("records", None)
    for key, value in smoke.items():
        if key in ("grid", "evaluate", "random"):
            if not isinstance(value, dict):
                raise InputError(f"{source}: smoke.{key} must be a table")
            data.setdefault(key, {}).update(value)
        else:
            _set_dotted(data.setdefault("base", {}), key, value)
    return data


def _set_dotted(table: dict[str, Any], key: str, value: Any) -> None:
    parts = key.split(".")
    for part in parts[:-1]:
        table = table.setdefault(part, {})
    table[parts[-1]] = value


def _trial_config(base: TrainConfig, params: dict[str, Any], source: str) -> TrainConfig:
    items = []
    for key, value in params.items():
        items.append(f"{key}={_toml_literal(value)}")
    try:
        return apply_overrides(base, items)
    except InputError as error:
        raise InputError(f"{source}: in the grid: {error}") from None


def _toml_literal(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_literal(v) for v in value) + "]"
    return repr(value)


def _random_samples(table: dict[str, Any], source: str) -> list[dict[str, Any]]:
    if not table:
        return []
    count = table.get("samples")
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise InputError(f"{source}: random.samples must be an integer >= 1, got {count!r}")
    seed = table.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise InputError(f"{source}: random.seed must be an integer, got {seed!r}")
    rng = np.random.default_rng(seed)
    specs = {k: v for k, v in table.items() if k not in ("samples", "seed")}
    if not specs:
        raise InputError(f"{source}: [random] has no setting to sample; add e.g. \"ppo.learning_rate\" = {{ loguniform = [1e-5, 1e-4] }}")
    samples = [{} for _ in range(count)]
    for key, spec in specs.items():
        if not isinstance(spec, dict) or len(spec) != 1:
            raise InputError(f"{source}: random.{key} must be one of {{ uniform | loguniform | choice | randint = [...] }}")
        kind, args = next(iter(spec.items()))
        if kind not in DISTRIBUTIONS:
            raise unknown_name(f"distribution for random.{key}:", kind, DISTRIBUTIONS)
        if not isinstance(args, list) or not args:
            raise InputError(f"{source}: random.{key}.{kind} needs a list of values")
        for sample in samples:
            sample[key] = _draw(rng, kind, args, key, source)
    return samples


def _draw(rng: np.random.Generator, kind: str, args: list, key: str, source: str) -> Any:
    if kind == "choice":
        return args[int(rng.integers(len(args)))]
    if len(args) != 2 or not all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args):
        raise InputError(f"{source}: random.{key}.{kind} needs [low, high] numbers, got {args!r}")
    low, high = float(args[0]), float(args[1])
    if not low < high:
        raise InputError(f"{source}: random.{key}.{kind} needs low < high, got {args!r}")
    if kind == "uniform":
        return float(rng.uniform(low, high))
    if kind == "loguniform":
        if low <= 0:
            raise InputError(f"{source}: random.{key}.loguniform needs positive bounds, got {args!r}")
        return float(math.exp(rng.uniform(math.log(low), math.log(high))))
    return int(rng.integers(int(low), int(high) + 1))


def _trial_id(params: dict[str, Any]) -> str:
    parts = []
    for key, value in params.items():
        text = f"{value:.4g}" if isinstance(value, float) else str(value)
        parts.append(f"{key}={text}")
    ident = ",".join(parts) or "base"
    return "".join(c if c.isalnum() or c in "=,.-_" else "_" for c in ident)
