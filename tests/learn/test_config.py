import dataclasses
from pathlib import Path

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.sim.config import WalkerConfig
from planargait.learn.config import (
    TrainConfig, apply_overrides, config_from_dict, help_table, load_config_file,
)


def test_toml_round_trip(tmp_path):
    config = TrainConfig(preset="comparative", algo="ppo", seed=7, reward_weights={"planar": 5.0},
                         env={"planar_unit": "deg"})
    config.ppo.net_arch = [64, 64]
    path = tmp_path / "c.toml"
    path.write_text(config.to_toml())
    assert load_config_file(path) == config


def test_overrides_are_typed():
    config = apply_overrides(TrainConfig(), ["reinforce.gamma=0.995", "episodes=10", "env.min_hold_steps=1",
                                             "reward_weights.planar=5", "reinforce.policy_hidden=[32, 32]",
                                             "preset=comparative"])
    assert config.reinforce.gamma == 0.995 and config.episodes == 10 and config.preset == "comparative"
    assert config.env.min_hold_steps == 1 and config.env.to_dict() == {**WalkerConfig().to_dict(), "min_hold_steps": 1}
    assert config.reward_weights == {"planar": 5}
    assert config.reinforce.policy_hidden == [32, 32]


@pytest.mark.parametrize(
    "item, message",
    [
        ("reinforce.gama=0.9", "unknown config key"),
        ("episodes=many", "episodes must be a int"),
        ("episodes=1.5", "episodes must be a int"),
        ("reinforce.gamma=nan", "finite"),
        ("algo=dqn", "unknown algorithm 'dqn'"),
        ("preset=walk", "unknown reward preset"),
        ("reward_weights.heel=1", "unknown reward term"),
        ("episodes=0", "episodes must be >= 1"),
        ("update_threads=-1", "update_threads must be >= 0"),
        ("reinforce=3", "table of settings"),
        ("gamma", "KEY=VALUE"),
        ("env.min_hold_step=1", "unknown walker setting in --set: 'env.min_hold_step'"),
        ("env.control_dt=fast", "env.control_dt must be a float"),
        ("env.target_speed_mps=-1", "target_speed_mps must be a positive number or none"),
        ("env.power_coefs=[1, 2]", "power_coefs must give"),
        ("env=3", "table of settings"),
    ],
)
def test_bad_overrides(item, message):
    with pytest.raises(InputError, match=message):
        apply_overrides(TrainConfig(), [item])


