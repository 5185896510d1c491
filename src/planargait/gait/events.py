"""Gait events (SPEC 2.2) and gait cycles.

From simulated contact: a touchdown (foot contact begins) is classified by where
along the foot the contact points lie, ``s`` in [0, 1] from heel (0) to toe (1):

=================  =====================================================
heel strike        touchdown with every contact point at s <= 1/3
flat-foot strike   touchdown with contact points at both ends (s_min <= 1/3, s_max >= 2/3)
toe strike         touchdown with every contact point at s >= 2/3
mid-foot strike    any other touchdown (contacts only in the middle third)
toe off            liftoff whose last contact points all lie at s >= 2/3
=================  =====================================================

Contact is debounced: a change of contact state counts only once the new state
has held for ``min_hold_steps`` control steps (default 3 = 50 ms), because the
simulated foot chatters around landing. An event is dated at the first step of
the new state; its contact location is that of its first step (touchdown) or of
the last step in contact (liftoff).

From marker data, the Zeni et al. (2008) method: heel strike at each maximum of
the forward heel-to-sacrum distance, toe off at each minimum of the forward
toe-to-sacrum distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

HEEL_MAX_S = 1.0 / 3.0
TOE_MIN_S = 2.0 / 3.0
DEFAULT_MIN_HOLD_STEPS = 3

STRIKE_KINDS = ("heel", "flat", "toe", "mid")


def classify_strike(s_min: np.ndarray, s_max: np.ndarray) -> np.ndarray:
    """Kind of touchdown from the contact span along the foot.

    Returns an array of strings from ``STRIKE_KINDS`` (``""`` where s is NaN).
    """
    s_min = np.asarray(s_min, dtype=float)
    s_max = np.asarray(s_max, dtype=float)
    kinds = np.full(np.broadcast(s_min, s_max).shape, "mid", dtype="<U4")
    kinds[(s_min <= HEEL_MAX_S) & (s_max >= TOE_MIN_S)] = "flat"
    kinds[s_max <= HEEL_MAX_S] = "heel"
    kinds[s_min >= TOE_MIN_S] = "toe"
    kinds[~(np.isfinite(s_min) & np.isfinite(s_max))] = ""
    return kinds


def debounce_contact(contact: np.ndarray, min_hold_steps: int = DEFAULT_MIN_HOLD_STEPS) -> np.ndarray:
    """Debounced contact state along the first axis of ``contact`` (T, ...).

    The state starts at ``contact[0]`` and changes at step t only when the new
    value holds over ``contact[t : t + min_hold_steps]``. Equivalent to running
    :class:`StreamingContactEvents` and back-dating each change to its first step.
    """
    raw = np.asarray(contact, dtype=bool)
    hold = max(int(min_hold_steps), 1)
    steps = raw.shape[0]
    if steps == 0 or hold == 1:
        return raw.copy()
    # held[t]: contact[t : t + hold] all equal (windows past the end never hold).
    on = _all_window(raw, hold)
    off = _all_window(~raw, hold)
    marker = on | off
    index = np.where(marker, np.arange(steps).reshape((-1,) + (1,) * (raw.ndim - 1)), -1)
    last_marker = np.maximum.accumulate(index, axis=0)
    state = np.take_along_axis(raw, np.maximum(last_marker, 0), axis=0)
    return np.where(last_marker >= 0, state, raw[0])


def _all_window(values: np.ndarray, width: int) -> np.ndarray:
    """``out[t] = values[t : t + width].all()``, False where the window runs past the end."""
    steps = values.shape[0]
    counts = np.cumsum(values, axis=0, dtype=np.int64)
    counts = np.concatenate([np.zeros((1,) + values.shape[1:], dtype=np.int64), counts])
    out = np.zeros(values.shape, dtype=bool)
    if steps >= width:
        out[: steps - width + 1] = (counts[width:] - counts[:-width]) == width
    return out


@dataclass
class ContactEvents:
    """Per-step events of T steps and L legs; every array is ``(T, L)``."""

    contact: np.ndarray
    touchdown: np.ndarray
    liftoff: np.ndarray
    heel_strike: np.ndarray
    flat_foot_strike: np.ndarray
    toe_strike: np.ndarray
    toe_off: np.ndarray
    strike_s_min: np.ndarray = field(repr=False, default=None)
    strike_s_max: np.ndarray = field(repr=False, default=None)


def detect_contact_events(
    contact: np.ndarray,
    s_min: np.ndarray,
    s_max: np.ndarray,
    min_hold_steps: int = DEFAULT_MIN_HOLD_STEPS,
) -> ContactEvents:
    """Touchdowns, liftoffs and their kinds from per-step contact, ``(T, L)`` each.

    Args:
        contact: raw foot-ground contact flags.
        s_min, s_max: smallest and largest contact location along the foot
            (0 = heel end, 1 = toe end); NaN where there is no contact.
        min_hold_steps: debounce length (1 = no debouncing).
    """
    raw = np.asarray(contact, dtype=bool)
    s_min = np.asarray(s_min, dtype=float)
    s_max = np.asarray(s_max, dtype=float)
    state = debounce_contact(raw, min_hold_steps)
    previous = np.concatenate([state[:1], state[:-1]], axis=0)
    touchdown = state & ~previous
    liftoff = ~state & previous
    kinds = classify_strike(s_min, s_max)
    # A liftoff's location is that of the step before it (the last in contact).
    last_s_min = np.concatenate([s_min[:1], s_min[:-1]], axis=0)
    return ContactEvents(
        contact=state,
        touchdown=touchdown,
        liftoff=liftoff,
        heel_strike=touchdown & (kinds == "heel"),
        flat_foot_strike=touchdown & (kinds == "flat"),
        toe_strike=touchdown & (kinds == "toe"),
        toe_off=liftoff & (last_s_min >= TOE_MIN_S),
        strike_s_min=np.where(touchdown, s_min, np.nan),
        strike_s_max=np.where(touchdown, s_max, np.nan),
    )


@dataclass(frozen=True)
class LegEvent:
    """One confirmed event of one leg, reported ``delay_steps`` after it happened."""

    leg: int
    kind: str  # "touchdown" or "liftoff"
    strike: str  # for touchdowns: one of STRIKE_KINDS; for liftoffs: "toe" or ""
    delay_steps: int
    s_min: float
    s_max: float

    @property
    def heel_strike(self) -> bool:
        return self.kind == "touchdown" and self.strike == "heel"

    @property
    def toe_off(self) -> bool:
        return self.kind == "liftoff" and self.strike == "toe"


class StreamingContactEvents:
    """Online version of :func:`detect_contact_events`, one step at a time.

    For an environment: call :meth:`update` every control step with the raw
    contact and contact span of each leg; it returns the events confirmed at that
    step, each with ``delay_steps`` (= ``min_hold_steps - 1``) telling how many
    steps ago it happened. The events equal those of the offline function.
    """

    def __init__(self, n_legs: int = 2, min_hold_steps: int = DEFAULT_MIN_HOLD_STEPS) -> None:
        self.n_legs = n_legs
        self.min_hold_steps = max(int(min_hold_steps), 1)
        self.reset()

    def reset(self) -> None:
        # Plain Python lists: this runs every control step on two legs, where numpy's
        # per-call overhead would cost more than the work.
        self._state: list[bool] | None = None
        self._run = [0] * self.n_legs
        self._pending_span = [(math.nan, math.nan)] * self.n_legs
        self._previous_span = [(math.nan, math.nan)] * self.n_legs

    @property
    def contact(self) -> np.ndarray | None:
        """The debounced contact state (None before the first update)."""
        return None if self._state is None else np.array(self._state, dtype=bool)

    def update(self, contact, s_min, s_max) -> list[LegEvent]:
        raw = [bool(c) for c in contact]
        span = [(float(lo), float(hi)) for lo, hi in zip(s_min, s_max)]
        if self._state is None:
            self._state = list(raw)
        events: list[LegEvent] = []
        for leg in range(self.n_legs):
            if raw[leg] == self._state[leg]:
                self._run[leg] = 0
                continue
            if self._run[leg] == 0:
                # Touchdown: this step's span; liftoff: the last step in contact.
                self._pending_span[leg] = span[leg] if raw[leg] else self._previous_span[leg]
            self._run[leg] += 1
            if self._run[leg] >= self.min_hold_steps:
                events.append(self._confirm(leg, raw[leg]))
        self._previous_span = span
        return events

    def _confirm(self, leg: int, touchdown: bool) -> LegEvent:
        self._state[leg] = touchdown
        self._run[leg] = 0
        s_lo, s_hi = self._pending_span[leg]
        if touchdown:
            strike = _strike_kind(s_lo, s_hi)
        else:
            strike = "toe" if s_lo >= TOE_MIN_S else ""
        return LegEvent(
            leg=leg,
            kind="touchdown" if touchdown else "liftoff",
            strike=strike,
            delay_steps=self.min_hold_steps - 1,
            s_min=s_lo,
            s_max=s_hi,
        )


def _strike_kind(s_min: float, s_max: float) -> str:
    """Scalar :func:`classify_strike` (same rules, same order of precedence)."""
    if not (math.isfinite(s_min) and math.isfinite(s_max)):
        return ""
    if s_min >= TOE_MIN_S:
        return "toe"
    if s_max <= HEEL_MAX_S:
        return "heel"
    if s_min <= HEEL_MAX_S and s_max >= TOE_MIN_S:
        return "flat"
    return "mid"


def zeni_events(
    heel_forward_m: np.ndarray,
    toe_forward_m: np.ndarray,
    sacrum_forward_m: np.ndarray,
    rate_hz: float,
    min_stride_s: float = 0.5,
    min_prominence: float = 0.2,
) -> tuple[np.ndarray, np.ndarray]:
    """Heel strikes and toe offs of one leg from marker data (Zeni et al. 2008).

    Args:
        heel_forward_m, toe_forward_m, sacrum_forward_m: ``(T,)`` forward
            coordinates of the heel, toe and sacrum markers; NaN gaps allowed.
        rate_hz: sampling rate.
        min_stride_s: shortest time between two events of the same kind.
        min_prominence: a peak must stand out by this share of the signal's range.

    Returns:
        ``(heel_strike, toe_off)``, boolean ``(T,)`` arrays. Peaks at the ends of
        the record are not events (they may be cut off).
    """
    heel = _fill_nan(np.asarray(heel_forward_m, float) - np.asarray(sacrum_forward_m, float))
    toe = _fill_nan(np.asarray(toe_forward_m, float) - np.asarray(sacrum_forward_m, float))
    distance = max(int(round(min_stride_s * rate_hz)), 1)
    heel_strike = np.zeros(heel.shape[0], dtype=bool)
    toe_off = np.zeros(toe.shape[0], dtype=bool)
    heel_strike[_peaks(heel, distance, min_prominence)] = True
    toe_off[_peaks(-toe, distance, min_prominence)] = True
    return heel_strike, toe_off


def _peaks(signal: np.ndarray, distance: int, min_prominence: float) -> np.ndarray:
    if not np.isfinite(signal).any():
        return np.array([], dtype=int)
    span = float(np.nanmax(signal) - np.nanmin(signal))
    if span <= 0:
        return np.array([], dtype=int)
    import scipy.signal  # here: importing scipy.signal takes about a second, and only marker data needs it

    peaks, _ = scipy.signal.find_peaks(signal, distance=distance, prominence=min_prominence * span)
    return peaks


def _fill_nan(signal: np.ndarray) -> np.ndarray:
    """Linear interpolation over NaN samples (ends held); all-NaN stays NaN."""
    finite = np.isfinite(signal)
    if finite.all() or not finite.any():
        return signal
    index = np.arange(signal.shape[0])
    return np.interp(index, index[finite], signal[finite])


def cycles_from_strikes(strikes: np.ndarray) -> list[tuple[int, int]]:
    """Complete cycles ``(start, end)`` between consecutive True steps, end exclusive."""
    steps = np.flatnonzero(np.asarray(strikes, dtype=bool))
    return [(int(a), int(b)) for a, b in zip(steps[:-1], steps[1:])]
