"""The walkers shipped with the package: loadable by name, and their gait.json reproducible."""

import json

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.learn import load_policy
from planargait.learn.shipped import shipped_names, shipped_root

NAMES = shipped_names()


def test_every_walker_ships_as_data():
    assert set(NAMES) == {"humanlike-ppo", "proposed-ppo", "comparative-ppo", "proposed-reinforce",
                          "comparative-reinforce"}
    assert not list(shipped_root().rglob("*.pt")) and not list(shipped_root().rglob("*.pkl"))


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
    for file in ("config.toml", "metrics.csv", "gait.json", "evaluation.json", "episodes.csv"):
        assert (shipped_root() / name / file).is_file()


@pytest.mark.parametrize("name", NAMES)
def test_shipped_first_episode_reproduces_its_shipped_row(name, tmp_path):
    import csv

    from planargait.pipelines import evaluate

    with open(shipped_root() / name / "episodes.csv", newline="") as handle:
        shipped = next(csv.DictReader(handle))
    result = evaluate(name, out=tmp_path / "e", episodes=1, seed=int(shipped["seed"]), figures=False)
    with open(result.out / "episodes.csv", newline="") as handle:
        again = next(csv.DictReader(handle))
    assert again["steps"] == shipped["steps"] and again["fell"] == shipped["fell"]
    # The rows were written on another CPU. NumPy's and OpenBLAS's kernels round by the CPU's
    # instruction set (AVX-512 against AVX2), and a walker is chaotic: on an AVX2 VM (2026-12-17) the
    # same episodes kept their steps and falls but moved by up to 2.4 % in speed, 0.27 points in PV3
    # and 0.12 in an event ratio. The tolerances are about twice that spread.
    tolerances = {"speed_mps": dict(rel=0.05), "duty_factor": dict(abs=0.03), "pv3_left": dict(abs=0.6),
                  "pv3_right": dict(abs=0.6), "heel_strike_ratio_left": dict(abs=0.25),
                  "heel_strike_ratio_right": dict(abs=0.25), "toe_off_ratio_left": dict(abs=0.25),
                  "toe_off_ratio_right": dict(abs=0.25)}
    for key, tolerance in tolerances.items():
        if shipped[key] in ("", "nan"):
            continue
        assert float(again[key]) == pytest.approx(float(shipped[key]), **tolerance), key


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_shipped_evaluation_reproduces_the_shipped_gait_json(name, tmp_path):
    from planargait.pipelines import evaluate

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
