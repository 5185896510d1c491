"""Recipes: stages trained one from the other, and a checkpoint of the last chosen (pipelines/recipe.py)."""

import json

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.learn import load_policy, train
from planargait.learn.config import load_config_file
from planargait.learn.runs import RunDir, read_checkpoint
from planargait.pipelines.recipe import load_recipe, train_recipe

CHOICE = "[choose]\nseed = 500\nepisodes = 1\n"

def test_a_recipe_trains_each_stage_from_the_one_before_and_becomes_a_run_of_the_chosen_checkpoint(tmp_path, tiny_recipe):
    path = tiny_recipe(tmp_path)
    out = tmp_path / "out"
    result = train_recipe(load_recipe(path, ["seed=3"]), out)
    assert result.finished and result.stages_trained == ["first", "second"]
    first, second = RunDir(out / "stages" / "first"), RunDir(out / "stages" / "second")
    assert first.load_config().seed == second.load_config().seed == 3
    assert second.load_config().init_from == str(out / "stages" / "first")
    assert first.load_config().init_from == ""
    # the run of the chosen checkpoint: stage 2's config, its validation table, that checkpoint's policy
    run = RunDir(out)
    assert run.is_run() and run.config_path.read_text() == second.config_path.read_text()
    table = (out / "validation.csv").read_text().splitlines()
    assert len(table) == 1 + len(second.checkpoints())
    chosen = [line.split(",")[1] for line in table[1:] if line.endswith("True")]
    assert len(chosen) == 1 and f"checkpoint: {chosen[0]}" in (out / "selected_from.txt").read_text()
    observation = np.linspace(-1, 1, 22)
    np.testing.assert_allclose(load_policy(out).act(observation),
                               load_policy(second.checkpoints_path / chosen[0]).act(observation))
    state = json.loads((out / "recipe.json").read_text())
    assert state["finished_stages"] == ["first", "second"]
    assert [stage["config"]["seed"] for stage in state["stages"]] == [3, 3]
    assert state["choose"] == {"seed": 500, "episodes": 1, "targets": "walk", "every": 1}
    # its record keeps the plan and each stage's settings and curves, no checkpoint
    from planargait.evaluate.records import write_record

    record = write_record(out, tmp_path / "record", None)
    assert json.loads((record / "recipe.json").read_text()) == state
    for name in ("first", "second"):
        assert (record / "stages" / name / "config.toml").read_text() == (out / "stages" / name / "config.toml").read_text()
        assert (record / "stages" / name / "metrics.csv").is_file()
    assert not list(record.rglob("*.safetensors"))
    # the same command again: nothing trains
    policy_bytes = second.policy_path.read_bytes()
    again = train_recipe(load_recipe(path, ["seed=3"]), out)
    assert again.finished and again.stages_trained == [] and second.policy_path.read_bytes() == policy_bytes
    with pytest.raises(InputError, match="holds another recipe"):
        train_recipe(load_recipe(path, ["seed=4"]), out)


def test_a_stopped_recipe_goes_on_from_its_stage_and_without_a_choice_keeps_the_last_policy(tmp_path, tiny_recipe):
    path = tiny_recipe(tmp_path, choose="")
    recipe = load_recipe(path)
    out = tmp_path / "out"
    # stage 1 stopped at 128 of its 256 steps, as a stop leaves it (the budget may grow on a resume)
    stopped = load_config_file(tmp_path / "first.toml")
    stopped.steps = 128
    (out / "stages").mkdir(parents=True)
    (out / "recipe.json").write_text(json.dumps({**recipe.plan(), "finished_stages": []}))
    train(stopped, out=out / "stages" / "first")
    rows_before = len(RunDir(out / "stages" / "first").metrics_path.read_text().splitlines())
    result = train_recipe(recipe, out)
    assert result.finished and result.stages_trained == ["first", "second"]
    first = RunDir(out / "stages" / "first")
    assert read_checkpoint(first.checkpoints()[-1])["counters"]["env_steps"] == 256
    assert len(first.metrics_path.read_text().splitlines()) > rows_before
    assert not (out / "validation.csv").exists()
    newest = RunDir(out / "stages" / "second").checkpoints()[-1]
    assert f"checkpoint: {newest.name}" in (out / "selected_from.txt").read_text()


@pytest.mark.parametrize("text, message", [
    ("", "no [[stage]]"),
    ('[[stage]]\nname = "a"\nconfig = "first.toml"\n[extra]\n', "unknown recipe table"),
    ('[[stage]]\nname = "a"\n', "exactly a name and a config"),
    ('[[stage]]\nname = "a b"\nconfig = "first.toml"\n', "letters, digits"),
    ('[[stage]]\nname = "a"\nconfig = "first.toml"\n[[stage]]\nname = "a"\nconfig = "first.toml"\n',
     "is taken"),
    ('[[stage]]\nname = "a"\nconfig = "missing.toml"\n', "no such config file"),
    ('[[stage]]\nname = "a"\nconfig = "first.toml"\n[[stage]]\nname = "b"\nconfig = "warm.toml"\n',
     "leave it out of its config"),
    ('[[stage]]\nname = "a"\nconfig = "first.toml"\n[choose]\nseed = 1000\nepisodes = 20\n', "held-out seeds"),
    ('[[stage]]\nname = "a"\nconfig = "first.toml"\n[choose]\ntargets = "fast"\n', "no such set of targets"),
    ('[[stage]]\nname = "a"\nconfig = "first.toml"\n[choose]\nseeds = 3\n', "unknown [choose] key"),
])
def test_a_bad_recipe_is_refused_in_one_line_before_anything_trains(tmp_path, tiny_recipe, text, message):
    tiny_recipe(tmp_path)
    (tmp_path / "warm.toml").write_text('extends = "first.toml"\ninit_from = "runs/x"\n')
    (tmp_path / "bad.toml").write_text(text)
    with pytest.raises(InputError, match=message.replace("[", r"\[")) as error:
        load_recipe(tmp_path / "bad.toml")
    assert "\n" not in str(error.value)


