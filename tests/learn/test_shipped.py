"""The walkers shipped with the package: loadable by name, and their gait.json reproducible."""

import json

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.learn import load_policy
from planargait.learn.shipped import shipped_names, shipped_root

NAMES = shipped_names()


def test_unknown_names_list_the_shipped_walkers():
    with pytest.raises(InputError, match="shipped walker"):
        load_policy("walking-robot")


@pytest.mark.parametrize("name", NAMES)
def test_each_shipped_walker_loads_by_name(name):
    import planargait

    policy = planargait.load_policy(name)
    assert policy.obs_dim == 22 and policy.act(np.zeros(22)).shape == (6,)
    preset, algo = name.rsplit("-", 1)
    assert policy.config.preset == preset and policy.algo == algo
    for file in ("config.toml", "metrics.csv", "gait.json", "evaluation.json"):
        assert (shipped_root() / name / file).is_file()


@pytest.mark.parametrize("name", NAMES)
def test_shipped_evaluation_reproduces_the_shipped_gait_json(name, tmp_path):
    from planargait.evaluate import evaluate

    shipped = json.loads((shipped_root() / name / "gait.json").read_text())
    result = evaluate(name, out=tmp_path / "e", episodes=shipped["episodes"], seed=shipped["seeds"][0], figures=False)
    again = result.summary
    for key in ("steps", "speed_mps", "duty_factor", "distance_m"):
        assert again[key] == pytest.approx(shipped[key], rel=1e-3, abs=1e-6), key
    for leg in ("left", "right"):
        np.testing.assert_allclose(again["legs"][leg]["pv"], shipped["legs"][leg]["pv"], rtol=1e-3, atol=1e-6)
        assert again["legs"][leg]["heel_strike_ratio"] == pytest.approx(shipped["legs"][leg]["heel_strike_ratio"])


def test_at_least_the_proposed_walker_ships():
    assert any(name.startswith("proposed-") for name in NAMES)
