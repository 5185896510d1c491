"""Evaluation: determinism, outputs, bad input, figures of an evaluation."""

import json
import subprocess
import sys

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.evaluate import aggregate
from planargait.pipelines import evaluate
from planargait.learn import TrainConfig, train


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("runs") / "run"
    train(TrainConfig(episodes=2), out=folder)
    return folder


def test_evaluation_outputs_and_determinism(tiny_run, tmp_path):
    first = evaluate(tiny_run, out=tmp_path / "a", episodes=2, seed=3, figures=False)
    second = evaluate(tiny_run, out=tmp_path / "b", episodes=2, seed=3, figures=False)
    for name in ("episode_000/trajectory.npz", "episode_001/gait.json", "gait.json", "episodes.csv", "evaluation.json"):
        assert (tmp_path / "a" / name).is_file()
    for a, b in zip(first.episodes, second.episodes):
        ta = np.load(tmp_path / "a" / f"episode_{a.index:03d}" / "trajectory.npz")
        tb = np.load(tmp_path / "b" / f"episode_{b.index:03d}" / "trajectory.npz")
        np.testing.assert_array_equal(ta["elevation"], tb["elevation"])
        assert a.seed == b.seed and a.steps == b.steps
    summary = json.loads((tmp_path / "a" / "gait.json").read_text())
    assert summary["episodes"] == 2 and summary["seeds"] == [3, 4] and "spread" in summary
    assert set(summary["legs"]) == {"left", "right"}


def test_evaluation_writes_every_figure_and_a_video(tiny_run, tmp_path):
    evaluate(tiny_run, out=tmp_path / "e", episodes=1, video=True)
    names = {p.name for p in (tmp_path / "e" / "figures").iterdir()}
    for stem in ("motion", "elevation_loop", "elevation_cycle", "joint_angles", "contact_pattern", "learning_curves"):
        assert {f"{stem}.png", f"{stem}.svg"} <= names, stem
    assert (tmp_path / "e" / "video.gif").stat().st_size > 1000


def test_a_run_still_training_is_evaluated_from_its_checkpoint(tiny_run, tmp_path):
    (tiny_run / "policy.safetensors").rename(tmp_path / "policy.safetensors")
    try:
        result = evaluate(tiny_run, out=tmp_path / "e", episodes=1, figures=False)
        assert "checkpoints" in result.policy.source
    finally:
        (tmp_path / "policy.safetensors").rename(tiny_run / "policy.safetensors")


def test_bad_input(tiny_run, tmp_path):
    with pytest.raises(InputError, match="no such policy"):
        evaluate(tmp_path / "nothing", out=tmp_path / "e")
    with pytest.raises(InputError, match="--episodes must be >= 1"):
        evaluate(tiny_run, out=tmp_path / "e", episodes=0)
    with pytest.raises(InputError, match="unknown reward preset"):
        evaluate(tiny_run, out=tmp_path / "e", preset="walk")
    assert not (tmp_path / "e").exists()


def test_an_evaluation_in_a_changed_world_uses_and_records_the_change(tiny_run, tmp_path):
    plain = evaluate(tiny_run, out=tmp_path / "plain", episodes=1, seed=3, figures=False)
    icy = evaluate(tiny_run, out=tmp_path / "icy", episodes=1, seed=3, figures=False,
                   overrides=["env.ground_friction=0.05", "reward_weights.alive=0.5"])
    assert icy.config.env.ground_friction == 0.05 and icy.config.reward_weights["alive"] == 0.5
    assert plain.config.env.ground_friction != 0.05
    assert json.loads((tmp_path / "icy" / "gait.json").read_text())["overrides"] == [
        "env.ground_friction=0.05", "reward_weights.alive=0.5"]
    assert "overrides" not in json.loads((tmp_path / "plain" / "gait.json").read_text())
    assert icy.episodes[0].episode_return != plain.episodes[0].episode_return
    with pytest.raises(InputError, match="changes only env"):
        evaluate(tiny_run, out=tmp_path / "bad", episodes=1, overrides=["seed=3"])
    with pytest.raises(InputError, match="ground_friction"):
        evaluate(tiny_run, out=tmp_path / "bad", episodes=1, overrides=["env.ground_friction=fast"])
    assert not (tmp_path / "bad").exists()


def test_aggregate_means_spreads_and_falls():
    a = {"steps": 100, "fell": True, "speed_mps": 1.0, "legs": {"left": {"pv": [80, 19, 1], "cycle_basis": "heel_strike"},
                                                              "right": {"pv": [70, 28, 2], "cycle_basis": "heel_strike"}},
         "notes": ["x", "y"]}
    b = {"steps": 300, "fell": False, "speed_mps": None, "legs": {"left": {"pv": [90, 9, 1], "cycle_basis": "heel_strike"},
                                                               "right": {"pv": [70, 28, 2], "cycle_basis": "touchdown"}},
         "notes": ["x"]}
    out = aggregate([a, b], source="s")
    assert out["steps"] == 200 and out["spread"]["steps"] == 100
    assert out["speed_mps"] == 1.0 and out["falls"] == 1 and out["fell"] is True
    assert out["legs"]["left"]["pv"] == [85, 14, 1] and out["legs"]["right"]["cycle_basis"] == "mixed"
    assert out["notes"] == ["x", "in 1 of 2 episodes: y"]


def test_cli_evaluate_and_report(tiny_run, tmp_path):
    run = lambda *a: subprocess.run([sys.executable, "-m", "planargait.cli", *a], capture_output=True, text=True,  # noqa: E731
                                    timeout=300)
    result = run("evaluate", str(tiny_run), "--episodes", "1", "--out", str(tmp_path / "e"))
    assert result.returncode == 0, result.stderr
    assert "heel-strike ratio" in result.stdout
    bad = run("evaluate", str(tmp_path / "missing"))
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_policy_of_another_observation_size_is_refused(tiny_run):
    from types import SimpleNamespace

    from planargait.evaluate.rollout import check_observation_size

    policy = SimpleNamespace(source="p.pt", obs_dim=17)
    with pytest.raises(InputError, match="expects observations of size 17"):
        check_observation_size(policy, TrainConfig())


def test_an_evaluation_writes_the_files_the_layout_names(tiny_run, tmp_path):
    from planargait.layout import EvaluationLayout

    out = tmp_path / "ev"
    evaluate(tiny_run, out=out, episodes=2, seed=0, figures=False)
    layout = EvaluationLayout(out)
    assert layout.is_evaluation() and layout.episodes_csv.is_file() and layout.meta.is_file()
    assert all(layout.trajectory(i).is_file() and layout.episode_gait(i).is_file() for i in range(2))
    assert sorted(p.name for p in out.iterdir()) == ["episode_000", "episode_001", "episodes.csv",
                                                           "evaluation.json", "gait.json"]
