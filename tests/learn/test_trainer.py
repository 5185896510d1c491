"""Smoke runs of every learner on tiny budgets, resume, load_policy and the train command."""

import csv
import json
import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from planargait.errors import InputError
from planargait.learn import TrainConfig, load_policy, train
from planargait.learn.config import apply_overrides
from planargait.learn.runs import RunDir, read_checkpoint

TINY_SB3 = ["ppo.n_steps=64", "ppo.batch_size=64", "ppo.n_epochs=2", "ppo.net_arch=[32, 32]",
            "sac.learning_starts=64", "sac.train_freq=16", "sac.gradient_steps=4", "sac.batch_size=32",
            "sac.buffer_size=1000", "sac.net_arch=[32, 32]"]


def _rows(run):
    with open(run.metrics_path) as handle:
        return list(csv.DictReader(handle))


def _run_files_written(run):
    assert run.config_path.is_file() and run.policy_path.is_file()
    assert run.checkpoints() and list(run.tb_path.glob("events.out.tfevents.*"))
    rows = _rows(run)
    assert rows and all(np.isfinite(float(r["policy_loss"])) for r in rows if r["policy_loss"])
    return rows


def test_reinforce_smoke_changes_parameters(tmp_path):
    config = TrainConfig(episodes=4, envs=2)
    result = train(config, out=tmp_path / "run")
    rows = _run_files_written(result.run)
    assert [int(r["episodes"]) for r in rows] == [2, 4]
    assert {"reward_alive", "reward_planar", "wall_time_s"} <= set(rows[0])
    state = read_checkpoint(result.run.checkpoints()[-1])
    initial = TrainConfig()
    from planargait.learn.reinforce import Reinforce

    fresh = Reinforce(22, 6, initial.reinforce, initial.seed).policy.state_dict()
    assert any(not torch.equal(fresh[k], state["learner"]["policy"][k]) for k in fresh)
    policy = load_policy(result.run.path)
    assert policy.algo == "reinforce" and policy.act(np.zeros(22)).shape == (6,)
    assert policy.act(np.zeros((3, 22))).shape == (3, 6)


