"""The paper's least-squares plane and planar-covariation reward (SPEC 1.3).

The plane ``gamma = A alpha + B beta + C`` (thigh alpha, shank beta, foot gamma)
is found from the 3x3 normal equations solved by LU decomposition, as in the
paper; ``eps`` is the mean squared residual of the foot angle, and

    r_planar = k_planar * (1 - eps / 2)   if eps < 1
    r_planar = k_planar * 0.5 / eps       if eps >= 1

which is continuous at eps = 1. The unit of eps (radians squared, the default,
or degrees squared) changes what the reward does: a human cycle has eps of about
0.011 rad^2 = 35-42 deg^2, so in radians the reward is close to k_planar at every
heel strike, while in degrees it is small unless the loop is very flat.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from planargait.errors import DegenerateDataError, unknown_name

ANGLE_UNITS = ("rad", "deg")
DEG2_TO_RAD2 = (np.pi / 180.0) ** 2
MIN_PLANE_SAMPLES = 3


@dataclass(frozen=True)
class PlaneFit:
    """Least-squares plane ``gamma = a * alpha + b * beta + c`` of one point cloud.

    ``eps`` is the mean squared residual of gamma, in the squared unit of the
    input angles; ``n`` is the number of samples fitted.
    """

    a: float
    b: float
    c: float
    eps: float
    n: int

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of the plane in (alpha, beta, gamma), gamma component > 0."""
        normal = np.array([-self.a, -self.b, 1.0])
        return normal / np.linalg.norm(normal)


def fit_plane(angles: np.ndarray) -> PlaneFit:
    """Fit ``gamma = A alpha + B beta + C`` to ``(N, 3)`` angles by LU.

    The normal equations ``M w = v`` with ``M = X^T X``, ``X = [alpha, beta, 1]``
    are solved with ``scipy.linalg.lu_factor``/``lu_solve``. Where ``M`` is
    singular (alpha and beta collinear or constant, which a moving leg never
    produces) the minimum-norm least-squares solution is used instead, so that
    eps is still the true residual.

    Raises:
        DegenerateDataError: fewer than three samples or non-finite angles.
    """
    data = np.asarray(angles, dtype=float)
    if data.ndim != 2 or data.shape[1] != 3:
        raise ValueError(f"angles must have shape (N, 3), got {data.shape}")
    n = data.shape[0]
    if n < MIN_PLANE_SAMPLES:
        raise DegenerateDataError(
            f"a plane needs at least {MIN_PLANE_SAMPLES} samples, got {n}; record a longer trial"
        )
    if not np.isfinite(data).all():
        raise DegenerateDataError("angles contain NaN or Inf; drop or fill the missing samples first")
    design = np.column_stack([data[:, 0], data[:, 1], np.ones(n)])
    gamma = data[:, 2]
    normal_matrix = design.T @ design
    rhs = design.T @ gamma
    coef = _solve_normal_equations(normal_matrix, rhs, design, gamma)
    residual = gamma - design @ coef
    eps = float(residual @ residual / n)
    return PlaneFit(float(coef[0]), float(coef[1]), float(coef[2]), eps, n)


def _solve_normal_equations(
    normal_matrix: np.ndarray, rhs: np.ndarray, design: np.ndarray, gamma: np.ndarray
) -> np.ndarray:
    scale = np.abs(normal_matrix).max()
    with warnings.catch_warnings():
        # A singular matrix is handled below; scipy's warning would only alarm users.
        warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        lu, piv = scipy.linalg.lu_factor(normal_matrix, check_finite=False)
    if np.abs(np.diag(lu)).min() <= 1e-12 * scale:
        return np.linalg.lstsq(design, gamma, rcond=None)[0]
    return scipy.linalg.lu_solve((lu, piv), rhs, check_finite=False)


def planar_reward(eps: float | np.ndarray, k_planar: float = 3.0) -> float | np.ndarray:
    """The paper's r_planar for a mean squared residual ``eps`` (SPEC 1.3)."""
    eps_arr = np.asarray(eps, dtype=float)
    if np.any(eps_arr < 0) or not np.all(np.isfinite(eps_arr)):
        raise ValueError(f"eps must be finite and >= 0, got {eps}")
    safe = np.maximum(eps_arr, 1.0)
    reward = np.where(eps_arr < 1.0, k_planar * (1.0 - 0.5 * eps_arr), k_planar * 0.5 / safe)
    return float(reward) if reward.ndim == 0 else reward


def eps_in_unit(eps_deg2: float, unit: str) -> float:
    """Convert a mean squared residual from deg^2 to ``unit`` ('rad' or 'deg')."""
    check_angle_unit(unit)
    return eps_deg2 * DEG2_TO_RAD2 if unit == "rad" else eps_deg2


def check_angle_unit(unit: str) -> str:
    if unit not in ANGLE_UNITS:
        raise unknown_name("angle unit", unit, ANGLE_UNITS)
    return unit
