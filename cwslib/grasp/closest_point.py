"""Exact closest points on an ellipse and an ellipsoid (D. Eberly's robust bisection).

D. Eberly, "Distance from a point to an ellipse, an ellipsoid, or a hyperellipsoid": the
closest point is ``x_i = r_i y_i / (u - 1 + r_i)`` for the root ``u`` of a monotone function of
the Lagrange multiplier, found by bisection, with the degenerate cases (``y`` on a principal
plane) handled by the lower-dimensional problem. Used by
:meth:`cwslib.grasp.quadrics.Ellipsoid.project`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["closest_on_ellipse", "closest_on_ellipsoid"]


def _robust_length(v: NDArray[np.float64]) -> float:
    m = float(np.max(np.abs(v)))
    return 0.0 if m == 0.0 else m * float(np.linalg.norm(v / m))


def _bisect_root(r: NDArray[np.float64], z: NDArray[np.float64], g: float) -> float:
    """Root of ``sum (r_i z_i / (u - 1 + r_i))^2 = 1`` with ``r_last = 1`` (Eberly's GetRoot).

    Bisection on ``u = s + 1`` rather than Eberly's ``s``: near the medial axis ``u`` is tiny
    and is then resolved to full relative precision (no cancellation in ``s + 1``).
    """
    n = r * z
    rm1 = r - 1.0
    u0 = z[-1]
    u1 = 1.0 if g < 0 else _robust_length(n)
    u = u0
    for _ in range(5000):
        u = 0.5 * (u0 + u1)
        if u == u0 or u == u1:
            break
        ratio = n / (u + rm1)
        gu = float(ratio @ ratio) - 1.0
        if gu > 0:
            u0 = u
        elif gu < 0:
            u1 = u
        else:
            break
    return u


def closest_on_ellipse(e: NDArray, y: NDArray) -> NDArray:
    """Closest point on the ellipse with semi-axes ``e0 >= e1`` to ``y >= 0`` (Eberly)."""
    e0, e1 = e
    y0, y1 = y
    if y1 > 0:
        if y0 > 0:
            z = np.array([y0 / e0, y1 / e1])
            g = float(z @ z) - 1.0
            if g == 0:
                return y.copy()
            r = np.array([(e0 / e1) ** 2, 1.0])
            u = _bisect_root(r, z, g)
            return r * y / (u + (r - 1.0))
        return np.array([0.0, e1])
    numer0, denom0 = e0 * y0, e0 * e0 - e1 * e1
    if numer0 < denom0:
        xde0 = numer0 / denom0
        return np.array([e0 * xde0, e1 * math.sqrt(max(0.0, 1.0 - xde0 * xde0))])
    return np.array([e0, 0.0])


def closest_on_ellipsoid(e: NDArray, y: NDArray) -> NDArray:
    """Closest point on the ellipsoid with semi-axes ``e0 >= e1 >= e2`` to ``y >= 0``.

    D. Eberly, "Distance from a point to an ellipse, an ellipsoid, or a hyperellipsoid"
    (robust bisection on the Lagrange multiplier, including the degenerate cases).
    """
    e0, e1, e2 = e
    y0, y1, y2 = y
    if y2 > 0:
        if y1 > 0:
            if y0 > 0:
                z = y / e
                g = float(z @ z) - 1.0
                if g == 0:
                    return y.copy()
                r = np.array([(e0 / e2) ** 2, (e1 / e2) ** 2, 1.0])
                u = _bisect_root(r, z, g)
                return r * y / (u + (r - 1.0))
            x12 = closest_on_ellipse(np.array([e1, e2]), np.array([y1, y2]))
            return np.array([0.0, x12[0], x12[1]])
        if y0 > 0:
            x02 = closest_on_ellipse(np.array([e0, e2]), np.array([y0, y2]))
            return np.array([x02[0], 0.0, x02[1]])
        return np.array([0.0, 0.0, e2])
    denom = np.array([e0 * e0 - e2 * e2, e1 * e1 - e2 * e2])
    numer = np.array([e0 * y0, e1 * y1])
    if numer[0] < denom[0] and numer[1] < denom[1]:
        xde = numer / denom
        discr = 1.0 - float(xde @ xde)
        if discr > 0:
            return np.array([e0 * xde[0], e1 * xde[1], e2 * math.sqrt(discr)])
    x01 = closest_on_ellipse(np.array([e0, e1]), np.array([y0, y1]))
    return np.array([x01[0], x01[1], 0.0])
