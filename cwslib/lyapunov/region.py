"""The bounded region a chapter-6 certificate covers: an ellipsoid
``{x : (x - x*)^T Q (x - x*) <= R^2 ... }`` around the grasp ``x*`` (Eq. 6.10 holds only
there), and the impact-invariant coordinates of issue 25.

Impact-invariant coordinates (issue 25, approach 1): an impulse ``Lambda`` of pusher ``i``
adds ``k Lambda`` to ``zeta_i`` and ``-+Lambda / m_i`` to ``pd_i`` (Eq. 6.19-6.20), so

* ``w_1 = zeta_1 + k m_1 pd_1`` and ``w_2 = zeta_2 - k m_2 pd_2`` do not jump, and
  ``w_1' = k (u_1 - zeta_1)``, ``w_2' = -k (u_2 + zeta_2)`` do not depend on ``lambda``;
* the momentum ``m pd_0 + m_1 pd_1 + m_2 pd_2`` does not jump (the table friction is a bounded
  force) and the kinetic energy only decreases (inelastic impacts).

So the ellipsoid built on positions, ``w`` and the kinetic energy (:func:`impact_invariant`)
holds the post-impact state of every pre-impact state it holds: a certificate on it needs no
impulse bound beyond the region itself (the impulse is ``Lambda = m_eff |phi_i'|``, bounded by
the kinetic energy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cwslib.lyapunov.model import P0, P1, P2, V0, V1, V2, Z1, Z2, PusherBlock
from cwslib.sos import Polynomial

__all__ = ["REGION_SHAPES", "Region", "ball", "impact_invariant", "invariant_coordinates",
           "make_region"]

#: The region shapes of :class:`~cwslib.lyapunov.program.Options` (``region_shape``).
REGION_SHAPES = ("ball", "impact_invariant")


@dataclass(frozen=True)
class Region:
    """``{x : (x - center)^T Q (x - center) <= 1}`` in the unscaled state (``Q`` (8, 8)
    positive definite, ``center`` (8,)), of scaled radius ``radius``: in the SOS programs'
    ``z = x / D`` it is ``radius^2 - (z - z*)^T Qz (z - z*) >= 0`` with
    ``Qz = radius^2 D Q D`` (``Qz = I`` for the ball)."""

    Q: NDArray[np.float64]
    center: NDArray[np.float64]
    radius: float
    shape: str = "ball"

    def Qz(self, scale: NDArray) -> NDArray[np.float64]:
        """The scaled form ``radius^2 D Q D``."""
        D = np.asarray(scale, dtype=float)
        return self.radius ** 2 * (D[:, None] * self.Q * D[None, :])

    def polynomial(self, scale: NDArray) -> Polynomial:
        """``radius^2 - (z - z*)^T Qz (z - z*)`` (>= 0 inside), in ``z``."""
        D = np.asarray(scale, dtype=float)
        Qz = self.Qz(D)
        zc = self.center / D
        return Polynomial.quadratic(-Qz, 2.0 * Qz @ zc, self.radius ** 2 - zc @ Qz @ zc)

    def q(self, X: NDArray) -> NDArray[np.float64]:
        """``(x - c)^T Q (x - c)`` at the rows of ``X`` (<= 1 inside)."""
        Y = np.atleast_2d(np.asarray(X, dtype=float)) - self.center
        return np.einsum("ij,jk,ik->i", Y, self.Q, Y)

    def extent(self, directions: NDArray) -> NDArray[np.float64]:
        """The largest ``t`` with ``center + t d`` in the region, for each row ``d``."""
        d = np.atleast_2d(np.asarray(directions, dtype=float))
        return 1.0 / np.sqrt(np.einsum("ij,jk,ik->i", d, self.Q, d))

    def semi_axes(self) -> NDArray[np.float64]:
        """Half-extent of the region along each state coordinate (unscaled units)."""
        return np.sqrt(np.diag(np.linalg.inv(self.Q)))


def ball(radius: float, scale: NDArray, center: NDArray) -> Region:
    """``|z - z*| <= radius`` with ``z = x / D``: ``Q = diag(1 / (radius D)^2)``."""
    D = np.asarray(scale, dtype=float)
    return Region(np.diag(1.0 / (radius * D) ** 2), np.asarray(center, float), float(radius))


def invariant_coordinates(params: PusherBlock) -> NDArray[np.float64]:
    """``M`` with ``xi = M x = [p0, p1, p2, w1, w2, P, phi1', phi2']``: positions, the
    impact-invariant sensor coordinates ``w``, the momentum ``P`` and the guard rates (see
    the module docstring). Invertible."""
    M = np.zeros((8, 8))
    M[0, P0] = M[1, P1] = M[2, P2] = 1.0
    M[3, Z1], M[3, V1] = 1.0, params.k * params.m1
    M[4, Z2], M[4, V2] = 1.0, -params.k * params.m2
    M[5, [V0, V1, V2]] = params.m, params.m1, params.m2
    M[6, [V0, V1]] = 1.0, -1.0
    M[7, [V2, V0]] = 1.0, -1.0
    return M


def impact_invariant(radius: float, scale: NDArray, center: NDArray, params: PusherBlock,
                     w_scale: float | None = None) -> Region:
    """The ellipsoid ``sum_j ((p_j - p_j*) / D_j)^2 + sum_i (w_i / D_w)^2 + 2 T / (m_bar
    D_v^2) <= radius^2`` with ``T = (m pd0^2 + m1 pd1^2 + m2 pd2^2) / 2`` the kinetic energy,
    ``m_bar`` the mean mass, ``D_v`` the block-velocity scale and ``D_w`` the sensor scale
    (``w_scale``, default ``D_zeta1``): an inelastic impact leaves positions and ``w``
    unchanged and lowers ``T``, so the region maps into itself (module docstring)."""
    D = np.asarray(scale, dtype=float)
    c = np.asarray(center, dtype=float)
    M = invariant_coordinates(params)
    Dw = float(D[Z1] if w_scale is None else w_scale)
    Q = np.zeros((8, 8))
    for j in (P0, P1, P2):
        Q[j, j] = 1.0 / D[j] ** 2
    for row in (3, 4):
        a = M[row]
        Q += np.outer(a, a) / Dw ** 2
    mbar = (params.m + params.m1 + params.m2) / 3.0
    for j, mass in ((V0, params.m), (V1, params.m1), (V2, params.m2)):
        Q[j, j] += mass / (mbar * D[V0] ** 2)
    # w and the velocities are zero at the grasp x* (no offset beyond the positions)
    return Region(Q / radius ** 2, c, float(radius), "impact_invariant")


def make_region(shape: str, radius: float | None, scale: NDArray, center: NDArray,
                params: PusherBlock, w_scale: float | None = None) -> Region | None:
    """The region of ``shape`` (:data:`REGION_SHAPES`), ``None`` without a radius."""
    if radius is None:
        return None
    if shape == "ball":
        return ball(radius, scale, center)
    if shape == "impact_invariant":
        return impact_invariant(radius, scale, center, params, w_scale)
    raise ValueError(f"region shape {shape!r}: one of {', '.join(REGION_SHAPES)}")
