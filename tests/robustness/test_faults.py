"""Faults survived: SIGKILL during training, damaged checkpoints, a full disk, determinism across processes."""

import csv
import errno
import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest
import torch

from planargait.atomic import atomic_write_text
from planargait.learn import TrainConfig, train
from planargait.learn.runs import RunDir, read_checkpoint


def _cli(*args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "planargait.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def _rows(run):
    with open(run.metrics_path, newline="") as handle:
        return list(csv.reader(handle))


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path):
    episodes = 40
    straight = train(TrainConfig(episodes=episodes), out=tmp_path / "straight")
    out = tmp_path / "killed"
    process = _cli("train", "--episodes", str(episodes), "--out", str(out), "--set", "checkpoint_every_s=0.05")
    run = RunDir(out)
    deadline = time.time() + 60
    target = random.Random(0).randint(5, 25)
    while time.time() < deadline and run.metrics_rows() < target:
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=30)
    assert process.returncode == -signal.SIGKILL
    assert run.metrics_rows() < episodes, "the run finished before it could be killed"
    resumed = _cli("train", "--resume", str(out))
    _, stderr = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, stderr[-1500:]
    rows = _rows(run)
    assert [int(r[1]) for r in rows[1:]] == list(range(1, episodes + 1))  # no duplicated or torn rows
    assert all(len(r) == len(rows[0]) for r in rows)
    a = read_checkpoint(straight.run.checkpoints()[-1])["learner"]["policy"]
    b = read_checkpoint(run.checkpoints()[-1])["learner"]["policy"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_resume_falls_back_past_a_damaged_checkpoint(tmp_path):
    result = train(TrainConfig(episodes=2, checkpoint_every_s=0), out=tmp_path / "run")
    newest = result.run.checkpoints()[-1]
    newest.write_bytes(newest.read_bytes()[: len(newest.read_bytes()) // 2])
    resumed = _cli("train", "--resume", str(result.run.path), "--episodes", "3")
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, stderr[-1500:]
    assert "damaged" in stdout + stderr and "trying an older checkpoint" in stdout + stderr


def test_a_full_disk_destroys_no_earlier_file(tmp_path, monkeypatch):
    path = tmp_path / "gait.json"
    path.write_text("earlier result")

    def no_space(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", no_space)
    with pytest.raises(OSError):
        atomic_write_text(path, "new result")
    assert path.read_text() == "earlier result"
    assert [p.name for p in tmp_path.iterdir()] == ["gait.json"]  # no temporary file left


def test_unwritable_output_is_one_line_exit_2(tmp_path):
    process = _cli("analyze", "human:walk1", "--out", "/proc/planargait-cannot-write-here")
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 2
    assert len(stderr.strip().splitlines()) == 1 and "cannot write or read" in stderr


def test_evaluation_is_identical_across_processes(tmp_path):
    train(TrainConfig(episodes=2), out=tmp_path / "run")
    reports = []
    for name in ("a", "b"):
        process = _cli("evaluate", str(tmp_path / "run"), "--episodes", "2", "--seed", "7", "--no-figures",
                       "--out", str(tmp_path / name))
        _, stderr = process.communicate(timeout=180)
        assert process.returncode == 0, stderr[-1500:]
        data = json.loads((tmp_path / name / "gait.json").read_text())
        data.pop("source", None)
        data["notes"] = [n.replace(str(tmp_path / name), "") for n in data["notes"]]
        reports.append(data)
    assert reports[0] == reports[1]


def test_a_full_disk_while_checkpointing_keeps_the_earlier_checkpoint(tmp_path, monkeypatch):
    result = train(TrainConfig(episodes=1), out=tmp_path / "run")
    before = {p.name: p.read_bytes() for p in result.run.checkpoints()}

    def no_space(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", no_space)
    with pytest.raises(OSError):
        result.run.save_checkpoint({"step": 1}, 10**9, keep=3)
    monkeypatch.undo()
    after = {p.name: p.read_bytes() for p in result.run.checkpoints()}
    assert after == before and not list(result.run.checkpoints_path.glob(".*"))


def test_tensorboard_continues_after_a_resume(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    train(TrainConfig(episodes=3), out=tmp_path / "run")
    train(TrainConfig(episodes=6), resume=tmp_path / "run")
    events = EventAccumulator(str(tmp_path / "run" / "tb"))
    events.Reload()
    steps = [e.step for e in events.Scalars("rollout/episode_length")]
    assert steps == sorted(set(steps)) and len(steps) >= 2
