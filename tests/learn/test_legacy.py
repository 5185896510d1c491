"""Files of planargait < 0.2 are refused by every loader and converted only with --trust-pickle;
after conversion, the same actions and the same resumed training."""

import hashlib
import io
import pickle
import shutil

import numpy as np
import pytest
import torch

from planargait.errors import InputError
from planargait.learn import TrainConfig, load_policy, train
from planargait.learn import artifacts
from planargait.learn.config import apply_overrides
from planargait.learn.legacy import LEGACY_POLICY_FORMAT, convert
from planargait.learn.runs import RunDir, read_checkpoint

TINY_PPO = ["ppo.n_steps=64", "ppo.batch_size=64", "ppo.n_epochs=2", "ppo.net_arch=[32, 32]"]


def _legacy_checkpoint_bytes(state: dict) -> bytes:
    """A checkpoint as planargait 0.1 wrote it: magic, sha256, then torch.save's pickle."""
    buffer = io.BytesIO()
    torch.save(state, buffer)
    payload = buffer.getvalue()
    return artifacts.LEGACY_CHECKPOINT_MAGIC + hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload


def make_legacy_reinforce_run(new_run: RunDir, folder):
    """The same run folder as planargait 0.1 would have written it."""
    shutil.copytree(new_run.path, folder)
    legacy = RunDir(folder)
    for path in legacy.checkpoints():
        state = read_checkpoint(path)
        path.with_suffix(".pt").write_bytes(_legacy_checkpoint_bytes(state))
        path.unlink()
    payload = artifacts.read_policy_payload(legacy.policy_path)
    payload["format"] = LEGACY_POLICY_FORMAT
    torch.save(payload, legacy.legacy_policy_path)
    legacy.policy_path.unlink()
    return legacy


def make_legacy_ppo_policy(config: TrainConfig, path):
    """A PPO policy.pt as planargait 0.1 wrote it (an SB3 zip inside a torch pickle), and its model."""
    from planargait.learn.sb3 import build_model, build_vec_env, obs_stats

    venv = build_vec_env(config)
    model = build_model(config, venv)
    venv.obs_rms.mean = np.linspace(-1, 1, 22)
    venv.obs_rms.var = np.linspace(0.5, 2, 22)
    zipped = io.BytesIO()
    model.save(zipped)
    torch.save({"format": LEGACY_POLICY_FORMAT, "algo": "ppo", "obs_dim": 22, "act_dim": 6,
                "config": config.to_dict(), "model_zip": zipped.getvalue(), "obs_rms": obs_stats(venv)}, path)
    state = {"algo": "ppo", "obs_dim": 22, "act_dim": 6, "counters": {"env_steps": 64, "episodes": 3, "updates": 1},
             "model_zip": zipped.getvalue(), "vec_normalize": pickle.dumps(venv), "replay_buffer": None,
             "rng": {"numpy": np.random.get_state(), "torch": torch.get_rng_state()},
             "config": config.to_dict(), "wall_time_s": 1.0, "metrics_rows": 0}
    return model, venv, state


@pytest.fixture(scope="module")
def reinforce_run(tmp_path_factory):
    return train(TrainConfig(episodes=2, envs=2), out=tmp_path_factory.mktemp("legacy") / "run", quiet=True).run


def test_legacy_files_are_refused_with_the_convert_command(reinforce_run, tmp_path):
    legacy = make_legacy_reinforce_run(reinforce_run, tmp_path / "old")
    for source in (legacy.path, legacy.legacy_policy_path, legacy.legacy_checkpoints()[-1]):
        with pytest.raises(artifacts.LegacyFormatError, match=f"planargait convert {source} NEW --trust-pickle"):
            load_policy(source)
    with pytest.raises(artifacts.LegacyFormatError, match="convert"):
        train(TrainConfig(episodes=4, envs=2), resume=legacy.path)


def test_convert_needs_trust_and_a_new_target(reinforce_run, tmp_path):
    legacy = make_legacy_reinforce_run(reinforce_run, tmp_path / "old")
    with pytest.raises(InputError, match="--trust-pickle"):
        convert(legacy.path, tmp_path / "new")
    assert not (tmp_path / "new").exists()
    with pytest.raises(InputError, match="already exists"):
        convert(legacy.path, reinforce_run.path, trust_pickle=True)
    with pytest.raises(InputError, match="nothing to convert"):
        convert(tmp_path, tmp_path / "new", trust_pickle=True)


def test_a_converted_reinforce_run_acts_and_resumes_as_the_original(reinforce_run, tmp_path):
    legacy = make_legacy_reinforce_run(reinforce_run, tmp_path / "old")
    written = convert(legacy.path, tmp_path / "new", trust_pickle=True)
    assert len(written) == 1 + len(legacy.legacy_checkpoints())
    new = RunDir(tmp_path / "new")
    assert not list(new.path.rglob("*.pt")) and new.metrics_path.read_text() == reinforce_run.metrics_path.read_text()
    obs = np.random.default_rng(0).normal(size=(5, 22))
    for a, b in ((new.path, reinforce_run.path), (new.checkpoints()[-1], reinforce_run.checkpoints()[-1])):
        np.testing.assert_array_equal(load_policy(a).act(obs), load_policy(b).act(obs))
    shutil.copytree(reinforce_run.path, tmp_path / "original")
    resumed_original = train(TrainConfig(episodes=4, envs=2), resume=tmp_path / "original", quiet=True)
    resumed_converted = train(TrainConfig(episodes=4, envs=2), resume=new.path, quiet=True)
    a = read_checkpoint(resumed_original.run.checkpoints()[-1])["learner"]
    b = read_checkpoint(resumed_converted.run.checkpoints()[-1])["learner"]
    assert all(torch.equal(a["policy"][k], b["policy"][k]) for k in a["policy"])
    assert a["noise"] == b["noise"]


def test_a_converted_ppo_policy_and_checkpoint_give_the_models_actions(tmp_path):
    config = apply_overrides(TrainConfig(algo="ppo", steps=128, envs=2), TINY_PPO)
    model, venv, state = make_legacy_ppo_policy(config, tmp_path / "policy.pt")
    (tmp_path / "ckpt.pt").write_bytes(_legacy_checkpoint_bytes(state))
    convert(tmp_path / "policy.pt", tmp_path / "policy.safetensors", trust_pickle=True)
    convert(tmp_path / "ckpt.pt", tmp_path / "ckpt.safetensors", trust_pickle=True)
    obs = np.random.default_rng(1).normal(size=(6, 22)).astype(np.float32)
    expected = np.clip(model.predict(venv.normalize_obs(obs), deterministic=True)[0], -1, 1)
    for path in ("policy.safetensors", "ckpt.safetensors"):
        np.testing.assert_array_equal(load_policy(tmp_path / path).act(obs), expected)
    converted = read_checkpoint(tmp_path / "ckpt.safetensors")
    np.testing.assert_array_equal(converted["vec_normalize"]["obs_rms"]["var"], venv.obs_rms.var)
    assert converted["sb3"]["parameters"]["policy.optimizer"]["param_groups"][0]["lr"] == config.ppo.learning_rate
    venv.close()
