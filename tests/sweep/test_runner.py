"""Sweeps on a real local Ray (2 CPUs): results, a failing trial, kill and resume, bad addresses."""

import csv
import os
import signal
import subprocess
import sys
import time

import pytest

from planargait.errors import InputError
from planargait.sweep.spec import parse_sweep

ray = pytest.importorskip("ray", reason="Ray is an optional extra: pip install 'planargait[ray]'")

from planargait.sweep.runner import connect, run_sweep  # noqa: E402

SMOKE = {
    "base": {"algo": "reinforce", "episodes": 3},
    "grid": {"preset": ["proposed", "comparative"], "seed": [0, 1]},
    "evaluate": {"episodes": 1},
}


def _rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.slow  # four local Ray sessions (a minute or more); make test-all runs it
def test_smoke_sweep_with_a_failing_trial(tmp_path):
    spec = parse_sweep(SMOKE)
    result = run_sweep(spec, tmp_path / "sweep", cpus=2, fail_trials={"preset=comparative,seed=1"})
    rows = _rows(tmp_path / "sweep" / "results.csv")
    assert len(rows) == 4
    status = {r["trial_id"]: r["status"] for r in rows}
    assert status.pop("preset=comparative,seed=1") == "failed"
    assert set(status.values()) == {"ok"}
    failed = [r for r in rows if r["status"] == "failed"][0]
    assert "told to fail" in failed["error"]
    ok = [r for r in rows if r["status"] == "ok"]
    assert all(r["preset"] and r["seed"] != "" and r["return_mean"] != "" and r["pv3_left"] != "" for r in ok)
    summary = (tmp_path / "sweep" / "summary.md").read_text()
    assert "preset=proposed | 2" in summary and "Failed trials" in summary
    assert (tmp_path / "sweep" / "summary.png").is_file()
    assert len(result.failed) == 1
    with pytest.raises(InputError, match="already holds a sweep"):
        run_sweep(spec, tmp_path / "sweep", cpus=2)
    kept = run_sweep(spec, tmp_path / "sweep", cpus=2, resume=True)  # a resume keeps the failure
    assert len(kept.failed) == 1
    with pytest.raises(InputError, match="give --resume as well"):
        run_sweep(spec, tmp_path / "other", cpus=2, retry_failed=True)
    retried = run_sweep(spec, tmp_path / "sweep", cpus=2, resume=True, retry_failed=True)
    assert {row["trial_id"]: row["status"] for row in retried.rows} == {r["trial_id"]: "ok" for r in rows}


def test_trials_write_their_records_and_a_recorded_trial_is_not_run_again(tmp_path):
    data = {**SMOKE, "grid": {"preset": ["proposed"], "seed": [0, 1]}, "records": {"prefix": "smoke"}}
    spec = parse_sweep(data)
    records = tmp_path / "records"
    run_sweep(spec, tmp_path / "first", cpus=2, records=records)
    names = sorted(p.name for p in records.iterdir())
    assert names == ["smoke-preset-proposed-seed-0", "smoke-preset-proposed-seed-1"]
    for name in names:
        assert {p.name for p in (records / name).iterdir()} == {"config.toml", "metrics.csv", "pipeline.json",
                                                                "evaluation"}
        assert (records / name / "evaluation" / "gait.json").is_file()
    # A new sweep (another machine: no trial folders) with one record missing runs only that trial.
    import shutil

    shutil.rmtree(records / names[1])
    result = run_sweep(spec, tmp_path / "second", cpus=2, records=records)
    status = {row["trial_id"]: row["status"] for row in result.rows}
    assert status == {"preset=proposed,seed=0": "recorded", "preset=proposed,seed=1": "ok"}
    assert not (tmp_path / "second" / "trials" / "preset=proposed,seed=0").exists()
    assert (records / names[1] / "evaluation" / "gait.json").is_file()


def test_a_recipe_sweep_trains_every_stage_of_each_trial_and_records_the_plan(tmp_path, tiny_recipe):
    path = tiny_recipe(tmp_path)
    spec = parse_sweep({"recipe": path.name, "base": {"envs": 2}, "grid": {"seed": [0]},
                        "conditions": {"on": {}, "off": {"reward_weights.planar": 0.0}},
                        "evaluate": {"episodes": 1}, "records": {"prefix": "smoke"}}, source=str(tmp_path / "s.toml"))
    assert [t.trial_id for t in spec.trials] == ["condition=on,seed=0", "condition=off,seed=0"]
    assert spec.trials[1].recipe["stages"][0]["config"]["reward_weights"] == {"planar": 0.0}
    records = tmp_path / "records"
    result = run_sweep(spec, tmp_path / "sweep", cpus=2, records=records)
    assert {row["status"] for row in result.rows} == {"ok"}
    assert {int(float(row["train_env_steps"])) for row in result.rows} == {512}  # 256 a stage
    record = records / "smoke-condition-off-seed-0"
    assert (record / "evaluation" / "gait.json").is_file() and (record / "recipe.json").is_file()
    assert "planar = 0.0" in (record / "stages" / "first" / "config.toml").read_text()
    assert "planar = 0.0" in (record / "config.toml").read_text()


