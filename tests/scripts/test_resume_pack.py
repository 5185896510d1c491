"""scripts/resume_pack.py carries an unfinished run, or a sweep's trial, to another machine."""

import json

from planargait.learn import TrainConfig, train
from planargait.learn.runs import RunDir


def test_a_sweep_trial_packs_under_its_sweep_and_unpacks_where_a_sweep_resumes_it(tmp_path, load_script):
    script = load_script("resume_pack")
    script.PACKS = tmp_path / "resume"
    run = tmp_path / "sweeps" / "ablation" / "trials" / "condition=walks,seed=0"
    train(TrainConfig(episodes=4, envs=2), out=run)
    packed = script.pack(run, "ablation/trials/condition=walks,seed=0")
    assert packed == tmp_path / "resume" / "ablation" / "trials" / "condition=walks,seed=0"
    assert {p.name for p in packed.iterdir()} == {"config.toml", "checkpoints", "metrics.csv.gz", "note.json"}
    unpacked = script.unpack("ablation/trials/condition=walks,seed=0", tmp_path / "elsewhere")
    assert unpacked == tmp_path / "elsewhere" / "ablation" / "trials" / "condition=walks,seed=0"
    assert RunDir(unpacked).checkpoints() and (unpacked / "metrics.csv").read_bytes() == (run / "metrics.csv").read_bytes()
    assert script.pack(run).name == run.name  # by default a pack is named after its run


def test_a_run_still_training_its_starts_packs_them_and_resumes_as_if_never_moved(tmp_path, load_script):
    import shutil

    from planargait.learn.config import apply_overrides

    script = load_script("resume_pack")
    script.PACKS = tmp_path / "resume"
    config = apply_overrides(TrainConfig(algo="ppo", steps=1024, envs=2, log_every_steps=128),
                             ["ppo.n_steps=64", "ppo.batch_size=64", "ppo.n_epochs=1", "ppo.net_arch=[16, 16]",
                              "starts=2", "start_steps=512"])
    run = train(config, out=tmp_path / "runs" / "multi").run
    # As if stopped inside start 1: its checkpoint, the choice and everything after it are gone.
    shutil.rmtree(run.layout.start(1) / "checkpoints")
    for path in (run.layout.starts_summary, run.policy_path, *run.checkpoints()):
        path.unlink()
    packed = script.pack(run.path)
    assert {p.name for p in (packed / "starts").iterdir()} == {"start-0", "start-1"}
    assert list((packed / "starts" / "start-0" / "checkpoints").iterdir())
    assert json.loads((packed / "note.json").read_text())["starts"] == {"start-0": 512, "start-1": 0}
    moved = train(config, resume=script.unpack("multi", tmp_path / "elsewhere"))
    stayed = train(config, resume=run.path)
    assert moved.finished and moved.counters == stayed.counters
    assert moved.run.layout.starts_summary.read_text() == stayed.run.layout.starts_summary.read_text()


def test_nothing_to_pack_or_unpack_is_one_line_of_bad_input(tmp_path, load_script):
    import pytest

    from planargait.errors import InputError

    script = load_script("resume_pack")
    script.PACKS = tmp_path / "resume"
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="no valid checkpoint to pack"):
        script.pack(tmp_path / "empty")
    with pytest.raises(InputError, match="no pack 'missing'"):
        script.unpack("missing", tmp_path)
    assert not script.PACKS.exists()


def test_a_recipe_of_alternatives_stopped_in_a_stage_packs_and_goes_on_elsewhere_as_where_it_stopped(
        tmp_path, load_script, tiny_recipe):
    from planargait.learn.config import load_config_file
    from planargait.pipelines.recipe import load_recipe, train_recipe

    script = load_script("resume_pack")
    script.PACKS = tmp_path / "resume"
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        tiny_recipe(tmp_path / name, choose=tiny_recipe.choice if name == "a" else "")
    (tmp_path / "either.toml").write_text('[[alternative]]\nname = "a"\nrecipe = "a/recipe.toml"\n[[alternative]]\n'
                                          'name = "b"\nrecipe = "b/recipe.toml"\n[choose]\nseed = 500\nepisodes = 1\n')
    recipe = load_recipe(tmp_path / "either.toml")
    out = tmp_path / "sweeps" / "k" / "trials" / "t"
    # alternative a finished; b stopped at 128 of its first stage's 256 steps
    (out / "alternatives").mkdir(parents=True)
    (out / "recipe.json").write_text(json.dumps({**recipe.plan(), "finished_stages": []}))
    train_recipe(recipe.alternatives["a"], out / "alternatives" / "a")
    b = out / "alternatives" / "b"
    (b / "stages").mkdir(parents=True)
    (b / "recipe.json").write_text(json.dumps({**recipe.alternatives["b"].plan(), "finished_stages": []}))
    stopped = load_config_file(tmp_path / "b" / "first.toml")
    stopped.steps = 128
    train(stopped, out=b / "stages" / "first")
    packed = script.pack(out, "k/trials/t")
    assert json.loads((packed / "note.json").read_text())["stages"] == {"a/first": 256, "a/second": 256,
                                                                        "b/first": 128}
    finished = packed / "alternatives" / "a"  # a run of its choice: its policy, its stages' history only
    assert (finished / "policy.safetensors").is_file() and (finished / "validation.csv").is_file()
    assert not list((finished / "stages").rglob("*.safetensors"))
    moved = script.unpack("k/trials/t", tmp_path / "elsewhere")
    assert moved == tmp_path / "elsewhere" / "k" / "trials" / "t"
    went_on = train_recipe(recipe, moved)
    stayed = train_recipe(recipe, out)
    assert went_on.finished and went_on.stages_trained == stayed.stages_trained == ["b/first", "b/second"]
    assert (moved / "alternatives.csv").read_text() == (out / "alternatives.csv").read_text()
    assert (moved / "policy.safetensors").read_bytes() == (out / "policy.safetensors").read_bytes()
