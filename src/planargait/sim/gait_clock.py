"""The gait clock's phase locking: a clock that takes up part of the walker's own timing at each touchdown.

A fixed clock (``clock_coupling = 0``) turns at its cadence whatever the robot does. A walker whose
own rhythm drifts from it meets a phase error it never met in training, and falls there (clock4 s2:
touchdowns at leg phase 0.82-0.97 that drifted past 0, then a fall, in 9 of 20 held-out episodes).
With coupling k, each touchdown moves the clock by k times its error, as an adaptive oscillator
entrains to the limb it drives: k = 1 resets the clock at every touchdown.
"""

from __future__ import annotations

from collections.abc import Iterable

RIGHT_LEG_LAG = 0.5  # the right leg's phase is half a cycle behind the left's


def wrapped(phase: float) -> float:
    """A phase difference folded into [-0.5, 0.5)."""
    return (phase + 0.5) % 1.0 - 0.5


def phase_after_touchdowns(phase: float, touchdowns: Iterable, cycles_per_step: float, coupling: float) -> float:
    """The clock's phase (the left leg's, 0..1) after this step's confirmed touchdowns.

    Each touchdown of leg l, confirmed ``delay_steps`` after it happened, was due at leg phase 0;
    its error is its leg's phase at the touchdown, folded into [-0.5, 0.5), and the clock moves by
    ``coupling`` times it, so that the touchdown lands nearer its scheduled time.
    """
    for event in touchdowns:
        leg_phase = phase - RIGHT_LEG_LAG * event.leg - event.delay_steps * cycles_per_step
        phase = (phase - coupling * wrapped(leg_phase)) % 1.0
    return phase
