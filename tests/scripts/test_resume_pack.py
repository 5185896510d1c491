"""scripts/resume_pack.py carries an unfinished run, or a sweep's trial, to another machine."""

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
