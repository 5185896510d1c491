"""The run and evaluation folder layout: one module names every file."""

from planargait.layout import EvaluationLayout, RunLayout, checkpoint_step


def test_run_paths_and_named_evaluations(tmp_path):
    run = RunLayout(tmp_path / "run")
    assert run.config == tmp_path / "run" / "config.toml" and run.policy.name == "policy.safetensors"
    assert run.evaluation.path == tmp_path / "run" / "evaluation"
    assert run.named_evaluation(1000, 20).path.name == "evaluation-1000-20"
    assert run.named_evaluation(1000, 20, "mujoco").path.name == "evaluation-mujoco-1000-20"
    checkpoint = run.checkpoint(4096, ".safetensors")
    assert checkpoint.name == "ckpt_000000004096.safetensors" and checkpoint_step(checkpoint) == 4096
    evaluation = EvaluationLayout(tmp_path / "ev")
    assert evaluation.trajectory(3) == tmp_path / "ev" / "episode_003" / "trajectory.npz"
    assert evaluation.episode_gait(3).parent == evaluation.episode(3)


def test_the_run_of_a_policy_source(tmp_path):
    run = RunLayout(tmp_path / "run")
    run.checkpoints.mkdir(parents=True)
    assert RunLayout.of_source(run.path) is None  # no config yet: not a run
    run.config.write_text('algo = "reinforce"\n')
    checkpoint = run.checkpoint(10, ".safetensors")
    for source in (run.path, checkpoint, run.policy):
        assert RunLayout.of_source(source) == run
    assert RunLayout.of_source(tmp_path / "elsewhere" / "policy.safetensors") is None
    assert run.algo() == "reinforce"
    run.config.write_text("algo = [not toml")
    assert run.algo() is None