def test_reinforce_resume_equals_an_uninterrupted_run(tmp_path):
    straight = train(TrainConfig(episodes=6, envs=2), out=tmp_path / "straight")
    first = train(TrainConfig(episodes=2, envs=2), out=tmp_path / "resumed")
    assert first.finished
    second = train(TrainConfig(episodes=6, envs=2), resume=tmp_path / "resumed")
    assert second.counters == straight.counters
    a = read_checkpoint(straight.run.checkpoints()[-1])["learner"]["policy"]
    b = read_checkpoint(second.run.checkpoints()[-1])["learner"]["policy"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    drop = ("wall_time_s",)
    strip = lambda rows: [{k: v for k, v in r.items() if k not in drop} for r in rows]  # noqa: E731
    assert strip(_rows(straight.run)) == strip(_rows(second.run))


def test_reinforce_stops_at_its_env_step_cap(tmp_path):
    config = apply_overrides(TrainConfig(episodes=1000, envs=2), ["reinforce.max_env_steps=100"])
    result = train(config, out=tmp_path / "run")
    assert result.finished and 100 <= result.counters["env_steps"] < 100 + 2 * 1000
    assert result.counters["episodes"] < 1000
    rows = _rows(result.run)
    assert len(rows) >= 2 and int(rows[-2]["env_steps"]) < 100 <= int(rows[-1]["env_steps"])  # the update that crossed it was the last
    with pytest.raises(InputError, match="max_env_steps"):
        apply_overrides(TrainConfig(), ["reinforce.max_env_steps=0"]).validate()


def test_ramp_terms_scale_the_named_terms_in_every_env(tmp_path):
    ramped = apply_overrides(TrainConfig(algo="ppo", steps=256, envs=3, vec_env="shared", vec_workers=1,
                                         log_every_steps=64), [*TINY_SB3, 'ramp_terms=["alive"]', "ramp_steps=1000000000"])
    rows = _rows(train(ramped, out=tmp_path / "ramped").run)
    plain = _rows(train(apply_overrides(ramped, ["ramp_terms=[]", "ramp_steps=0"]), out=tmp_path / "plain").run)
    alive = [float(r["reward_alive"]) for r in rows if r["reward_alive"] not in ("", "nan")]
    assert alive and max(abs(a) for a in alive) < 1e-3  # 0 at the start, 256 steps into a ramp of 1e9
    assert min(float(r["reward_alive"]) for r in plain if r["reward_alive"] not in ("", "nan")) > 5.0
    with pytest.raises(InputError, match="ramp_terms"):
        apply_overrides(TrainConfig(algo="ppo"), ['ramp_terms=["alive"]']).validate()
    with pytest.raises(InputError, match="reward term in ramp_terms"):
        apply_overrides(TrainConfig(algo="ppo", ramp_steps=10), ['ramp_terms=["nope"]']).validate()


@pytest.fixture
def walker_calls(monkeypatch):
    """``walker_calls("set_x")``: the list of every value that training passes to WalkerEnv.set_x in any env,
    in order (the method still runs)."""
    from planargait.sim.walker import WalkerEnv

    def spy(name):
        seen, original = [], getattr(WalkerEnv, name)
        monkeypatch.setattr(WalkerEnv, name, lambda env, value: (seen.append(value), original(env, value)))
        return seen

    return spy


@pytest.fixture
def flicker_calls(walker_calls):
    """Every support_flicker_steps that training sets in any env, in order."""
    return walker_calls("set_support_flicker_steps")


def test_ramp_support_flicker_rises_from_1_to_its_value_in_every_env(tmp_path, flicker_calls):
    seen = flicker_calls
    config = apply_overrides(TrainConfig(algo="ppo", steps=256, envs=2, log_every_steps=64),
                             [*TINY_SB3, "ramp_support_flicker=true", "ramp_steps=128", "env.support_flicker_steps=5"])
    train(config, out=tmp_path / "ramped")
    # At each rollout start, in both envs: 1 + round(4 x progress), progress = steps so far / 128; the
    # second rollout starts at 128 steps (2 envs x 64), the end of the ramp.
    assert seen[:2] == [1, 1] and seen[-2:] == [5, 5] and seen == sorted(seen) and set(seen) == {1, 5}
    with pytest.raises(InputError, match="ramp_support_flicker needs"):
        apply_overrides(TrainConfig(algo="ppo"), ["ramp_support_flicker=true"]).validate()


def test_ramp_target_speed_rises_from_its_start_to_the_target_in_every_env(tmp_path, walker_calls):
    seen = walker_calls("set_target_speed_mps")
    config = apply_overrides(TrainConfig(algo="ppo", steps=256, envs=2, log_every_steps=64),
                             [*TINY_SB3, "ramp_target_speed_from_mps=0.6", "ramp_steps=128", "env.target_speed_mps=1.2"])
    train(config, out=tmp_path / "ramped")
    # At the training's start and each rollout's, in both envs: 0.6 + 0.6 x min(1, steps so far / 128); the
    # second rollout starts at 128 steps (2 envs x 64), the end of the ramp.
    assert seen == pytest.approx([0.6] * 4 + [1.2] * 2)
    for bad in (["ramp_target_speed_from_mps=0.6", "ramp_steps=256"],  # no env.target_speed_mps
                ["ramp_target_speed_from_mps=0.6", "env.target_speed_mps=1.2"],  # no ramp_steps
                ["ramp_target_speed_from_mps=-1", "ramp_steps=256", "env.target_speed_mps=1.2"]):
        with pytest.raises(InputError, match="ramp_target_speed_from_mps must be"):
            apply_overrides(TrainConfig(algo="ppo"), bad).validate()
    with pytest.raises(InputError, match="ramp_target_speed_from_mps must be"):
        apply_overrides(TrainConfig(algo="reinforce"), ["ramp_target_speed_from_mps=0.6", "ramp_steps=256",
                                                        "env.target_speed_mps=1.2"]).validate()


def test_ramp_scale_known_answers():
    from planargait.learn.sb3 import ramp_scale

    assert ramp_scale(50, 100) == 0.5 and ramp_scale(500, 100) == 1.0
    assert ramp_scale(500, 100, start_step=-1) == 0.0  # the gate is shut
    assert ramp_scale(450, 100, start_step=400) == 0.5 and ramp_scale(300, 100, start_step=400) == 0.0


def test_a_gated_ramp_waits_for_long_episodes(tmp_path, flicker_calls):
    seen = flicker_calls
    base = apply_overrides(TrainConfig(algo="ppo", steps=3072, envs=4, log_every_steps=512),
                           [*TINY_SB3, "ramp_support_flicker=true", "ramp_steps=256", "env.support_flicker_steps=5"])
    shut = train(apply_overrides(base, ["ramp_after_episode_length=10000"]), out=tmp_path / "shut")
    assert set(seen) == {1} and {r["ramp_start_step"] for r in _rows(shut.run)} == {"-1"}
    seen.clear()
    # Random-action episodes last about 20 steps: the 100th finished episode opens a gate of 1 step.
    opened = train(apply_overrides(base, ["ramp_after_episode_length=1"]), out=tmp_path / "opened")
    start = int(_rows(opened.run)[-1]["ramp_start_step"])
    assert 0 < start < 3072 and seen[0] == 1 and seen[-1] == 5 and seen == sorted(seen)
    with pytest.raises(InputError, match="gates a ramp"):
        apply_overrides(TrainConfig(algo="ppo"), ["ramp_after_episode_length=500"]).validate()


@pytest.mark.parametrize("vec", [[], ["vec_env=shared", "vec_workers=0"]])  # shared: its lean infos carry x
def test_a_speed_gate_keeps_the_ramp_shut_until_the_episodes_move(tmp_path, flicker_calls, monkeypatch, vec):
    from planargait.sim.walker import WalkerEnv

    seen = flicker_calls
    step = WalkerEnv.step

    def at_2_mps(env, action):  # every episode has moved 2 m/s x its time so far
        *result, info = step(env, action)
        return (*result, {**info, "x_position": 2.0 * env._step_index * env.config.control_dt})

    monkeypatch.setattr(WalkerEnv, "step", at_2_mps)
    base = apply_overrides(TrainConfig(algo="ppo", steps=3072, envs=4, log_every_steps=512),
                           [*TINY_SB3, "ramp_support_flicker=true", "ramp_steps=256", "env.support_flicker_steps=5",
                            "ramp_after_episode_length=1", *vec])
    shut = train(apply_overrides(base, ["ramp_after_speed_mps=2.1"]), out=tmp_path / "shut")
    assert set(seen) == {1} and {r["ramp_start_step"] for r in _rows(shut.run)} == {"-1"}
    seen.clear()
    opened = train(apply_overrides(base, ["ramp_after_speed_mps=1.9"]), out=tmp_path / "opened")
    assert 0 < int(_rows(opened.run)[-1]["ramp_start_step"]) < 3072 and seen[-1] == 5
    for bad in (["ramp_after_speed_mps=0.5"], ["ramp_after_episode_length=500", "ramp_support_flicker=true",
                                               "ramp_steps=10", "ramp_after_speed_mps=-1.0"]):
        with pytest.raises(InputError, match="ramp_after_speed_mps must be"):
            apply_overrides(TrainConfig(algo="ppo"), bad).validate()


def test_scales_until_stand_hold_until_the_episodes_are_long_then_end(tmp_path, walker_calls):
    seen = walker_calls("set_term_scales")
    base = apply_overrides(TrainConfig(algo="ppo", steps=3072, envs=4, log_every_steps=512),
                           [*TINY_SB3, "ramp_terms=[\"knee_range\"]", "ramp_steps=256", "reward_weights.fall=25"])
    stand = ["scales_until_stand.fall=4.0"]
    never = train(apply_overrides(base, ["ramp_after_episode_length=10000", *stand]), out=tmp_path / "never")
    assert {s["fall"] for s in seen} == {4.0} and {s["knee_range"] for s in seen} == {0.0}
    assert {r["stand_step"] for r in _rows(never.run)} == {"-1"}
    seen.clear()
    # Random-action episodes last about 20 steps: the walker "stands" at the 100th finished episode, and
    # with a speed gate no random walker meets, the ramp stays shut after it.
    stood = train(apply_overrides(base, ["ramp_after_episode_length=1", "ramp_after_speed_mps=5.0", *stand]),
                  out=tmp_path / "stood")
    rows = _rows(stood.run)
    stand_step = int(rows[-1]["stand_step"])
    assert 0 < stand_step < 3072 and {r["ramp_start_step"] for r in rows} == {"-1"}
    falls = [s["fall"] for s in seen]
    assert falls[0] == 4.0 and falls[-1] == 1.0 and falls == sorted(falls, reverse=True)
    assert {s["knee_range"] for s in seen} == {0.0}
    for bad, message in ((["scales_until_stand.fall=4"], "needs ramp_after_episode_length"),
                         (["ramp_after_episode_length=5", "scales_until_stand.knee_range=4"], "is in ramp_terms"),
                         (["ramp_after_episode_length=5", "scales_until_stand.fall=-1"], "must be a number >= 0"),
                         (["ramp_after_episode_length=5", "scales_until_stand.nope=1"], "unknown reward term")):
        with pytest.raises(InputError, match=message):
            apply_overrides(TrainConfig(algo="ppo"), ["ramp_terms=[\"knee_range\"]", "ramp_steps=10", *bad]).validate()


def test_assistance_is_full_until_the_gate_then_falls_to_none(tmp_path, walker_calls):
    seen = walker_calls("set_assist_scale")
    base = apply_overrides(TrainConfig(algo="ppo", steps=3072, envs=4, log_every_steps=512),
                           [*TINY_SB3, "ramp_support_flicker=true", "ramp_steps=256", "assist_steps=512",
                            "env.assist_pitch_gains=[150.0, 3.0]"])
    # Without a gate the aid falls from the first step: over the 512 steps of 3072.
    train(base, out=tmp_path / "ungated")
    assert seen[0] == 1.0 and seen[-1] == 0.0 and seen == sorted(seen, reverse=True)
    assert any(0.0 < scale < 1.0 for scale in seen)
    seen.clear()
    train(apply_overrides(base, ["ramp_after_episode_length=10000"]), out=tmp_path / "shut")
    assert seen and set(seen) == {1.0}  # full while the gate is shut
    seen.clear()
    # Before the gate: the aid falls from the first step, and the gate counts only episodes without it.
    early = train(apply_overrides(base, ["ramp_after_episode_length=1", "assist_before_gate=true", "steps=6144",
                                         "assist_steps=1024"]), out=tmp_path / "before")
    assert seen[0] == 1.0 and seen[-1] == 0.0 and seen == sorted(seen, reverse=True)
    start = int(_rows(early.run)[-1]["ramp_start_step"])
    assert start >= 1024 + 100 * 10  # 100 unaided episodes of more than 10 steps after the aid is gone
    for bad in (["assist_steps=1000"], ["env.assist_pitch_gains=[150.0, 3.0]"],
                ["assist_steps=1000", "env.assist_pitch_gains=[150.0, 3.0]", "algo=reinforce"],
                ["assist_before_gate=true"]):
        with pytest.raises(InputError, match="assist_steps > 0 and env.assist_pitch_gains"):
            apply_overrides(TrainConfig(algo="ppo"), bad).validate()


def test_gamma_until_gate_discounts_the_rollouts_before_the_gate_opens(tmp_path, monkeypatch):
    from stable_baselines3.common.buffers import RolloutBuffer

    used = []
    compute = RolloutBuffer.compute_returns_and_advantage

    def recording(self, *args, **kwargs):
        used.append(self.gamma)
        return compute(self, *args, **kwargs)

    monkeypatch.setattr(RolloutBuffer, "compute_returns_and_advantage", recording)
    base = apply_overrides(TrainConfig(algo="ppo", steps=3072, envs=4, log_every_steps=512),
                           [*TINY_SB3, "ramp_support_flicker=true", "ramp_steps=256", "ppo.gamma=0.99",
                            "ramp_after_episode_length=10000", "ppo.gamma_until_gate=0.9"])
    train(base, out=tmp_path / "shut")
    assert used and set(used) == {0.9}
    used.clear()
    opened = train(apply_overrides(base, ["ramp_after_episode_length=1"]), out=tmp_path / "opened")
    assert int(_rows(opened.run)[-1]["ramp_start_step"]) > 0
    assert used[0] == 0.9 and used[-1] == 0.99 and used == sorted(used)  # shut, then open for good
    with pytest.raises(InputError, match="gamma_until_gate must be in"):
        apply_overrides(TrainConfig(algo="ppo"), ["ppo.gamma_until_gate=0.995"]).validate()


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_sb3_smoke(tmp_path, algo):
    config = apply_overrides(TrainConfig(algo=algo, steps=256, envs=2, log_every_steps=64), TINY_SB3)
    from planargait.learn.sb3 import build_model, build_vec_env

    venv = build_vec_env(config)
    initial = {k: v.clone() for k, v in build_model(config, venv).policy.state_dict().items()}
    venv.close()
    result = train(config, out=tmp_path / "run")
    assert result.finished and result.counters["env_steps"] >= 256
    rows = _run_files_written(result.run)
    assert int(rows[-1]["env_steps"]) >= 256
    policy = load_policy(result.run.policy_path)
    trained = policy.sb3_policy.state_dict()
    assert any(not torch.equal(initial[k], trained[k]) for k in initial)
    assert policy.algo == algo and policy.act(np.zeros(22)).shape == (6,)
    assert np.all(np.abs(policy.act(np.full((5, 22), 3.0))) <= 1)
    from_checkpoint = load_policy(result.run.checkpoints()[-1])
    np.testing.assert_allclose(from_checkpoint.act(np.zeros(22)), policy.act(np.zeros(22)), atol=1e-6)
    resumed = train(apply_overrides(TrainConfig(algo=algo, steps=384, envs=2, log_every_steps=64), TINY_SB3),
                    resume=result.run.path)
    assert resumed.counters["env_steps"] >= 384
    steps = [int(r["env_steps"]) for r in _rows(resumed.run)]
    assert steps == sorted(steps) and len(steps) == len(set(steps))


def test_mismatched_checkpoint_and_bad_policy_files(tmp_path):
    result = train(TrainConfig(episodes=1), out=tmp_path / "run")
    with pytest.raises(InputError, match="algo is 'reinforce' in the run"):
        train(TrainConfig(algo="ppo"), resume=result.run.path)
    state = read_checkpoint(result.run.checkpoints()[-1])
    state["obs_dim"] = 17
    result.run.save_checkpoint(state, 10**9, keep=5)
    with pytest.raises(InputError, match="observations of size 17"):
        train(TrainConfig(episodes=2), resume=result.run.path)
    policy = load_policy(result.run.policy_path)
    with pytest.raises(InputError, match="size 22"):
        policy.act(np.zeros(17))
    (tmp_path / "junk.safetensors").write_bytes(b"junk")
    with pytest.raises(InputError, match="not a planargait policy or checkpoint"):
        load_policy(tmp_path / "junk.safetensors")
    with pytest.raises(InputError, match="no such policy"):
        load_policy(tmp_path / "missing.pt")
    for checkpoint in result.run.checkpoints():
        checkpoint.unlink()
    with pytest.raises(InputError, match="no valid checkpoint"):
        train(TrainConfig(episodes=2), resume=result.run.path)


def _cli(*args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "planargait.cli", "train", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def test_sigterm_writes_a_checkpoint_and_resume_finishes(tmp_path):
    out = tmp_path / "run"
    process = _cli("--episodes", "100000", "--out", str(out), "--set", "checkpoint_every_s=1000")
    run = RunDir(out)
    deadline = time.time() + 180  # a loaded machine takes long to import torch and PyBullet
    while time.time() < deadline and run.metrics_rows() < 3:
        time.sleep(0.2)
    assert run.metrics_rows() >= 3, "the run wrote no 3 rows in 180 s, so SIGTERM would meet no handler"
    process.send_signal(signal.SIGTERM)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 0, stderr
    assert "stopped by SIGTERM" in stdout
    state = read_checkpoint(run.checkpoints()[-1])
    done = state["counters"]["episodes"]
    assert done >= 3 and state["metrics_rows"] == run.metrics_rows() == done
    resumed = _cli("--resume", str(out), "--episodes", str(done + 2))
    stdout, stderr = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, stderr
    assert [int(r["episodes"]) for r in _rows(run)] == list(range(1, done + 3))


@pytest.mark.parametrize(
    "args, message",
    [
        (["--preset", "walk"], "unknown reward preset"),
        (["--algo", "dqn"], "unknown algorithm"),
        (["--set", "reinforce.gama=1"], "unknown config key"),
        (["--set", "episodes=lots"], "must be a int"),
        (["--config", "missing.toml"], "no such config file"),
        (["--resume", "nowhere"], "not a run folder"),
        (["--config", "bad.toml"], "not valid TOML"),
        (["--set", "env.bogus=1"], "unknown walker setting in --set: 'env.bogus'"),
    ],
)
def test_train_bad_input_one_line_exit_2(tmp_path, args, message):
    (tmp_path / "bad.toml").write_text("episodes = = 3\n")
    process = _cli(*args, "--out", str(tmp_path / "run"), cwd=tmp_path)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 2
    assert len(stderr.strip().splitlines()) == 1 and message in stderr
    assert not (tmp_path / "run").exists()


def test_train_into_an_existing_run_leaves_it_untouched(tmp_path):
    result = train(TrainConfig(episodes=1), out=tmp_path / "run")
    before = {p: p.read_bytes() for p in result.run.path.rglob("*") if p.is_file()}
    process = _cli("--episodes", "1", "--out", str(result.run.path))
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 2 and "already holds a run" in stderr
    after = {p: p.read_bytes() for p in result.run.path.rglob("*") if p.is_file()}
    assert before == after


def test_reinforce_load_policy_round_trip_gives_the_learners_actions(tmp_path):
    from planargait.learn.reinforce import Reinforce

    result = train(TrainConfig(episodes=2), out=tmp_path / "run")
    state = read_checkpoint(result.run.checkpoints()[-1])
    learner = Reinforce(22, 6, TrainConfig().reinforce, 0)
    learner.load_state_dict(state["learner"])
    obs = np.random.default_rng(1).normal(size=(4, 22))
    expected = np.clip(learner.mean_action(learner.normalize(obs)), -1, 1)  # act() takes raw observations
    for source in (result.run.path, result.run.policy_path, result.run.checkpoints()[-1]):
        np.testing.assert_allclose(load_policy(source).act(obs), expected, atol=1e-6)


def test_metrics_without_rows_is_a_clear_error(tmp_path):
    from planargait.report.curves import read_metrics

    run = RunDir(tmp_path / "run")
    run.create(TrainConfig())
    with pytest.raises(InputError, match="no rows yet"):
        read_metrics(run.metrics_path)
    with pytest.raises(InputError, match="neither a policy.safetensors nor a valid checkpoint"):
        load_policy(run.path)


def test_non_finite_loss_stops_with_a_valid_checkpoint(tmp_path, monkeypatch):
    from planargait.errors import TrainingDiverged
    from planargait.learn import reinforce

    calls = {"n": 0}
    real = reinforce.reinforce_losses

    def poisoned(*args, **kwargs):
        calls["n"] += 1
        policy, value = real(*args, **kwargs)
        return (policy * float("nan"), value) if calls["n"] == 3 else (policy, value)

    monkeypatch.setattr(reinforce, "reinforce_losses", poisoned)
    with pytest.raises(TrainingDiverged, match="non-finite policy loss at update 3") as error:
        train(TrainConfig(episodes=10, checkpoint_every_s=1e9), out=tmp_path / "run")
    assert "--resume" in str(error.value) and "\n" not in str(error.value)
    run = RunDir(tmp_path / "run")
    state = read_checkpoint(run.checkpoints()[-1])
    assert state["counters"]["episodes"] == 2 and state["metrics_rows"] == 2 == run.metrics_rows()
    assert all(torch.isfinite(v).all() for v in state["learner"]["policy"].values())
    monkeypatch.setattr(reinforce, "reinforce_losses", real)
    resumed = train(TrainConfig(episodes=4, checkpoint_every_s=1e9), resume=run.path)
    assert resumed.counters["episodes"] == 4


def test_ppo_divergence_stops_with_a_clear_error(tmp_path):
    from planargait.errors import TrainingDiverged

    config = apply_overrides(TrainConfig(algo="ppo", steps=2048, envs=2),
                             TINY_SB3 + ["ppo.learning_rate=1e6", "ppo.max_grad_norm=1e9"])
    with pytest.raises(TrainingDiverged, match="non-finite") as error:
        train(config, out=tmp_path / "run")
    assert "--resume" in str(error.value)
    checkpoints = RunDir(tmp_path / "run").checkpoints()
    if not checkpoints:
        assert "no checkpoint was written yet" in str(error.value)
    else:  # the one it names holds finite parameters, so the resume it suggests can work
        assert str(checkpoints[-1]) in str(error.value)
        policy = read_checkpoint(checkpoints[-1])["sb3"]["parameters"]["policy"]
        assert all(torch.isfinite(v).all() for v in policy.values())


def test_warm_start_begins_from_the_source_policy_and_normaliser(tmp_path):
    from planargait.learn.sb3 import WARM_START_OBS_COUNT, build_model, build_vec_env, warm_start

    source = train(apply_overrides(TrainConfig(algo="ppo", steps=128, envs=2, log_every_steps=64), TINY_SB3),
                   out=tmp_path / "source")
    config = apply_overrides(TrainConfig(algo="ppo", preset="humanlike", steps=64, envs=2, seed=3), TINY_SB3)
    config.init_from = str(source.run.path)
    policy = load_policy(source.run.path)
    venv = build_vec_env(config)
    model = build_model(config, venv)
    warm_start(model, venv, policy)
    obs = np.random.default_rng(0).normal(size=(4, 22)).astype(np.float32)
    expected = policy.act(obs)
    actions, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(np.clip(actions, -1, 1), expected, atol=1e-6)
    assert venv.obs_rms.count == WARM_START_OBS_COUNT
    venv.close()
    warm = train(config, out=tmp_path / "warm")
    assert warm.counters["env_steps"] >= 64 and RunDir(warm.run.path).load_config().init_from == str(source.run.path)


@pytest.mark.parametrize(("change", "message"), [
    (dict(algo="reinforce"), "init_from"),
    (dict(algo="sac"), "ppo policy cannot start a sac run"),
    (dict(init_from="no-such-walker"), "shipped walker"),
])
def test_warm_start_bad_source_is_refused_before_writing(tmp_path, change, message):
    config = apply_overrides(TrainConfig(algo="ppo", steps=64, envs=2), TINY_SB3)
    config.init_from = "proposed-ppo"
    for name, value in change.items():
        setattr(config, name, value)
    with pytest.raises(InputError, match=message):
        train(config, out=tmp_path / "run")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_a_checkpoint_restores_the_whole_sb3_learner(tmp_path, algo):
    from planargait.learn.sb3 import build_model, build_vec_env, restore_sb3_state

    config = apply_overrides(TrainConfig(algo=algo, steps=192, envs=2, log_every_steps=64), TINY_SB3)
    if algo == "sac":
        config = apply_overrides(config, ["sac.normalize_obs=true"])
    result = train(config, out=tmp_path / "run", quiet=True)
    state = read_checkpoint(result.run.checkpoints()[-1])
    venv = build_vec_env(config)
    model = build_model(config, venv)
    restore_sb3_state(model, venv, state)
    saved, restored = state["sb3"]["parameters"], model.get_parameters()
    assert set(saved) == set(restored)
    for key, value in saved["policy"].items():
        assert torch.equal(value, restored["policy"][key]), key
    optimizer = "policy.optimizer" if algo == "ppo" else "actor.optimizer"
    for index, slot in saved[optimizer]["state"].items():
        assert all(torch.equal(v, restored[optimizer]["state"][index][k]) for k, v in slot.items())
    assert model.num_timesteps == state["counters"]["env_steps"] >= 192
    np.testing.assert_array_equal(venv.obs_rms.mean, state["vec_normalize"]["obs_rms"]["mean"])
    assert venv.obs_rms.count == state["vec_normalize"]["obs_rms"]["count"] > 1
    if algo == "sac":
        assert torch.equal(model.log_ent_coef.detach(), state["sb3"]["log_ent_coef"])
        filled = model.replay_buffer.pos
        assert filled == 192 // 2 and np.count_nonzero(model.replay_buffer.observations[:filled]) > 0
    assert torch.equal(torch.get_rng_state(), state["rng"]["torch"])
    venv.close()


def _curve(run):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in _rows(run)]


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_same_seed_gives_the_same_curve_and_a_resume_is_reproducible(tmp_path, algo):
    """What a PPO/SAC resume guarantees: the learner's whole state is restored (test above), and the
    continuation is a function of the checkpoint (new episodes start from a seed of the step count)."""
    def config(steps, seed=0):
        return apply_overrides(TrainConfig(algo=algo, steps=steps, envs=2, log_every_steps=64, seed=seed), TINY_SB3)

    a = train(config(256), out=tmp_path / "a", quiet=True)
    b = train(config(256), out=tmp_path / "b", quiet=True)
    assert _curve(a.run) == _curve(b.run) and len(_curve(a.run)) >= 3
    other = train(config(256, seed=1), out=tmp_path / "other", quiet=True)
    assert _curve(other.run) != _curve(a.run)
    import shutil

    shutil.copytree(a.run.path, tmp_path / "a2")
    first = train(config(384), resume=a.run.path, quiet=True)
    second = train(config(384), resume=tmp_path / "a2", quiet=True)
    assert _curve(first.run) == _curve(second.run) and first.counters == second.counters
    assert first.counters["env_steps"] >= 384


def test_the_shared_memory_pipeline_learns_exactly_what_the_in_process_one_does(tmp_path):
    """Same settings, same seed: worker processes on shared memory change the speed, not the run."""
    base = ["ppo.n_steps=64", "ppo.batch_size=64", "ppo.n_epochs=2", "ppo.net_arch=[32, 32]"]
    dummy = train(apply_overrides(TrainConfig(algo="ppo", steps=384, envs=4, log_every_steps=64), base),
                  out=tmp_path / "dummy", quiet=True)
    shared = train(apply_overrides(TrainConfig(algo="ppo", steps=384, envs=4, log_every_steps=64),
                                   [*base, "vec_env=shared", "vec_workers=1", "vec_main_envs=1"]),
                   out=tmp_path / "shared", quiet=True)
    assert _curve(dummy.run) == _curve(shared.run) and len(_curve(dummy.run)) >= 5
    obs = np.random.default_rng(0).normal(size=(3, 22))
    np.testing.assert_array_equal(load_policy(dummy.run.path).act(obs), load_policy(shared.run.path).act(obs))


def test_update_threads_apply_to_the_update_and_not_to_collection():
    from planargait.learn.sb3 import set_update_threads

    seen = []

    class Model:
        def train(self):
            seen.append(torch.get_num_threads())

    before = torch.get_num_threads()
    model = Model()
    set_update_threads(model, 0)
    model.train()
    set_update_threads(model, before + 1)
    model.train()
    assert seen == [before, before + 1] and torch.get_num_threads() == before


@pytest.mark.parametrize("decay_from, lr_at_quarter_left", [(0.0, 2.5e-4), (0.5, 5e-4), (0.9, 1e-3)])
def test_learning_rate_holds_then_decays_linearly_to_zero(decay_from, lr_at_quarter_left):
    from planargait.learn.sb3 import linear_schedule

    schedule = linear_schedule(1e-3, decay_from)
    assert schedule(1.0) == pytest.approx(1e-3)
    assert schedule(1.0 - decay_from) == pytest.approx(1e-3)
    assert schedule(0.25) == pytest.approx(lr_at_quarter_left)
    assert schedule(0.0) == 0.0


def test_learning_rate_decay_from_outside_the_run_is_an_input_error():
    with pytest.raises(InputError, match="learning_rate_decay_from must be in"):
        apply_overrides(TrainConfig(algo="ppo"), ["ppo.learning_rate_decay_from=1.0"])


@pytest.mark.parametrize("decay, fused", [(False, False), (True, True)])
def test_learning_rate_decay_and_fused_adam_reach_the_ppo_model(decay, fused):
    from planargait.learn.sb3 import build_model, build_vec_env

    config = apply_overrides(TrainConfig(algo="ppo", envs=1), [
        "ppo.net_arch=[16]", "ppo.learning_rate=0.001", f"ppo.learning_rate_decay={str(decay).lower()}",
        f"ppo.fused_adam={str(fused).lower()}"])
    venv = build_vec_env(config)
    try:
        model = build_model(config, venv)
        assert model.lr_schedule(1.0) == pytest.approx(1e-3)
        assert model.lr_schedule(0.25) == pytest.approx(2.5e-4 if decay else 1e-3)
        assert bool(model.policy.optimizer.defaults.get("fused")) is fused
        assert model.policy.optimizer.defaults["eps"] == 1e-5
    finally:
        venv.close()


def test_reinforce_on_the_shared_memory_pool_learns_exactly_what_the_in_process_one_does(tmp_path):
    """REINFORCE with vec_env = shared: the episodes of an update step in a worker and here; same run."""
    def run(name, *extra):
        config = apply_overrides(TrainConfig(algo="reinforce", episodes=24, envs=4, env={"max_episode_steps": 60}),
                                 ["reinforce.policy_hidden=[16]", "reinforce.value_hidden=[8]", *extra])
        return train(config, out=tmp_path / name, quiet=True)

    dummy = run("dummy")
    shared = run("shared", "vec_env=shared", "vec_workers=1", "vec_main_envs=2")
    assert _curve(dummy.run) == _curve(shared.run) and len(_curve(dummy.run)) == 6
    obs = np.random.default_rng(0).normal(size=(3, 22))
    np.testing.assert_array_equal(load_policy(dummy.run.path).act(obs), load_policy(shared.run.path).act(obs))


def test_reinforce_refuses_the_subproc_vector_env():
    with pytest.raises(InputError, match="vec_env = subproc is for ppo and sac"):
        apply_overrides(TrainConfig(algo="reinforce"), ["vec_env=subproc"])


def _starts_config(*extra):
    return apply_overrides(TrainConfig(algo="ppo", steps=2048, envs=4, log_every_steps=256),
                           [*TINY_SB3, "starts=3", "start_steps=1024", *extra])


def test_starts_keep_the_furthest_and_train_it_on_from_its_checkpoint(tmp_path):
    import json

    from planargait.learn.trainer import start_travel

    config = _starts_config()
    result = train(config, out=tmp_path / "run")
    summary = json.loads(result.run.layout.starts_summary.read_text())
    starts = [RunDir(result.run.layout.start(i)) for i in range(3)]
    travels = [start_travel(start, 1024, config.env.control_dt) for start in starts]
    assert [v for s in summary["starts"] for v in (s["distance_m"], s["speed_mps"])] == pytest.approx(
        [v for travel in travels for v in travel])
    kept = summary["kept"]
    assert kept == int(np.argmax([d for d, _ in travels])) and summary["env_steps_dropped"] == 2 * 1024
    assert summary["starts"][0]["seed"] == 0 and len({s["seed"] for s in summary["starts"]}) == 3
    assert all(read_checkpoint(s.checkpoints()[-1])["counters"]["env_steps"] == 1024 for s in starts)
    rows, kept_rows = _rows(result.run), _rows(starts[kept])
    assert rows[: len(kept_rows)] == kept_rows and int(rows[-1]["env_steps"]) == 2048
    assert result.finished and result.counters["env_steps"] == 2048 and result.run.policy_path.is_file()
    assert all(np.isfinite(float(r["episode_distance_m"])) for r in rows)


def test_a_start_trained_on_its_own_seed_is_that_start_up_to_its_steps(tmp_path):
    """Why one start can be screened without the ones before it (scripts/start_gate.py)."""
    from planargait.learn.trainer import start_travel

    gated = train(_starts_config("start_distance_m=1000"), out=tmp_path / "gated")
    start = json.loads(gated.run.layout.starts_summary.read_text())["starts"][1]
    alone = train(_starts_config("starts=1", "start_steps=0", f"seed={start['seed']}", "checkpoint_every_steps=1024",
                                 "checkpoint_every_s=1e9"), out=tmp_path / "alone")
    at_start_steps = alone.run.checkpoints_path / "ckpt_000000001024.safetensors"
    obs = np.random.default_rng(0).normal(size=(5, 22))
    np.testing.assert_array_equal(load_policy(at_start_steps).act(obs),
                                  load_policy(RunDir(gated.run.layout.start(1)).checkpoints()[-1]).act(obs))
    assert start_travel(alone.run, 1024, alone.run.load_config().env.control_dt) == pytest.approx(
        (start["distance_m"], start["speed_mps"]))


def test_start_travel_is_the_mean_distance_and_speed_of_the_last_tenth(tmp_path):
    from planargait.learn.trainer import start_travel

    run = RunDir(tmp_path)
    run.metrics_path.write_text("env_steps,episode_length,episode_distance_m\n"
                                "800,100,50.0\n"  # before the last tenth: left out
                                "950,100,1.0\n960,,\n1000,200,3.0\n"
                                "1010,100,90.0\n")  # past the start's steps (a longer run): left out
    distance, speed = start_travel(run, 1000, 0.01)
    assert distance == pytest.approx(2.0) and speed == pytest.approx((1.0 / 1.0 + 3.0 / 2.0) / 2)
    run.metrics_path.write_text("env_steps,episode_length,episode_distance_m\n950,,\n")
    assert start_travel(run, 1000, 0.01) == (-math.inf, -math.inf)


@pytest.mark.parametrize("speeds, kept", [([0.2, 0.9, 0.1], 1), ([0.2, 0.5, 0.3], 1)])
def test_a_start_is_kept_on_its_speed_or_the_fastest(tmp_path, monkeypatch, speeds, kept):
    from planargait.learn import trainer

    travels = iter([(9.0, speeds[0]), (1.0, speeds[1]), (9.0, speeds[2])])
    monkeypatch.setattr(trainer, "start_travel", lambda run, steps, dt: next(travels))
    result = train(_starts_config("start_speed_mps=0.8"), out=tmp_path / "run")
    summary = json.loads(result.run.layout.starts_summary.read_text())
    assert summary["kept"] == kept and summary["start_speed_mps"] == 0.8
    assert [s["speed_mps"] for s in summary["starts"]] == speeds[: len(summary["starts"])]
    assert len(summary["starts"]) == (2 if max(speeds) >= 0.8 else 3)


@pytest.mark.parametrize("speeds, rms, pv3, kept, judged", [
    ([0.9, 0.9, 0.9], [30.0, 20.0, 10.0], [1.0, 2.0, 2.0], 1, [0, 1]),  # the first to travel and walk near the human
    ([0.9, 0.9, 0.9], [20.0, 20.0, 10.0], [3.5, 3.0, 2.0], 2, [0, 1, 2]),  # the waveforms pass, PV3 does not
    ([0.1, 0.9, 0.9], [None, 40.0, 35.0], [1.0, 1.0, 1.0], 2, [1, 2]),  # none is near: the most human that travelled
    ([0.1, 0.2, 0.3], [None, None, None], [None, None, None], 2, []),  # none travels: the fastest, none judged
])
def test_a_start_is_kept_on_its_gait_too(tmp_path, monkeypatch, speeds, rms, pv3, kept, judged):
    from planargait.learn import trainer

    travels, calls = iter([(9.0, v) for v in speeds]), []

    def gate(run, config, seed, episodes):
        index = int(run.path.name.rsplit("-", 1)[1])
        calls.append((index, seed, episodes, config.starts, config.start_waveform_rms_deg, config.start_pv3_percent))
        return {"waveform_rms_deg": rms[index], "pv3_percent": pv3[index]}

    monkeypatch.setattr(trainer, "start_travel", lambda run, steps, dt: next(travels))
    monkeypatch.setattr(trainer, "start_gait", gate)
    result = train(_starts_config("start_speed_mps=0.8", "start_waveform_rms_deg=25", "start_pv3_percent=2.9",
                                  "start_gait_seed=7", "start_gait_episodes=2"), out=tmp_path / "run")
    summary = json.loads(result.run.layout.starts_summary.read_text())
    assert summary["kept"] == kept and (summary["start_waveform_rms_deg"], summary["start_pv3_percent"]) == (25.0, 2.9)
    assert [c[0] for c in calls] == judged and all(c[1:] == (7, 2, 1, 0.0, 0.0) for c in calls)
    assert [(s.get("waveform_rms_deg"), s.get("pv3_percent")) for s in summary["starts"]] == [
        (rms[i], pv3[i]) if i in judged else (None, None) for i in range(len(summary["starts"]))]
    assert result.finished and result.counters["env_steps"] == 2048


def test_the_gait_gate_needs_starts_and_sane_settings():
    for bad in (["start_waveform_rms_deg=-1"], ["start_pv3_percent=-2"], ["start_gait_episodes=0"],
                ["start_gait_seed=-3"]):
        with pytest.raises(InputError, match="start_waveform_rms_deg and start_pv3_percent must be >= 0"):
            _starts_config(*bad)
    for gate in ("start_waveform_rms_deg=20", "start_pv3_percent=2.9"):
        with pytest.raises(InputError, match="needs starts > 1"):
            apply_overrides(TrainConfig(), [gate])


def test_a_start_that_goes_far_enough_is_kept_at_once(tmp_path, monkeypatch):
    from planargait.learn import trainer

    monkeypatch.setattr(trainer, "start_travel", lambda run, steps, dt: (5.0, 0.1))
    result = train(_starts_config("start_distance_m=1.0"), out=tmp_path / "run")
    assert not result.run.layout.start(1).exists() and result.counters["env_steps"] == 2048
    assert '"kept": 0' in result.run.layout.starts_summary.read_text()


def test_starts_resume_after_a_stop_between_them(tmp_path):
    import shutil

    straight = train(_starts_config(), out=tmp_path / "straight")
    resumed = train(_starts_config(), out=tmp_path / "resumed")
    # As if killed after start 1: start 2, the choice and everything after it are gone.
    shutil.rmtree(resumed.run.layout.start(2))
    for path in (resumed.run.layout.starts_summary, resumed.run.policy_path, *resumed.run.checkpoints()):
        path.unlink()
    again = train(_starts_config(), resume=resumed.run.path)
    assert again.counters == straight.counters
    assert again.run.layout.starts_summary.read_text() == straight.run.layout.starts_summary.read_text()
    for bad in (["start_steps=0"], ["start_steps=2048"], ["start_distance_m=-1"], ["start_speed_mps=-0.5"]):
        with pytest.raises(InputError, match="starts must be >= 1"):
            _starts_config(*bad)
    with pytest.raises(InputError, match="starts must be >= 1"):
        apply_overrides(TrainConfig(), ["starts=2", "start_steps=10"])


def test_checkpoint_every_steps_writes_one_checkpoint_past_each_multiple(tmp_path):
    from planargait.layout import checkpoint_step

    config = apply_overrides(TrainConfig(algo="ppo", steps=1024, envs=2, log_every_steps=64, checkpoint_every_s=1e9,
                                         checkpoint_every_steps=256, keep_checkpoints=10), TINY_SB3)
    result = train(config, out=tmp_path / "run")
    steps = [checkpoint_step(path) for path in result.run.checkpoints()]
    # one just past each multiple of 256 (the env steps advance 2 at a time), then the final one
    assert [step // 256 for step in steps] == [1, 2, 3, 4] and all(step % 256 < 2 for step in steps)
    with pytest.raises(InputError, match="checkpoint_every_steps must be >= 0"):
        TrainConfig(checkpoint_every_steps=-1).validate()