@pytest.mark.slow  # a sweep killed and resumed in subprocesses (a minute or more); make test-all runs it
def test_killed_sweep_resumes_only_unfinished_trials(tmp_path):
    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text(
        '[base]\nalgo = "reinforce"\nepisodes = 3\n[grid]\npreset = ["proposed", "comparative"]\nseed = [0, 1, 2]\n'
        "[evaluate]\nepisodes = 1\n"
    )
    out = tmp_path / "sweep"
    process = subprocess.Popen(
        [sys.executable, "-m", "planargait.cli", "sweep", str(sweep_file), "--cpus", "1", "--out", str(out)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )
    deadline = time.time() + 240
    while time.time() < deadline:
        results = out / "results.csv"
        if results.is_file() and sum(r["status"] == "ok" for r in _rows(results)) >= 1:
            break
        time.sleep(0.5)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    finished_before = {r["trial_id"] for r in _rows(out / "results.csv") if r["status"] == "ok"}
    assert 1 <= len(finished_before) < 6, "the sweep finished before it could be killed"
    stamps = {t: (out / "trials" / t / "evaluation" / "gait.json").stat().st_mtime for t in finished_before}
    resumed = subprocess.run(
        [sys.executable, "-m", "planargait.cli", "sweep", str(sweep_file), "--cpus", "2", "--out", str(out), "--resume"],
        capture_output=True, text=True, timeout=600,
    )
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    rows = _rows(out / "results.csv")
    assert len(rows) == 6 and {r["status"] for r in rows} == {"ok"}
    for trial, stamp in stamps.items():  # finished trials were not run again
        assert (out / "trials" / trial / "evaluation" / "gait.json").stat().st_mtime == stamp


def test_unreachable_cluster_is_a_clear_error_not_a_hang():
    start = time.time()
    with pytest.raises(InputError, match="cannot reach the Ray cluster at 127.0.0.1:9"):
        connect("ray://127.0.0.1:9", None)
    with pytest.raises(InputError, match="not auto or HOST:PORT"):
        connect("ray://nohost", None)
    assert time.time() - start < 20


def test_a_stopped_sweep_leaves_its_unstarted_and_stopped_trials_to_resume():
    # What Tune's fit gives back after SIGINT: a finished trial, a failed one, one stopped mid-run
    # (no error, no final result) and one never started (no config). It used to crash on the last.
    from types import SimpleNamespace

    from planargait.sweep.runner import SweepResult, _record_fit_results

    spec = parse_sweep(SMOKE)
    ids = [t.trial_id for t in spec.trials]
    trial = {i: {"id": i, "params": {}, "run_dir": f"/runs/{i}"} for i in ids}
    results = [
        SimpleNamespace(config={"trial": trial[ids[0]]}, metrics={"status": "ok", "return_mean": 3.0}, error=None),
        SimpleNamespace(config={"trial": trial[ids[1]]}, metrics={}, error=RuntimeError("boom")),
        SimpleNamespace(config={"trial": trial[ids[2]]}, metrics={"training_iteration": 4}, error=None),
        SimpleNamespace(config=None, metrics=None, error=None),
    ]
    rows: dict = {}
    _record_fit_results(rows, spec, results)
    assert {i: r["status"] for i, r in rows.items()} == {ids[0]: "ok", ids[1]: "failed"}
    result = SweepResult(None, list(rows.values()), ids)
    assert [r["trial_id"] for r in result.failed] == [ids[1]]
    assert result.unfinished == ids[2:]


def test_a_stopped_sweep_says_how_to_go_on_and_exits_130(tmp_path, monkeypatch, capsys):
    from planargait import cli
    from planargait.sweep import runner

    sweep = tmp_path / "s.toml"
    sweep.write_text('[base]\nalgo = "reinforce"\nepisodes = 3\n[grid]\nseed = [0, 1]\n')
    stopped = lambda spec, target, **options: runner.SweepResult(tmp_path, [], [t.trial_id for t in spec.trials])  # noqa: E731
    monkeypatch.setattr(runner, "run_sweep", stopped)
    with pytest.raises(SystemExit) as stop:
        cli.main(["sweep", str(sweep), "--out", str(tmp_path / "out")])
    assert stop.value.code == 130
    out = " ".join(capsys.readouterr().out.split())
    assert "stopped before 2 trials finished" in out and "--resume" in out
