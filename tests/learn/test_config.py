import dataclasses

import pytest

from planargait.errors import InputError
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
    assert config.env == {"min_hold_steps": 1} and config.reward_weights == {"planar": 5}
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
        ("reinforce=3", "table of settings"),
        ("gamma", "KEY=VALUE"),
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
