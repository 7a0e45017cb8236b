"""Contact wrench set margin and the static support region (Eq. 3.11, 4.8, 5.43-5.45)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.errors import EmptyContactSetError, UnboundedRegionError
from cwslib.geometry import GRAVITY, wrench_transform
from cwslib.polygon import polygon_from_halfplanes, polygon_signed_distance
from cwslib.wrench_set import ContactWrenchSet, contact_wrench_set

__all__ = [
    "Bracket",
    "MarginBracket",
    "cws_margin",
    "margin_from_hrep",
    "disturbance_metric",
    "support_region",
    "support_region_halfplanes",
    "support_region_margin",
    "cws_slice",
]


class Bracket:
    """``width`` and ``mid`` of a bracket ``lower <= value <= upper`` (a mixin).

    Shared by :class:`MarginBracket` and :class:`cwslib.grasp.quality.EpsilonBracket`, whose
    ``lower`` and ``upper`` are the metrics of the inscribed and circumscribed linearizations
    of second-order cones.
    """

    __slots__ = ()
    lower: float
    upper: float

    @property
    def width(self) -> float:
        """``upper - lower``."""
        return self.upper - self.lower

    @property
    def mid(self) -> float:
        """Midpoint of the bracket."""
        return 0.5 * (self.lower + self.upper)


class _MarginBracketFields(NamedTuple):
    lower: float
    upper: float
    num_edges: int


class MarginBracket(Bracket, _MarginBracketFields):
    """Bounds on the CWS margin of second-order cones: ``lower <= margin <= upper``.

    ``lower`` uses the inscribed and ``upper`` the circumscribed linearization with
    ``num_edges`` edges per second-order cone. A named tuple ``(lower, upper, num_edges)``.
    """

    __slots__ = ()


def disturbance_metric(disturbance_point: ArrayLike, Q_w: ArrayLike | None = None) -> NDArray:
    """``S = T(p_w, I) Q_w^{-1} T(p_w, I)^T`` of Eq. (4.8), the ellipsoid's shape matrix.

    Raises ``ValueError`` when ``Q_w`` is not a symmetric positive definite 6x6 matrix.
    """
    T = wrench_transform(np.asarray(disturbance_point, dtype=float).reshape(3))
    if Q_w is None:  # Q_w = I: S = T T^T (the same floating-point result as below with L = I)
        return T @ T.T
    Q = np.asarray(Q_w, dtype=float)
    if Q.shape != (6, 6) or not np.allclose(Q, Q.T, atol=1e-12 * max(1.0, np.abs(Q).max())):
        raise ValueError(f"Q_w must be a symmetric 6x6 matrix, got shape {Q.shape}")
    try:
        L = np.linalg.cholesky(Q)
    except np.linalg.LinAlgError:
        raise ValueError("Q_w must be positive definite") from None
    M = np.linalg.solve(L, T.T)  # L^{-1} T^T, so S = M^T M
    return M.T @ M


def margin_from_hrep(
    cws: ContactWrenchSet, wrench: ArrayLike, S: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Eq. (4.8) for one or many wrenches: ``min_i (b_i - a_i^T w) / sqrt(a_i^T S a_i)``.

    ``wrench`` is (6,) or (N, 6); ``S`` is (6, 6) or (N, 6, 6). Returns (N,) (or a scalar
    array for one wrench). Positive inside, negative outside.
    """
    W = np.atleast_2d(np.asarray(wrench, dtype=float))
    A = cws.A
    if len(A) == 0:  # the whole wrench space: every ellipsoid fits
        eps = np.full(len(W), np.inf)
        return eps if np.ndim(wrench) > 1 else eps[0]
    if S.ndim == 2:
        scale = np.sqrt(np.einsum("ij,jk,ik->i", A, S, A))[None, :]
    else:
        scale = np.sqrt(np.einsum("ij,njk,ik->ni", A, S, A))
    eps = np.min((cws.b[None, :] - W @ A.T) / scale, axis=1)
    return eps if np.ndim(wrench) > 1 else eps[0]


