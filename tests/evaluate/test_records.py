"""planargait.evaluate.records: which condition a record counts for, and which records a sweep has."""

import pytest

from planargait.evaluate.records import condition_of, record_name, sweep_records


@pytest.mark.parametrize("name, preset, condition", [
    ("matrix-ppo-condition-planar-deg-seed-3", "planar_deg", "planar_deg"),
    ("matrix-ppo-condition-humanlike-no-planar-seed-0", "humanlike", "humanlike_no_planar"),  # not its preset
    ("matrix-ppo-condition-humanlike-seed-12", "humanlike", "humanlike"),
    ("ppo-humanlike-clock10-fast-s0", "humanlike", "humanlike"),  # not a sweep record: its preset
])
def test_a_sweep_record_counts_for_its_condition_and_any_other_for_its_preset(name, preset, condition):
    assert condition_of(name, preset) == condition


def test_a_record_name_gives_back_its_condition():
    assert condition_of(record_name("matrix-ppo", "condition=humanlike_no_planar,seed=4"), "humanlike") \
        == "humanlike_no_planar"


def _record(folder, complete=True):
    (folder / "evaluation").mkdir(parents=True)
    (folder / "config.toml").write_text('preset = "proposed"\n')
    if complete:
        (folder / "evaluation" / "gait.json").write_text("{}")


def test_a_sweep_has_its_complete_records_only(tmp_path):
    _record(tmp_path / "matrix-ppo-condition-pv3-seed-1")
    _record(tmp_path / "matrix-ppo-condition-proposed-seed-0")
    _record(tmp_path / "matrix-ppo-condition-proposed-seed-1", complete=False)  # still being written
    _record(tmp_path / "matrix-reinforce-preset-proposed-seed-0")  # another sweep
    _record(tmp_path / "ppo-proposed-s0")
    assert [p.name for p in sweep_records(tmp_path, "matrix-ppo")] == [
        "matrix-ppo-condition-proposed-seed-0", "matrix-ppo-condition-pv3-seed-1"]
    assert sweep_records(tmp_path, "matrix-sac") == []


def test_a_record_of_a_chosen_checkpoint_keeps_which_one_and_why(tmp_path):
    from planargait.evaluate.records import write_record
    from planargait.layout import RunLayout

    run = RunLayout(tmp_path / "chosen")
    run.path.mkdir()
    run.config.write_text('algo = "ppo"\n')
    run.metrics.write_text("env_steps,wall_time_s\n4096,1.0\n8192,2.0\n")
    run.selected_from.write_text("run: runs/x\ncheckpoint: ckpt_000000004096.safetensors\nenv_steps: 4096\n")
    run.selection.write_text("env_steps,chosen\n4096,True\n8192,False\n")
    record = RunLayout(write_record(run.path, tmp_path / "record", None))
    assert record.selected_from.read_text() == run.selected_from.read_text()
    assert record.selection.read_text() == run.selection.read_text()
    assert not record.starts_summary.exists()
