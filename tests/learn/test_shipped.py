"""The walkers shipped with the package: loadable by name, and their gait.json reproducible."""

import json

import numpy as np
import pytest

from planargait.errors import InputError
from planargait.learn import load_policy
from planargait.learn.shipped import shipped_names, shipped_root

NAMES = shipped_names()


def test_every_walker_ships_as_data():
    assert set(NAMES) == {"humanlike-ppo", "humanlike-kinematic-ppo", "proposed-ppo", "comparative-ppo",
                          "proposed-reinforce", "comparative-reinforce"}
    assert not list(shipped_root().rglob("*.pt")) and not list(shipped_root().rglob("*.pkl"))


def test_unknown_names_list_the_shipped_walkers():
    with pytest.raises(InputError, match="shipped walker"):
        load_policy("walking-robot")


@pytest.mark.parametrize("name", NAMES)
def test_each_shipped_walker_loads_by_name(name):
    import planargait

    policy = planargait.load_policy(name)
    clock = policy.config.env.gait_clock_spm is not None  # the clock's phase adds its sine and cosine
    assert policy.obs_dim == (24 if clock else 22) and policy.act(np.zeros(policy.obs_dim)).shape == (6,)
    preset, algo = name.split("-")[0], name.rsplit("-", 1)[1]  # PRESET[-VARIANT]-ALGO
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
    assert again["steps"] == shipped["steps"]
    # As in the per-episode test above, the shipped numbers came from another CPU. Measured on an AVX2
    # VM (2026-12-17, all 5 walkers, 20 episodes each): the same steps, speed and distance within
    # 0.65 %, duty factor within 1.9 %, PV within 0.98 points and heel strike within 0.085. The
    # tolerances are about twice that.
    for key, tolerance in (("speed_mps", 0.015), ("distance_m", 0.015), ("duty_factor", 0.04)):
        assert again[key] == pytest.approx(shipped[key], rel=tolerance), key
    for leg in ("left", "right"):
        np.testing.assert_allclose(again["legs"][leg]["pv"], shipped["legs"][leg]["pv"], atol=2.0)
        assert again["legs"][leg]["heel_strike_ratio"] == pytest.approx(
            shipped["legs"][leg]["heel_strike_ratio"], abs=0.17)


def test_at_least_the_proposed_walker_ships():
    assert any(name.startswith("proposed-") for name in NAMES)
