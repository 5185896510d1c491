"""Per-leg buffers of elevation angles for the planar rewards (SPEC 1.3).

The environment calls :meth:`PlanarAccumulator.append` once per control step
with both legs' angles, and :meth:`PlanarAccumulator.close_cycle` when a leg's
heel lands; that fits the leg's buffer, returns the reward, and clears it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planargait.errors import unknown_name
from planargait.gait.kinematics import angle_between_normals_deg
from planargait.gait.pca import pca
from planargait.gait.plane import check_angle_unit, eps_in_unit, fit_plane, planar_reward
from planargait.errors import DegenerateDataError

MEASURES = ("eps", "pv3", "u3")


@dataclass(frozen=True)
class CycleScore:
    """What :meth:`PlanarAccumulator.close_cycle` measured on one buffer.

    ``eps`` is in the accumulator's unit squared; ``pv3`` in percent. A measure
    that was not computed, or a buffer shorter than the minimum, gives NaN.
    """

    reward: float
    n: int
    eps: float = float("nan")
    pv3: float = float("nan")
    u3_angle_deg: float = float("nan")


class PlanarAccumulator:
    """Buffers of (thigh, shank, foot) elevation angles, one per leg.

    Args:
        n_legs: number of legs (2 for the walker).
        measure: ``"eps"`` (the paper: least-squares plane by LU, r_planar of the
            residual), ``"pv3"`` (ablation: ``k_planar * (1 - PV3 / 100)``) or
            ``"u3"`` (the plane's orientation: ``-k_planar * angle(u3, reference_u3) / 90``,
            the angle in degrees between the cycle's plane normal and the reference's).
        reference_u3: the plane normal that ``"u3"`` asks for (the human one).
        unit: unit of eps for r_planar, ``"rad"`` (default, the simulator's) or
            ``"deg"``. Angles are always appended in degrees.
        k_planar: reward weight (paper: 3.0).
        min_samples: buffers with fewer samples pay nothing (three points always
            lie on a plane); default 10.
        capacity: initial buffer length in samples; buffers grow as needed.
    """

    def __init__(
        self,
        n_legs: int = 2,
        measure: str = "eps",
        unit: str = "rad",
        k_planar: float = 3.0,
        min_samples: int = 10,
        capacity: int = 1024,
        reference_u3: np.ndarray | None = None,
    ) -> None:
        if measure not in MEASURES:
            raise unknown_name("planar measure", measure, MEASURES)
        self.measure = measure
        if measure == "u3" and reference_u3 is None:
            raise ValueError("measure u3 needs reference_u3")
        self.reference_u3 = None if reference_u3 is None else np.asarray(reference_u3, dtype=float)
        self.unit = check_angle_unit(unit)
        self.k_planar = float(k_planar)
        self.min_samples = max(int(min_samples), 3)
        # One buffer for all legs, appended at one position; each leg's cycle
        # starts at its own index. Appending is then a single row write.
        self._buffer = np.empty((max(int(capacity), self.min_samples), n_legs, 3))
        self._position = 0
        self._start = np.zeros(n_legs, dtype=int)

    def __len__(self) -> int:
        return int(self._position - self._start.min())

    def count(self, leg: int) -> int:
        """Samples now in ``leg``'s buffer."""
        return int(self._position - self._start[leg])

    def samples(self, leg: int) -> np.ndarray:
        """A copy of ``leg``'s buffer, ``(n, 3)`` degrees."""
        return self._buffer[self._start[leg] : self._position, leg].copy()

    def reset(self) -> None:
        """Empty every buffer (at the start of an episode)."""
        self._position = 0
        self._start[:] = 0

    def append(self, angles_deg: np.ndarray) -> None:
        """Append one control step of angles, ``(n_legs, 3)`` in degrees."""
        if self._position == self._buffer.shape[0]:
            self._make_room()
        self._buffer[self._position] = angles_deg
        self._position += 1

    def close_cycle(self, leg: int, keep_last: int = 0) -> CycleScore:
        """Score ``leg``'s buffer at its heel strike and clear it.

        Args:
            leg: 0 = left, 1 = right.
            keep_last: the newest samples that belong to the next cycle (for a
                heel strike confirmed ``keep_last`` steps after it happened, as
                with a debounced contact); they stay in the buffer.
        """
        keep = min(max(int(keep_last), 0), self.count(leg))
        end = self._position - keep
        score = self._score(self._buffer[self._start[leg] : end, leg])
        self._start[leg] = end
        return score

    def _score(self, samples: np.ndarray) -> CycleScore:
        n = samples.shape[0]
        if n < self.min_samples:
            return CycleScore(reward=0.0, n=n)
        try:
            if self.measure == "eps":
                eps = eps_in_unit(fit_plane(samples).eps, self.unit)
                return CycleScore(reward=float(planar_reward(eps, self.k_planar)), n=n, eps=eps)
            result = pca(samples)
        except DegenerateDataError:
            return CycleScore(reward=0.0, n=n)
        pv3 = float(result.pv[2])
        if self.measure == "u3":
            angle = angle_between_normals_deg(result.u3, self.reference_u3)
            return CycleScore(reward=-self.k_planar * angle / 90.0, n=n, pv3=pv3, u3_angle_deg=angle)
        return CycleScore(reward=self.k_planar * (1.0 - pv3 / 100.0), n=n, pv3=pv3)

    def _make_room(self) -> None:
        """Drop rows no leg needs any more; double the buffer if every row is needed."""
        oldest = int(self._start.min())
        live = self._buffer[oldest : self._position]
        if oldest == 0:
            self._buffer = np.concatenate([self._buffer, np.empty_like(self._buffer)])
        self._buffer[: live.shape[0]] = live.copy()
        self._position -= oldest
        self._start -= oldest
