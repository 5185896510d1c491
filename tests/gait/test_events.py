import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planargait.gait.events import (
    StreamingContactEvents,
    classify_strike,
    cycles_from_strikes,
    debounce_contact,
    detect_contact_events,
    zeni_events,
)


def _landing(span_at_touchdown, steps=20, land=5, leave=14, last_span=(0.8, 1.0)):
    """One leg: air, a touchdown at `land` with the given contact span, stance, liftoff at `leave`."""
    contact = np.zeros((steps, 1), dtype=bool)
    contact[land:leave] = True
    s_min = np.full((steps, 1), np.nan)
    s_max = np.full((steps, 1), np.nan)
    s_min[land:leave], s_max[land:leave] = 0.0, 1.0
    s_min[land], s_max[land] = span_at_touchdown
    s_min[leave - 1], s_max[leave - 1] = last_span
    return contact, s_min, s_max


@pytest.mark.parametrize(
    "span, kind",
    [((0.0, 0.1), "heel_strike"), ((0.0, 1.0), "flat_foot_strike"), ((0.8, 1.0), "toe_strike")],
)
def test_landing_kinds(span, kind):
    events = detect_contact_events(*_landing(span))
    assert np.flatnonzero(events.touchdown[:, 0]).tolist() == [5]
    assert np.flatnonzero(events.liftoff[:, 0]).tolist() == [14]
    for name in ("heel_strike", "flat_foot_strike", "toe_strike"):
        assert getattr(events, name).sum() == (1 if name == kind else 0)
    assert events.toe_off[14, 0]


def test_heel_liftoff_is_not_a_toe_off():
    events = detect_contact_events(*_landing((0.0, 0.1), last_span=(0.0, 0.3)))
    assert events.liftoff.sum() == 1 and events.toe_off.sum() == 0


def test_classify_boundaries_and_midfoot():
    kinds = classify_strike(
        np.array([0.0, 0.0, 2 / 3, 0.4, 0.5, np.nan]), np.array([1 / 3, 2 / 3, 1.0, 0.6, 0.9, np.nan])
    )
    assert kinds.tolist() == ["heel", "flat", "toe", "mid", "mid", ""]


def test_chatter_is_debounced():
    contact, s_min, s_max = _landing((0.0, 0.1), steps=40, land=5, leave=25)
    contact[8] = False  # one-step flicker during stance
    contact[30] = True  # one-step flicker in the air
    events = detect_contact_events(contact, s_min, s_max, min_hold_steps=3)
    assert events.touchdown.sum() == 1 and events.liftoff.sum() == 1
    assert events.heel_strike[5, 0]
    raw = detect_contact_events(contact, s_min, s_max, min_hold_steps=1)
    assert raw.touchdown.sum() == 3 and raw.liftoff.sum() == 3


def test_short_stance_below_the_hold_is_ignored():
    contact = np.array([0, 0, 1, 1, 0, 0, 0, 0], dtype=bool)[:, None]
    assert not debounce_contact(contact, 3).any()
    assert debounce_contact(contact, 2)[2:4, 0].all()


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.booleans(), min_size=1, max_size=60),
    st.lists(st.booleans(), min_size=1, max_size=60),
    st.integers(1, 5),
)
def test_streaming_equals_offline(left, right, hold):
    steps = min(len(left), len(right))
    contact = np.array([left[:steps], right[:steps]]).T
    rng = np.random.default_rng(steps)
    s_min = np.where(contact, rng.uniform(0, 1, contact.shape), np.nan)
    s_max = np.where(contact, np.maximum(s_min, rng.uniform(0, 1, contact.shape)), np.nan)
    offline = detect_contact_events(contact, s_min, s_max, hold)
    stream = StreamingContactEvents(n_legs=2, min_hold_steps=hold)
    found = {"touchdown": [], "liftoff": [], "heel": [], "toe_off": []}
    for t in range(steps):
        for event in stream.update(contact[t], s_min[t], s_max[t]):
            when = (t - event.delay_steps, event.leg)
            found[event.kind].append(when)
            if event.heel_strike:
                found["heel"].append(when)
            if event.toe_off:
                found["toe_off"].append(when)
    for name, array in (("touchdown", offline.touchdown), ("liftoff", offline.liftoff),
                        ("heel", offline.heel_strike), ("toe_off", offline.toe_off)):
        assert sorted(found[name]) == sorted(map(tuple, np.argwhere(array).tolist())), name


def test_cycles_from_strikes():
    strikes = np.zeros(20, dtype=bool)
    strikes[[2, 9, 15]] = True
    assert cycles_from_strikes(strikes) == [(2, 9), (9, 15)]
    assert cycles_from_strikes(np.zeros(5, bool)) == []


def test_zeni_on_a_synthetic_walk():
    rate = 100.0
    t = np.arange(0, 5, 1 / rate)
    sacrum = 1.2 * t
    heel = sacrum + 0.3 * np.cos(2 * np.pi * t / 1.0)  # maxima at t = 1, 2, 3, 4
    toe = sacrum + 0.2 + 0.3 * np.cos(2 * np.pi * (t - 0.6) / 1.0)  # minima at t = 0.1, 1.1, ...
    strikes, offs = zeni_events(heel, toe, sacrum, rate)
    np.testing.assert_allclose(t[strikes], [1, 2, 3, 4], atol=0.011)
    np.testing.assert_allclose(t[offs], [1.1, 2.1, 3.1, 4.1], atol=0.011)
    heel_gappy = heel.copy()
    heel_gappy[225:235] = np.nan  # a 10-sample gap between two strikes
    strikes_gappy, _ = zeni_events(heel_gappy, toe, sacrum, rate)
    np.testing.assert_allclose(t[strikes_gappy], [1, 2, 3, 4], atol=0.011)


@settings(max_examples=200, deadline=None)
@given(st.floats(0, 1), st.floats(0, 1))
def test_scalar_and_vector_strike_kinds_agree(a, b):
    from planargait.gait.events import _strike_kind

    lo, hi = min(a, b), max(a, b)
    assert _strike_kind(lo, hi) == str(classify_strike(lo, hi))