def test_bad_files(tmp_path):
    with pytest.raises(InputError, match="no such config file"):
        load_config_file(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("algo = \n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_config_file(bad)
    with pytest.raises(InputError, match="unknown config key"):
        config_from_dict({"learning_rate": 1.0})


def test_extends_lays_a_file_over_the_one_it_names(tmp_path):
    (tmp_path / "recipes").mkdir()
    (tmp_path / "base.toml").write_text('algo = "ppo"\nsteps = 100\n[reward_weights]\nplanar = 5.0\ntorque = 1.0\n'
                                        '[env]\ntarget_speed_mps = 1.3\n')
    child = tmp_path / "recipes" / "child.toml"
    child.write_text('extends = "../base.toml"\nsteps = 300\n[reward_weights]\ntorque = 0.5\n')
    grandchild = tmp_path / "recipes" / "grandchild.toml"
    grandchild.write_text('extends = "child.toml"\n[env]\nknee_free_deg = 65.0\n')
    config = load_config_file(grandchild)
    assert (config.algo, config.steps) == ("ppo", 300)
    assert config.reward_weights == {"planar": 5.0, "torque": 0.5}
    assert (config.env.target_speed_mps, config.env.knee_free_deg) == (1.3, 65.0)
    written = tmp_path / "run_config.toml"  # what a run folder keeps: the whole config, no extends
    written.write_text(config.to_toml())
    assert "extends" not in written.read_text() and load_config_file(written) == config


@pytest.mark.parametrize("files, message", [
    ({"a.toml": 'extends = "a.toml"\n'}, "makes a loop"),
    ({"a.toml": 'extends = "b.toml"\n', "b.toml": 'extends = "a.toml"\n'}, "makes a loop"),
    ({"a.toml": 'extends = "gone.toml"\n'}, r"gone.toml: no such config file; check the path \(named by extends"),
    ({"a.toml": "extends = 3\n"}, "extends must name a config file"),
    ({"a.toml": 'extends = "b.toml"\n', "b.toml": "stepz = 3\n"}, "unknown config key"),
])
def test_bad_extends(tmp_path, files, message):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    with pytest.raises(InputError, match=message):
        load_config_file(tmp_path / "a.toml")


def test_help_documents_every_field():
    keys = {row[0] for row in help_table()}
    config = TrainConfig()
    for item in dataclasses.fields(config):
        value = getattr(config, item.name)
        if dataclasses.is_dataclass(value):
            assert {f"{item.name}.{f.name}" for f in dataclasses.fields(value)} <= keys
        else:
            assert item.name in keys
    assert all(text for _, _, text in help_table())


def test_a_reinforce_table_of_planargait_0_2_keeps_the_settings_it_was_trained_with():
    from planargait.learn.config import LEGACY_REINFORCE, REINFORCE_FIELDS_0_2, ReinforceConfig, config_from_dict

    written_by_0_2 = {key: value for key, value in dataclasses.asdict(ReinforceConfig()).items()
                      if key in REINFORCE_FIELDS_0_2}
    written_by_0_2.update(gamma=0.99, log_std_min=-5.0, log_std_max=0.5)
    old = config_from_dict({"algo": "reinforce", "reinforce": written_by_0_2}).reinforce
    assert {key: getattr(old, key) for key in LEGACY_REINFORCE} == LEGACY_REINFORCE
    # A table that sets only some fields (a user's file) gets the current defaults for the rest.
    partial = config_from_dict({"algo": "reinforce", "reinforce": {"gamma": 0.99}}).reinforce
    assert partial.gamma == 0.99 and partial.mean_squash == "tanh" and partial.bootstrap_truncation


def test_the_shipped_reinforce_walkers_act_as_they_were_trained():
    from planargait.learn.policy import load_policy

    for name in ("proposed-reinforce", "comparative-reinforce"):
        policy = load_policy(name)
        settings = policy.config.reinforce
        assert (settings.mean_squash, settings.log_std_bound, settings.normalize_obs) == ("tanh", "tanh", True)
        # A squashed mean never leaves the action bound, however far the observation is from the data.
        obs = np.random.default_rng(0).normal(scale=50.0, size=(64, policy.obs_dim))
        mean, _ = policy._actor(policy._normalize(obs))
        assert np.abs(mean).max() <= 1.0 and policy.obs_stats is not None


def test_walker_settings_have_one_source_and_optional_ones_clear():
    config = apply_overrides(TrainConfig(), ["env.target_speed_mps=1.3", "env.walk_target=[5, 0]"])
    assert config.env.target_speed_mps == 1.3 and config.env.walk_target == (5.0, 0.0)
    assert apply_overrides(config, ["env.target_speed_mps=none"]).env.target_speed_mps is None
    # Unset optional settings are left out of the TOML (it has no null) and come back unset.
    text = TrainConfig().to_toml()
    assert "target_speed_mps" not in text and "control_dt = 0.0165" in text
    assert config_from_dict({"env": {"min_hold_steps": 2}}).env == WalkerConfig(min_hold_steps=2)
    # The run's readers take the walker's own defaults: nothing guesses them.
    rows = {key: default for key, default, _ in help_table()}
    assert rows["env.min_hold_steps"] == "3" and rows["env.target_speed_mps"] == "none"


def test_walker_env_and_config_agree_on_every_setting():
    import inspect

    from planargait.sim.walker import WalkerEnv

    env = WalkerEnv(reward="proposed", config=WalkerConfig(control_dt=0.02), min_hold_steps=1)
    assert env.config == WalkerConfig(control_dt=0.02, min_hold_steps=1) and env.dt == 0.02
    assert set(inspect.signature(WalkerEnv.__init__).parameters) == {
        "self", "reward", "reward_weights", "config", "render_mode", "width", "height", "camera_distance", "settings"}
    with pytest.raises(InputError, match="unknown WalkerEnv argument 'min_hold'"):
        WalkerEnv(min_hold=1)


SHIPPED_CONFIGS = sorted((Path(__file__).resolve().parents[2] / "configs").glob("*.toml"))


@pytest.mark.parametrize("path", SHIPPED_CONFIGS, ids=[p.name for p in SHIPPED_CONFIGS])
def test_every_shipped_config_loads(path):
    assert SHIPPED_CONFIGS and load_config_file(path).validate()


def test_overrides_leave_the_given_config_as_it_was():
    config = TrainConfig()
    changed = apply_overrides(config, ["seed=7", "ppo.gamma=0.9"])
    assert (changed.seed, changed.ppo.gamma) == (7, 0.9) and (config.seed, config.ppo.gamma) == (0, TrainConfig().ppo.gamma)
    with pytest.raises(InputError):
        apply_overrides(config, ["seed=3", "ppo.nope=1"])
    assert config.seed == 0
