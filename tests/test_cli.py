"""End-to-end tests of the planargait command: in a subprocess as a user runs it, and its error paths
in-process (the same ``main``, without a Python start-up per case)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from planargait.gait.synthetic import synthetic_trajectory
from planargait.gait.trajectory import save_trajectory

OUTPUTS = {"gait.json", "cycles.csv", "elevation_loop.png", "elevation_loop.svg", "elevation_cycle.png", "elevation_cycle.svg",
           "kinematics.png", "kinematics.svg"}


def run(*args, cwd=None):
    # A pipe of 80 columns, as on CI, whatever terminal the tests are started from.
    env = {**os.environ, "COLUMNS": "80"}
    return subprocess.run(
        [sys.executable, "-m", "planargait.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=120, env=env
    )


def run_in_process(*args, capsys, monkeypatch):
    """``main(args)`` as ``run`` gives it: the exit code and what it printed (stdout, stderr)."""
    from planargait.cli import main

    monkeypatch.setenv("COLUMNS", "80")
    capsys.readouterr()
    with pytest.raises(SystemExit) as stopped:
        main(list(args))
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(args, stopped.value.code, out, err)


def test_analyze_bundled_trial(tmp_path):
    result = run("analyze", "human:walk1", "--out", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    assert {p.name for p in (tmp_path / "out").iterdir()} == OUTPUTS
    data = json.loads((tmp_path / "out" / "gait.json").read_text())
    assert data["legs"]["left"]["cycles"] == 1 and 0.85 < data["legs"]["left"]["pv"][2] < 1.3
    assert "Table 1 hard" in result.stdout and "77.4" in result.stdout
    assert "CC BY 4.0" in " ".join(data["notes"])
    rows = (tmp_path / "out" / "cycles.csv").read_text().splitlines()
    assert rows[0].startswith("leg,cycle,basis") and len(rows) == 3


def test_analyze_a_c3d_file(tmp_path):
    """The bundled walk1 written as C3D (Z up, as lab systems write it) analyses like the TRC."""
    from c3d_files import walk1_as_c3d

    walk1_as_c3d(tmp_path / "walk1.c3d")
    result = run("analyze", str(tmp_path / "walk1.c3d"), "--out", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    assert {p.name for p in (tmp_path / "out").iterdir()} == OUTPUTS
    data = json.loads((tmp_path / "out" / "gait.json").read_text())
    assert 0.85 < data["legs"]["left"]["pv"][2] < 1.3 and data["legs"]["left"]["waveform_r"]["thigh"] > 0.99
    assert "Kinematics against human" in result.stdout


def test_analyze_synthetic_trajectory(tmp_path):
    path = save_trajectory(tmp_path / "trajectory.npz", synthetic_trajectory(steps=600))
    result = run("analyze", str(path), "--out", str(tmp_path / "out"), "--no-figures")
    assert result.returncode == 0, result.stderr
    data = json.loads((tmp_path / "out" / "gait.json").read_text())
    assert data["legs"]["right"]["heel_strike_ratio"] == 1.0
    assert data["cost_of_transport"] > 0


def test_default_out_folder_is_named_after_the_file(tmp_path):
    result = run("analyze", "human:walk2", "--whole", "--no-figures", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "walk2_gait" / "gait.json").exists()


def _bad_inputs(tmp_path):
    still = synthetic_trajectory(steps=300)
    still["elevation"][:] = [0.0, 0.0, 90.0]
    still["contact"][:] = True
    short = {k: (v[:2] if getattr(v, "ndim", 0) and v.shape[0] == 300 else v) for k, v in synthetic_trajectory(steps=300).items()}
    nan = synthetic_trajectory(steps=300)
    nan["elevation"][:] = np.nan
    trc_no_markers = tmp_path / "nomarkers.trc"
    trc_no_markers.write_text("PathFileType\t4\nDataRate\tUnits\n100\tmm\nFrame#\tTime\tA\n\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n")
    (tmp_path / "garbage.npz").write_bytes(b"not a zip file at all")
    (tmp_path / "notes.txt").write_text("hello")
    (tmp_path / "text.c3d").write_text("hello")
    cases = {
        "not a c3d": (str(tmp_path / "text.c3d"), "not a readable C3D file"),
        "missing file": (str(tmp_path / "missing.trc"), "no such file"),
        "unknown extension": (str(tmp_path / "notes.txt"), "unknown file type"),
        "trc without the markers": (str(trc_no_markers), "not in the file"),
        "not an npz": (str(tmp_path / "garbage.npz"), "not a readable .npz"),
        "standing still": (str(save_trajectory(tmp_path / "still.npz", still)), "no complete gait cycle"),
        "too few samples": (str(save_trajectory(tmp_path / "short.npz", short)), "no complete gait cycle"),
        "all NaN": (str(save_trajectory(tmp_path / "nan.npz", nan)), "no usable angles"),
        "unknown bundled trial": ("human:walk9", "unknown human trial"),
    }
    return cases


@pytest.mark.parametrize(
    "case",
    ["missing file", "unknown extension", "not a c3d", "trc without the markers", "not an npz", "standing still",
     "too few samples", "all NaN", "unknown bundled trial"],
)
def test_bad_input_one_line_exit_2_no_output(tmp_path, case, capsys, monkeypatch):
    path, message = _bad_inputs(tmp_path)[case]
    out = tmp_path / "out"
    if case == "missing file":  # one case as a user meets it, the others in-process
        result = run("analyze", path, "--out", str(out))
    else:
        result = run_in_process("analyze", path, "--out", str(out), capsys=capsys, monkeypatch=monkeypatch)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in result.stderr
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_fewer_samples_than_a_plane_needs(tmp_path, capsys, monkeypatch):
    path, _ = _bad_inputs(tmp_path)["too few samples"]
    result = run_in_process("analyze", path, "--whole", "--out", str(tmp_path / "out"), capsys=capsys,
                            monkeypatch=monkeypatch)
    assert result.returncode == 2 and "at least 3 samples" in result.stderr
    assert not (tmp_path / "out").exists()


def test_standing_still_whole_record_is_zero_variance(tmp_path, capsys, monkeypatch):
    path, _ = _bad_inputs(tmp_path)["standing still"]
    result = run_in_process("analyze", path, "--whole", "--out", str(tmp_path / "out"), capsys=capsys,
                            monkeypatch=monkeypatch)
    assert result.returncode == 2 and "zero variance" in result.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["analyze"], "Missing argument"),
        (["analyze", "human:walk1", "--bogus"], "No such option"),
        (["analyze", "human:walk1", "--marker", "left.toe"], "KEY=NAME"),
        (["analyze", "human:walk1", "--debounce", "0"], "--debounce"),
        (["analyze", "human:walk1", "--cycles", "stride"], "unknown cycle basis"),
        (["frobnicate"], "No such command"),
        (["train", "--recipe", "recipes/kinematics_58.toml", "--config", "configs/ppo_fast.toml"],
         "--recipe cannot be combined with --config"),
        (["train", "--recipe", "recipes/missing.toml"], "no such recipe file"),
    ],
)
def test_usage_errors_are_one_line(args, message, capsys, monkeypatch):
    result = run(*args) if args == ["frobnicate"] else run_in_process(*args, capsys=capsys, monkeypatch=monkeypatch)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and message in result.stderr


def test_help_shows_the_sweep_file_table_names():
    # Rich reads a bare [smoke] as markup and drops it from the help.
    text = " ".join(run("sweep", "--help").stdout.replace("│", " ").split())
    assert "[smoke] scale" in text and "sweep files with [records]" in text


def test_demo(tmp_path):
    from planargait.pipelines import demo_walkers

    result = run("demo", "--out", str(tmp_path / "demo"), "--no-video")
    assert result.returncode == 0, result.stderr
    walkers = demo_walkers()
    if walkers:
        for name in walkers:
            assert (tmp_path / "demo" / name / "gait.json").is_file()
            assert (tmp_path / "demo" / name / "figures" / "motion.png").is_file()
        assert (tmp_path / "demo" / "report" / "report.html").is_file()
        assert "paper Table 5" in result.stdout and "heel-strike ratio, left" in result.stdout
        assert "argv[0]" not in result.stdout  # PyBullet's connect message is silenced
    else:
        for trial in ("walk1", "walk2"):
            assert {p.name for p in (tmp_path / "demo" / trial).iterdir()} == OUTPUTS
    assert {p.name for p in (tmp_path / "demo" / "human-walk1").iterdir()} == OUTPUTS


def test_the_command_starts_without_torch_or_scipy_signal():
    """Every command reads its input first; torch (about 3 s to import) comes only with training or a policy."""
    probe = ("import sys, planargait.cli, planargait.learn.config, planargait.pipelines.analysis; "
             "print(sorted(m for m in ('torch', 'scipy.signal', 'pybullet') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
