"""Claims across seeds: effect, bootstrap interval, rank test and verdict, on known answers."""

import math

import pytest

from planargait.evaluate.claims import CLAIMS, Claim, claims_table, markdown
from planargait.evaluate.claims import evaluate_claim as check_claim

GREATER = Claim("x", "A raises x", "x", lambda s: s["x"], "a", "b", "greater")
SAME = Claim("x", "A leaves x alone", "x", lambda s: s["x"], "a", "b", "equal", margin=0.1)


def test_a_clear_effect_holds_and_its_opposite_fails():
    result = check_claim(GREATER, [0.9, 0.95, 0.92, 0.97, 0.93], [0.5, 0.55, 0.6, 0.52, 0.58])
    assert result.verdict == "holds" and result.effect == pytest.approx(0.384)
    assert 0.3 < result.low < result.effect < result.high < 0.45
    assert result.p_value == pytest.approx(1 / 252, rel=1e-6)  # all 5 above all 5: 1 / C(10, 5), one-sided
    assert check_claim(GREATER, [0.5, 0.55, 0.6, 0.52, 0.58], [0.9, 0.95, 0.92, 0.97, 0.93]).verdict == "fails"


def test_overlapping_seeds_are_open_with_the_seeds_that_would_settle_it():
    result = check_claim(GREATER, [0.6, 0.9, 0.7], [0.5, 0.8, 0.75])
    assert result.verdict == "open" and result.low < 0 < result.high
    half = (result.high - result.low) / 2
    centre = (result.high + result.low) / 2
    assert result.seeds_to_settle == math.ceil(3 * (half / abs(centre)) ** 2) and result.seeds_to_settle > 3


def test_no_effect_holds_inside_the_margin_and_fails_outside_zero():
    assert check_claim(SAME, [0.80, 0.81, 0.79, 0.80], [0.80, 0.79, 0.81, 0.80]).verdict == "holds"
    assert check_claim(SAME, [0.9, 0.92, 0.91, 0.93], [0.5, 0.52, 0.51, 0.5]).verdict == "fails"


def test_one_seed_is_an_anecdote():
    result = check_claim(GREATER, [0.9], [0.5, 0.6])
    assert result.verdict == "open" and result.low is None and result.p_value is None


def test_the_paper_claims_on_summaries():
    def summary(heel, pv3, pv1_diff):
        leg = {"heel_strike_ratio": heel, "pv": [80.0, 20.0 - pv3, pv3]}
        return {"legs": {"left": leg, "right": leg}, "symmetry": {"pv1_diff": pv1_diff}}

    groups = {"proposed": [summary(0.95 + 0.01 * i, 1.0, 2.0 + i) for i in range(5)],
              "comparative": [summary(0.6 + 0.01 * i, 3.0, 13.0 + i) for i in range(5)],
              "humanlike": [summary(0.99, 3.0 + 0.1 * i, 1.0) for i in range(5)],
              "humanlike_no_planar": [summary(0.99, 1.0 + 0.1 * i, 1.0) for i in range(5)],
              "kinematics": [summary(0.99, 1.0 + 0.1 * i, 1.0) for i in range(5)],
              "kinematics_no_planar": [summary(0.99, 2.0 + 0.1 * i, 1.0) for i in range(5)]}
    results = {r.claim.name: r for r in claims_table(groups)}
    assert {name: results[name].verdict for name in ("heel_strike", "pv3", "pv1_symmetry")} == dict.fromkeys(
        ("heel_strike", "pv3", "pv1_symmetry"), "holds")
    assert results["rad_is_heel_bonus"].verdict == "open"  # no heel_bonus seeds
    assert results["humanlike_planar_pv3"].verdict == "fails"  # the planar term's condition has the more PV3
    assert results["kinematics_planar_pv3"].verdict == "holds"  # 1 point less PV3 with the planar term
    assert len(CLAIMS) == 8 and markdown(list(results.values())).count("\n") == 9
