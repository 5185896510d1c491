"""Every row of docs/robustness.md: a CLI command, a kind of bad input, its one-line error and exit code 2.

The commands run in-process through ``planargait.cli.main`` (the console script's
entry point), so the table's ~40 cases stay fast.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from planargait.cli import main
from planargait.gait.synthetic import synthetic_trajectory
from planargait.gait.trajectory import save_trajectory
from planargait.learn import TrainConfig, train

DOC = Path(__file__).resolve().parents[2] / "docs" / "robustness.md"

# (command, kind of bad input, arguments, part of the expected message)
CASES = [
    ("analyze", "missing", ["analyze", "{d}/missing.trc"], "no such file"),
    ("analyze", "empty", ["analyze", "{d}/empty.trc"], "not a TRC file"),
    ("analyze", "wrong format", ["analyze", "{d}/notes.txt"], "unknown file type"),
    ("analyze", "wrong format", ["analyze", "{d}/garbage.npz"], "not a readable .npz"),
    ("analyze", "wrong type", ["analyze", "human:walk1", "--debounce", "abc"], "Invalid value"),
    ("analyze", "out of range", ["analyze", "human:walk1", "--debounce", "0"], "--debounce must be >= 1"),
    ("analyze", "unknown name", ["analyze", "human:walk1", "--marker", "left.foot=X"], "unknown marker key"),
    ("analyze", "unknown name", ["analyze", "human:walk9"], "unknown human trial"),
    ("analyze", "NaN", ["analyze", "{d}/nan.npz"], "no usable angles"),
    ("analyze", "degenerate data", ["analyze", "{d}/still.npz"], "no complete gait cycle"),
    ("analyze", "degenerate data", ["analyze", "{d}/still.npz", "--whole"], "zero variance"),
    ("train", "missing", ["train", "--config", "{d}/missing.toml"], "no such config file"),
    ("train", "missing", ["train", "--resume", "{d}/nowhere"], "not a run folder"),
    ("train", "empty", ["train", "--set", ""], "is not KEY=VALUE"),
    ("train", "wrong format", ["train", "--config", "{d}/bad.toml"], "not valid TOML"),
    ("train", "wrong format", ["train", "--config", "{d}/loop.toml"], "makes a loop of config files"),
    ("train", "wrong type", ["train", "--set", "episodes=lots"], "must be a int"),
    ("train", "wrong type", ["train", "--episodes", "lots"], "Invalid value"),
    ("train", "out of range", ["train", "--episodes", "0"], "episodes must be >= 1"),
    ("train", "unknown name", ["train", "--preset", "walk"], "unknown reward preset"),
    ("train", "unknown name", ["train", "--algo", "dqn"], "unknown algorithm"),
    ("train", "unknown name", ["train", "--set", "reinforce.gama=1"], "unknown config key"),
    ("train", "unknown name", ["train", "--set", "env.bogus=1"], "unknown walker setting in --set: 'env.bogus'"),
    ("train", "NaN", ["train", "--set", "reinforce.gamma=nan"], "finite"),
    ("train", "missing", ["train", "--recipe", "{d}/missing.toml"], "no such recipe file"),
    ("train", "wrong format", ["train", "--recipe", "{d}/bad.toml"], "not valid TOML"),
    ("train", "unknown name", ["train", "--recipe", "{d}/unknown_recipe.toml"], "unknown recipe table"),
    ("train", "out of range", ["train", "--recipe", "{d}/held_out_recipe.toml"], "reaches the held-out seeds"),
    ("train", "mismatched policy and preset", ["train", "--resume", "{d}/run", "--algo", "ppo"], "algo is 'reinforce' in the run"),
    ("evaluate", "missing", ["evaluate", "{d}/missing"], "no such policy file or run folder"),
    ("evaluate", "empty", ["evaluate", "{d}/empty_dir"], "neither a policy.safetensors nor a valid checkpoint"),
    ("evaluate", "wrong format", ["evaluate", "{d}/junk.safetensors"], "not a planargait policy or checkpoint (not a safetensors file)"),
    ("evaluate", "out of range", ["evaluate", "{d}/run", "--episodes", "0"], "--episodes must be >= 1"),
    ("evaluate", "unknown name", ["evaluate", "{d}/run", "--preset", "walk"], "unknown reward preset"),
    ("evaluate", "unknown name", ["evaluate", "{d}/run", "--backend", "ode"], "unknown physics backend 'ode'"),
    ("report", "missing", ["report", "{d}/missing"], "not a folder"),
    ("report", "empty", ["report", "{d}/empty_dir"], "no gait.json"),
    ("report", "wrong format", ["report", "{d}/bad_gait"], "not valid JSON"),
    ("report", "degenerate data", ["report", "{d}/run"], "has no evaluation yet"),
    ("sweep", "missing", ["sweep", "{d}/missing.toml"], "no such sweep file"),
    ("sweep", "wrong format", ["sweep", "{d}/bad.toml"], "not valid TOML"),
    ("sweep", "empty", ["sweep", "{d}/empty_grid.toml"], "grid.seed is empty"),
    ("sweep", "unknown name", ["sweep", "{d}/unknown_table.toml"], "unknown sweep table"),
    ("sweep", "wrong type", ["sweep", "{d}/wrong_type.toml"], "seed must be a int"),
    ("sweep", "out of range", ["sweep", "{d}/ok_sweep.toml", "--cpus", "0"], "--cpus must be >= 1"),
    ("sweep", "unreachable cluster", ["sweep", "{d}/ok_sweep.toml", "--address", "ray://127.0.0.1:9",
                                       "--out", "{d}/sweep_out"], "cannot reach the Ray cluster"),
    ("convert", "missing", ["convert", "{d}/missing.pt", "{d}/new", "--trust-pickle"], "no such file or folder"),
    ("convert", "untrusted", ["convert", "{d}/run", "{d}/new"], "runs any code it holds; add --trust-pickle"),
    ("convert", "existing output", ["convert", "{d}/run", "{d}/run", "--trust-pickle"], "already exists"),
    ("convert", "empty", ["convert", "{d}/empty_dir", "{d}/new", "--trust-pickle"], "nothing to convert"),
    ("convert", "wrong format", ["convert", "{d}/junk.safetensors", "{d}/new", "--trust-pickle"],
     "not a policy or checkpoint of planargait < 0.2"),
    ("demo", "unwritable output", ["demo", "--out", "/proc/planargait-demo"], "cannot write or read"),
]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "empty.trc").write_text("")
    (d / "notes.txt").write_text("hello")
    (d / "garbage.npz").write_bytes(b"not a zip")
    nan = synthetic_trajectory(steps=200)
    nan["elevation"][:] = np.nan
    save_trajectory(d / "nan.npz", nan)
    still = synthetic_trajectory(steps=200)
    still["elevation"][:] = [0.0, 0.0, 90.0]
    still["contact"][:] = True
    save_trajectory(d / "still.npz", still)
    (d / "bad.toml").write_text("episodes = = 3\n")
    (d / "loop.toml").write_text('extends = "loop.toml"\n')
    (d / "empty_grid.toml").write_text("[grid]\nseed = []\n")
    (d / "unknown_table.toml").write_text("[grids]\nseed = [0]\n")
    (d / "wrong_type.toml").write_text('[grid]\nseed = ["zero"]\n')
    (d / "ok_sweep.toml").write_text('[base]\nalgo = "reinforce"\nepisodes = 1\n[grid]\nseed = [0]\n')
    (d / "unknown_recipe.toml").write_text('[stages]\nname = "a"\n')
    (d / "ok_config.toml").write_text('algo = "reinforce"\nepisodes = 1\n')
    (d / "held_out_recipe.toml").write_text('[[stage]]\nname = "a"\nconfig = "ok_config.toml"\n'
                                            '[choose]\nseed = 1000\nepisodes = 20\n')
    (d / "empty_dir").mkdir()
    (d / "junk.safetensors").write_bytes(b"junk")
    (d / "bad_gait").mkdir()
    (d / "bad_gait" / "gait.json").write_text("{not json")
    train(TrainConfig(episodes=1), out=d / "run")
    return d


@pytest.mark.parametrize("command, kind, args, message", CASES, ids=[f"{c[0]}-{c[1]}-{i}" for i, c in enumerate(CASES)])
def test_bad_input_gives_one_line_and_exit_2(inputs, capsys, monkeypatch, command, kind, args, message):
    monkeypatch.chdir(inputs)
    before = sorted(p.relative_to(inputs) for p in inputs.rglob("*"))
    with pytest.raises(SystemExit) as exit_info:
        main([arg.format(d=inputs) for arg in args])
    err = capsys.readouterr().err.strip()
    assert exit_info.value.code == 2
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err, err
    assert sorted(p.relative_to(inputs) for p in inputs.rglob("*")) == before  # nothing written


def test_the_robustness_table_lists_every_case():
    text = DOC.read_text()
    rows = re.findall(r"^\| `([a-z]+)` \| ([^|]+) \|", text, flags=re.M)
    documented = {(command, kind.strip()) for command, kind in rows}
    assert {(c[0], c[1]) for c in CASES} <= documented
