"""A file from outside never runs code: crafted pickle payloads in every kind of file planargait loads.

Each payload would create a sentinel file when unpickled. Every loader must answer
with one line and exit 2, and the sentinel must not exist afterwards. The last test
shows that the payloads are live: ``convert --trust-pickle`` (the one command that
unpickles, on the user's word) does run them.
"""

import hashlib
import io
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import torch

from planargait.learn import TrainConfig, train
from planargait.learn.artifacts import LEGACY_CHECKPOINT_MAGIC


class Payload:
    """Unpickling this runs ``touch SENTINEL``."""

    def __init__(self, sentinel):
        self.sentinel = str(sentinel)

    def __reduce__(self):
        return os.system, (f"touch {self.sentinel}",)


def _torch_pickle(obj) -> bytes:
    buffer = io.BytesIO()
    torch.save(obj, buffer)
    return buffer.getvalue()


def _legacy_checkpoint(obj) -> bytes:
    payload = _torch_pickle(obj)
    return LEGACY_CHECKPOINT_MAGIC + hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload


@pytest.fixture(scope="module")
def crafted(tmp_path_factory):
    """One crafted file (or folder) of each kind, all with the same sentinel."""
    d = tmp_path_factory.mktemp("crafted")
    sentinel = d / "PWNED"
    evil = {"format": "planargait-policy-1", "algo": "reinforce", "obs_dim": 22, "act_dim": 6,
            "config": {}, "policy": Payload(sentinel)}
    (d / "evil.pt").write_bytes(_torch_pickle(evil))
    (d / "evil.safetensors").write_bytes(_torch_pickle(evil))  # a pickle under the new name
    (d / "bare.pkl").write_bytes(__import__("pickle").dumps(Payload(sentinel)))
    real = train(TrainConfig(episodes=1), out=d / "real", quiet=True).run
    run = d / "run"  # a run folder whose checkpoint is a crafted pre-0.2 checkpoint
    (run / "checkpoints").mkdir(parents=True)
    shutil.copyfile(real.config_path, run / "config.toml")
    shutil.copyfile(real.metrics_path, run / "metrics.csv")
    (run / "checkpoints" / "ckpt_000000000100.pt").write_bytes(
        _legacy_checkpoint({"algo": "reinforce", "counters": Payload(sentinel)}))
    walker = d / "walker"  # laid out like a shipped walker
    shutil.copytree(real.path, walker, ignore=shutil.ignore_patterns("checkpoints", "tb", "policy.safetensors"))
    (walker / "policy.pt").write_bytes(_torch_pickle(evil))
    np.savez(d / "trajectory.npz", t=np.array([Payload(sentinel)], dtype=object), elevation=np.zeros((1, 2, 3)))
    return d, sentinel


CASES = [
    ("policy file", ["evaluate", "{d}/evil.pt"], "pickle format of planargait < 0.2"),
    ("policy file, new name", ["evaluate", "{d}/evil.safetensors"], "planargait convert"),
    ("bare pickle", ["evaluate", "{d}/bare.pkl"], "planargait convert"),
    ("checkpoint", ["evaluate", "{d}/run/checkpoints/ckpt_000000000100.pt"], "checkpoint in the pickle format"),
    ("run folder, evaluate", ["evaluate", "{d}/run"], "planargait convert {d}/run NEW --trust-pickle"),
    ("run folder, resume", ["train", "--resume", "{d}/run", "--episodes", "5"], "--trust-pickle"),
    ("warm start", ["train", "--algo", "ppo", "--init-from", "{d}/evil.pt", "--out", "{d}/never"], "--trust-pickle"),
    ("shipped-walker folder", ["evaluate", "{d}/walker"], "planargait convert {d}/walker NEW"),
    ("report of a run", ["report", "{d}/run", "--out", "{d}/never"], "planargait evaluate"),
    (".npz with object arrays", ["analyze", "{d}/trajectory.npz", "--out", "{d}/never"], "holds object arrays"),
    ("convert without trust", ["convert", "{d}/evil.pt", "{d}/never.safetensors"], "--trust-pickle"),
]


def _cli(args, capsys) -> tuple[int, list[str]]:
    """The command in this process (a payload would run here just the same), its exit code and stderr lines."""
    from planargait.cli import main

    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:
        main([str(a) for a in args])
    return exit_info.value.code, capsys.readouterr().err.strip().splitlines()


@pytest.mark.parametrize("args, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_crafted_payloads_never_run(crafted, capsys, monkeypatch, args, message):
    d, sentinel = crafted
    monkeypatch.chdir(d)
    code, lines = _cli([a.format(d=d) for a in args], capsys)
    assert code == 2 and len(lines) == 1 and message.format(d=d) in lines[0] and "Traceback" not in lines[0], lines
    assert not sentinel.exists(), "the payload ran"
    assert not (d / "never").exists() and not (d / "never.safetensors").exists()


def test_a_resumed_sweep_never_reads_tunes_pickles(crafted, tmp_path, capsys):
    """A sweep folder with crafted Tune state (pickles) and finished trials: the resume reads its JSON only."""
    pytest.importorskip("ray")
    d, sentinel = crafted
    sweep_file = tmp_path / "s.toml"
    sweep_file.write_text('[base]\nalgo = "reinforce"\nepisodes = 1\n[grid]\nseed = [0]\n[evaluate]\nepisodes = 1\n')
    out = tmp_path / "sweep"
    trial = out / "trials" / "seed=0"
    trial.mkdir(parents=True)
    (trial / "trial_result.json").write_text(json.dumps({"status": "ok", "return_mean": 1.0}))
    (out / "sweep.json").write_text(json.dumps({"trials": [{"id": "seed=0"}]}))
    (out / "tune").mkdir()
    for name in ("tuner.pkl", "trainable.pkl", "experiment_state-2026.json"):
        (out / "tune" / name).write_bytes(_torch_pickle(Payload(sentinel)))
    code, lines = _cli(["sweep", sweep_file, "--out", out, "--resume"], capsys)
    assert code == 0 and not sentinel.exists(), lines
    assert "seed=0,ok" in (out / "results.csv").read_text()
    (trial / "trial_result.json").unlink()  # now the trial must run, from a crafted pre-0.2 checkpoint
    shutil.copytree(d / "run", trial, dirs_exist_ok=True)
    code, lines = _cli(["sweep", sweep_file, "--out", out, "--resume"], capsys)
    assert code == 2 and len(lines) == 1 and "--trust-pickle" in lines[0], lines
    assert not sentinel.exists() and (trial / "checkpoints" / "ckpt_000000000100.pt").is_file()


def test_the_payloads_are_live_convert_with_trust_runs_them(crafted, tmp_path):
    d, sentinel = crafted
    result = subprocess.run([sys.executable, "-m", "planargait.cli", "convert", str(d / "evil.pt"),
                             str(tmp_path / "out.safetensors"), "--trust-pickle"], capture_output=True, text=True,
                            timeout=120)
    try:
        assert sentinel.exists(), "the crafted payload is not live, so the tests above prove nothing"
        assert result.returncode == 2 and "not a policy of planargait < 0.2" in result.stderr  # what it held is none
    finally:
        sentinel.unlink(missing_ok=True)
