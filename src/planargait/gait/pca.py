"""Principal component analysis of elevation angles (SPEC 2.3).

PV1, PV2, PV3 are the eigenvalues of the covariance matrix of the mean-removed
(thigh, shank, foot) angles, in percent of their sum; PV3 near 0 means the loop
lies on a plane. ``u3`` is the plane's unit normal (the third eigenvector), with
its sign chosen so that the foot component is positive; ``u3t`` is its thigh
component, which the literature links to walking speed and to the phase between
thigh and shank.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planargait.errors import DegenerateDataError

# Total variance (deg^2) below which the angles are taken as constant.
MIN_TOTAL_VARIANCE_DEG2 = 1e-9


@dataclass(frozen=True)
class PCAResult:
    """PCA of a (thigh, shank, foot) point cloud.

    Attributes:
        pv: (3,) percent of variance of PC1, PC2, PC3 (descending, sums to 100).
        components: (3, 3) unit eigenvectors as rows, in the order of ``pv``.
        n: number of samples used.
    """

    pv: np.ndarray
    components: np.ndarray
    n: int

    @property
    def u3(self) -> np.ndarray:
        """Unit normal of the plane of best fit, foot component >= 0."""
        return self.components[2]

    @property
    def u3t(self) -> float:
        """Thigh component of ``u3``."""
        return float(self.components[2, 0])


def pca(angles: np.ndarray) -> PCAResult:
    """PCA of ``(N, 3)`` elevation angles; rows with NaN are dropped.

    Raises:
        DegenerateDataError: fewer than 3 finite rows, or zero total variance.
    """
    data = np.asarray(angles, dtype=float)
    if data.ndim != 2 or data.shape[1] != 3:
        raise ValueError(f"angles must have shape (N, 3), got {data.shape}")
    data = data[np.isfinite(data).all(axis=1)]
    if data.shape[0] < 3:
        raise DegenerateDataError(
            f"PCA needs at least 3 samples with all three angles, got {data.shape[0]}; "
            "check the marker names and the missing samples"
        )
    centred = data - data.mean(axis=0)
    covariance = centred.T @ centred / (data.shape[0] - 1)
    eigenvalues, eigenvectors = np.linalg.eigh(covariance)
    total = float(eigenvalues.sum())
    if total <= MIN_TOTAL_VARIANCE_DEG2:
        raise DegenerateDataError(
            "the elevation angles do not vary (zero variance, e.g. a robot standing still); "
            "analyse a trajectory with walking in it"
        )
    order = np.argsort(eigenvalues)[::-1]
    variances = np.clip(eigenvalues[order], 0.0, None)
    pv = variances / variances.sum() * 100.0
    components = eigenvectors[:, order].T.copy()
    if components[2, 2] < 0:
        components[2] *= -1.0
    return PCAResult(pv=pv, components=components, n=int(data.shape[0]))
