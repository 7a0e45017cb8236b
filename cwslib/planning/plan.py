"""A centroidal plan: CoM and angular momentum about the world origin at every knot."""

from __future__ import annotations

from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from cwslib.geometry import GRAVITY, skew

__all__ = ["Plan", "planned_wrench"]


def planned_wrench(mass: float, r, rdd, kOd):
    """Contact wrench ``hdot - w_g`` per knot, Eq. (4.5)-(4.6): ``[m rdd - m g;
    kOd - r x m g]``, shape (N, 6).

    ``r, rdd, kOd`` are (N, 3) arrays, or cvxpy expressions (the planner's constraint): the
    same formula serves both, ``r x a`` written as ``r @ skew(a)``.
    """
    force = mass * (rdd - GRAVITY)
    torque = kOd - r @ skew(mass * GRAVITY)
    stack = cp.hstack if isinstance(force, cp.Expression) else np.hstack
    return stack([force, torque])


@dataclass
class Plan:
    """Knot values of a planned motion (all arrays (N, 3) unless noted).

    ``kO`` is the angular momentum about the world origin, ``pw`` the disturbance point.
    ``stats`` holds the solver's numbers (status, times, sizes).
    """

    t: NDArray[np.float64]
    r: NDArray[np.float64]
    rd: NDArray[np.float64]
    rdd: NDArray[np.float64]
    kO: NDArray[np.float64]
    kOd: NDArray[np.float64]
    pw: NDArray[np.float64]
    mass: float
    stats: dict = field(default_factory=dict)
    slack: dict = field(default_factory=dict)

    def wrench(self) -> NDArray[np.float64]:
        """Planned contact wrench per knot, (N, 6)."""
        return planned_wrench(self.mass, self.r, self.rdd, self.kOd)

    def centroidal_angular_momentum(self) -> NDArray[np.float64]:
        """``k_G = k_O - m r x rdot``, Eq. (4.13), (N, 3)."""
        return self.kO - self.mass * np.cross(self.r, self.rd)