def cws_margin(
    contacts: Sequence[Contact],
    wrench: ArrayLike,
    disturbance_point: ArrayLike,
    Q_w: ArrayLike | None = None,
    *,
    soc_rtol: float = 1e-2,
    soc_max_edges: int = 32,
) -> float | MarginBracket:
    """Contact wrench set margin, Eq. (4.8).

    The largest ``eps`` with ``{wrench + T(p_w, I) w : w^T Q_w w <= eps^2}`` inside the CWS
    (Eq. 3.11): the minimum over the CWS facets of the normalized facet slack. Positive
    inside the CWS, negative outside (then it is the largest normalized facet violation).

    Parameters
    ----------
    contacts : sequence of Contact
    wrench : array_like, shape (6,)
        The contact wrench ``hdot - w_g`` about the world origin.
    disturbance_point : array_like, shape (3,)
        Point ``p_w`` where the disturbance wrench acts.
    Q_w : array_like, shape (6, 6), optional
        Disturbance metric (identity by default).
    soc_rtol, soc_max_edges
        For second-order cones: the bracket is refined by doubling the edges from 8 until
        ``upper - lower <= soc_rtol * |upper|`` or ``soc_max_edges`` is reached.

    Returns
    -------
    float
        For linearized contacts, the value of Eq. (4.8).
    MarginBracket
        When any contact is a second-order cone: ``lower`` from the inscribed and ``upper``
        from the circumscribed linearization; the true margin lies in between.
    """
    contacts = list(contacts)
    if not contacts:
        raise EmptyContactSetError("the contact set is empty")
    w = np.asarray(wrench, dtype=float).reshape(6)
    S = disturbance_metric(disturbance_point, Q_w)
    if all(c.is_linearized for c in contacts):
        return float(margin_from_hrep(contact_wrench_set(contacts), w, S))
    n = 8
    while True:
        inner = [c if c.is_linearized else c.linearized(n) for c in contacts]
        outer = [c if c.is_linearized else c.linearized(n, circumscribed=True) for c in contacts]
        lo = float(margin_from_hrep(contact_wrench_set(inner), w, S))
        hi = float(margin_from_hrep(contact_wrench_set(outer), w, S))
        if hi - lo <= soc_rtol * abs(hi) or 2 * n > soc_max_edges:
            return MarginBracket(lo, hi, n)
        n *= 2


def support_region_halfplanes(
    contacts: Sequence[Contact], mass: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Half-planes ``G r_xy <= h`` of the static-equilibrium CoM region (Eq. 5.43).

    ``-w_g(r) = [0, 0, m g, m g r_y, -m g r_x, 0]`` in the CWS ``{A w <= b}`` gives
    ``(-a_5 r_x + a_4 r_y) m g <= b - a_3 m g`` (1-based indices of the wrench).
    """
    if not mass > 0:
        raise ValueError(f"mass must be > 0, got {mass}")
    cws = contact_wrench_set(contacts)
    if cws.num_facets == 0:
        raise UnboundedRegionError("the contact wrench set is the whole wrench space")
    mg = mass * float(-GRAVITY[2])
    G = mg * np.stack([-cws.A[:, 4], cws.A[:, 3]], axis=1)
    h = cws.b - mg * cws.A[:, 2]
    return G, h


def support_region(contacts: Sequence[Contact], mass: float) -> NDArray[np.float64]:
    """Vertices (counter-clockwise, shape (V, 2)) of the static support region, Eq. (5.43).

    The set of horizontal CoM positions where ``-w_g(r)`` lies in the CWS. Raises
    :class:`cwslib.errors.UnboundedRegionError` when the region is unbounded and
    :class:`cwslib.errors.CWSError` when static equilibrium is impossible.
    """
    return polygon_from_halfplanes(*support_region_halfplanes(contacts, mass))


def support_region_margin(contacts: Sequence[Contact], mass: float, com: ArrayLike) -> float:
    """Support region margin, Eq. (5.45), in metres.

    Radius of the largest horizontal disc about the CoM projection inside the support
    region; negative outside (minus the distance from the CoM projection to the region).
    """
    return polygon_signed_distance(support_region(contacts, mass), np.asarray(com)[:2])


def cws_slice(
    cws: ContactWrenchSet,
    wrench: ArrayLike,
    d1: ArrayLike,
    d2: ArrayLike,
) -> NDArray[np.float64]:
    """2-D slice ``{(s, t) : wrench + s d1 + t d2 in CWS}`` as CCW polygon vertices."""
    w = np.asarray(wrench, dtype=float).reshape(6)
    D = np.stack([np.asarray(d1, dtype=float), np.asarray(d2, dtype=float)], axis=1)
    return polygon_from_halfplanes(cws.A @ D, cws.b - cws.A @ w)
