"""A solved walls trajectory: the knot arrays and what follows from them."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from cwslib.geometry import GRAVITY

__all__ = ["Trajectory"]


@dataclass
class Trajectory:
    """Knot values of one phase (``initial`` or ``optimized``).

    Attributes
    ----------
    phase : str
    q, v : ndarray, shape (N, nq), (N, nv)
        Pinocchio configuration and velocity.
    r : ndarray, shape (N, 3)
        CoM (the NLP's variable, ``= com(q)``).
    h : ndarray, shape (N, 6)
        Centroidal momentum ``[m rdot; k_G]`` from the NLP's casadi map.
    w : ndarray, shape (N, 6)
        Contact wrench about the world origin (N, N m).
    dt : ndarray, shape (N,)
        Steps (``dt[0] = 0``).
    p_w : ndarray, shape (N, 3)
        Disturbance points.
    eps : ndarray, shape (N,)
        Certified margin (N) of the NLP (phase 3) or of the phase-2 SDP (phase 1).
    mass : float
    stats : dict
        Solver information (status, iterations, times, sizes).
    """

    phase: str
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    r: NDArray[np.float64]
    h: NDArray[np.float64]
    w: NDArray[np.float64]
    dt: NDArray[np.float64]
    p_w: NDArray[np.float64]
    eps: NDArray[np.float64]
    mass: float
    stats: dict = field(default_factory=dict)

    @property
    def num_knots(self) -> int:
        """Number of knots."""
        return len(self.q)

    @property
    def t(self) -> NDArray[np.float64]:
        """Knot times."""
        return np.cumsum(self.dt)

    @property
    def comd(self) -> NDArray[np.float64]:
        """CoM velocity ``h[:3] / m``."""
        return self.h[:, :3] / self.mass

    @property
    def comdd(self) -> NDArray[np.float64]:
        """CoM acceleration ``w[:3] / m + g`` (backward Euler of ``m rdot``)."""
        return self.w[:, :3] / self.mass + GRAVITY

    @property
    def kG(self) -> NDArray[np.float64]:
        """Centroidal angular momentum."""
        return self.h[:, 3:]

    @property
    def kGd(self) -> NDArray[np.float64]:
        """Backward difference of ``k_G`` (0 at the first knot)."""
        out = np.zeros_like(self.kG)
        out[1:] = np.diff(self.kG, axis=0) / self.dt[1:, None]
        return out
