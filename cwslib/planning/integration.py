"""Time integration constraints shared by the planners (Eq. 4.1a-c), vectorized over knots."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

__all__ = ["integration_constraints"]


def integration_constraints(
    r: cp.Variable, rd: cp.Variable, rdd: cp.Variable, dt: NDArray[np.float64],
    kO: cp.Variable | None = None, kOd: cp.Variable | None = None,
) -> list[cp.Constraint]:
    """Backward Euler on ``rdd`` and ``kOd``, mid-point on ``rd`` (Eq. 4.1), one constraint
    per family; ``r, rd, rdd, kO, kOd`` are (N, 3) variables and ``dt`` has N - 1 entries."""
    h = dt[:, None]
    out = [
        rd[1:] - rd[:-1] == cp.multiply(h, rdd[1:]),  # (4.1a)
        r[1:] - r[:-1] == cp.multiply(0.5 * h, rd[1:] + rd[:-1]),  # (4.1b)
    ]
    if kO is not None and kOd is not None:
        out.append(kO[1:] - kO[:-1] == cp.multiply(h, kOd[1:]))  # (4.1c)
    return out