def test_a_recipe_will_not_write_into_a_folder_that_is_not_its_own(tmp_path, tiny_recipe):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not a recipe's folder"):
        train_recipe(load_recipe(tiny_recipe(tmp_path)), tmp_path / "out")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["notes.txt"]


def _alternatives(folder, tiny_recipe, choose=CHOICE):
    for name in ("a", "b"):
        (folder / name).mkdir()
        tiny_recipe(folder / name, choose="" if name == "b" else tiny_recipe.choice)
    path = folder / "either.toml"
    path.write_text('[[alternative]]\nname = "a"\nrecipe = "a/recipe.toml"\n'
                    '[[alternative]]\nname = "b"\nrecipe = "b/recipe.toml"\n' + choose)
    return path


def test_a_recipe_of_alternatives_trains_each_and_becomes_a_run_of_the_one_chosen_on_validation_seeds(tmp_path, tiny_recipe):
    import csv

    out = tmp_path / "out"
    result = train_recipe(load_recipe(_alternatives(tmp_path, tiny_recipe), ["seed=1"]), out)
    assert result.finished and result.stages_trained == ["a/first", "a/second", "b/first", "b/second"]
    rows = list(csv.DictReader(open(out / "alternatives.csv")))
    assert [row["alternative"] for row in rows] == ["a", "b"] and [row["chosen"] for row in rows].count("True") == 1
    ranks = [(int(row["targets_missed"]), int(row["falls"]), float(row["mean_waveform_rms_deg"])) for row in rows]
    chosen = next(row["alternative"] for row in rows if row["chosen"] == "True")
    assert ranks[["a", "b"].index(chosen)] == min(ranks)  # the first of equals
    assert chosen == "a" or ranks[0] > ranks[1]
    picked = RunDir(out / "alternatives" / chosen)
    assert (out / "policy.safetensors").read_bytes() == picked.policy_path.read_bytes()
    assert RunDir(out).config_path.read_text() == picked.config_path.read_text()
    assert load_config_file(out / "alternatives" / "b" / "stages" / "second" / "config.toml").seed == 1
    from planargait.evaluate.records import write_record

    record = write_record(out, tmp_path / "record", None)
    assert (record / "alternatives.csv").read_text() == (out / "alternatives.csv").read_text()
    for name in ("a", "b"):
        assert (record / "alternatives" / name / "recipe.json").is_file()
        assert (record / "alternatives" / name / "stages" / "second" / "metrics.csv").is_file()
    assert (record / "alternatives" / "a" / "validation.csv").is_file()
    assert not list(record.rglob("*.safetensors"))
    assert train_recipe(load_recipe(tmp_path / "either.toml", ["seed=1"]), out).stages_trained == []
    (tmp_path / "elsewhere").mkdir()  # the same recipe read through another path (a sweep's) goes on there too
    moved = load_recipe(tmp_path / "elsewhere" / ".." / "either.toml", values={"seed": 1})
    assert moved.plan() != load_recipe(tmp_path / "either.toml", ["seed=1"]).plan()
    assert train_recipe(moved, out).stages_trained == []


@pytest.mark.parametrize("text, message", [
    ('[[alternative]]\nname = "a"\nrecipe = "a/recipe.toml"\n[[alternative]]\nname = "b"\nrecipe = "b/recipe.toml"\n',
     "needs a [choose] table"),
    ('[[alternative]]\nname = "a"\nrecipe = "a/recipe.toml"\n' + CHOICE, "two or more"),
    ('[[alternative]]\nname = "a"\nrecipe = "a/recipe.toml"\n[[alternative]]\nname = "a"\nrecipe = "b/recipe.toml"\n'
     + CHOICE, "is taken"),
    ('[[alternative]]\nname = "a"\nrecipe = "either.toml"\n[[alternative]]\nname = "b"\nrecipe = "b/recipe.toml"\n'
     + CHOICE, "not alternatives of alternatives"),
    ('[[alternative]]\nname = "a"\nrecipe = "a/missing.toml"\n[[alternative]]\nname = "b"\nrecipe = "b/recipe.toml"\n'
     + CHOICE, "no such recipe file"),
    ('[[stage]]\nname = "s"\nconfig = "a/first.toml"\n[[alternative]]\nname = "a"\nrecipe = "a/recipe.toml"\n',
     "not both"),
])
def test_a_bad_recipe_of_alternatives_is_refused_in_one_line(tmp_path, tiny_recipe, text, message):
    _alternatives(tmp_path, tiny_recipe)
    (tmp_path / "bad.toml").write_text(text)
    with pytest.raises(InputError, match=message.replace("[", r"\[")) as error:
        load_recipe(tmp_path / "bad.toml")
    assert "\n" not in str(error.value)
