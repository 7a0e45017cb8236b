"""Planar convex polygons from half-planes (for support regions and CWS slices)."""

from __future__ import annotations

import cdd
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.errors import CWSError, UnboundedRegionError

__all__ = [
    "polygon_from_halfplanes",
    "polygon_area",
    "polygon_signed_distance",
    "order_ccw",
]


def order_ccw(vertices: ArrayLike) -> NDArray[np.float64]:
    """Vertices of a convex polygon sorted counter-clockwise about their centroid."""
    V = np.asarray(vertices, dtype=float).reshape(-1, 2)
    c = V.mean(axis=0)
    ang = np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0])
    return V[np.argsort(ang)]


def polygon_from_halfplanes(
    G: ArrayLike, h: ArrayLike, tol: float = 1e-9
) -> NDArray[np.float64]:
    """Vertices (counter-clockwise) of ``{x in R^2 : G x <= h}``.

    Raises :class:`UnboundedRegionError` if the region is unbounded and
    :class:`CWSError` if it is empty or has no interior.
    """
    G = np.asarray(G, dtype=float).reshape(-1, 2)
    h = np.asarray(h, dtype=float).reshape(-1)
    scale = np.linalg.norm(G, axis=1)
    keep = scale > 1e-12
    if np.any(~keep & (h < -tol)):
        raise CWSError("the polygon is empty (a constant half-plane is violated)")
    G, h = G[keep] / scale[keep, None], h[keep] / scale[keep]
    mat = cdd.matrix_from_array(np.hstack([h[:, None], -G]), rep_type=cdd.RepType.INEQUALITY)
    gens = np.array(cdd.copy_generators(cdd.polyhedron_from_matrix(mat)).array, dtype=float)
    if gens.size == 0:
        raise CWSError("the polygon is empty")
    gens = gens.reshape(-1, 3)
    if np.any(np.abs(gens[:, 0]) < 0.5):
        raise UnboundedRegionError("the region is unbounded")
    V = gens[:, 1:] / gens[:, :1]
    if len(V) < 3 or polygon_area(order_ccw(V)) < tol:
        raise CWSError("the polygon has no interior")
    return order_ccw(V)


def polygon_area(vertices: ArrayLike) -> float:
    """Signed area (shoelace), positive for counter-clockwise vertices."""
    V = np.asarray(vertices, dtype=float).reshape(-1, 2)
    x, y = V[:, 0], V[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def polygon_signed_distance(vertices: ArrayLike, point: ArrayLike) -> float:
    """Signed distance from ``point`` to the boundary of a convex CCW polygon.

    Positive inside (radius of the largest inscribed disc centred at the point), negative
    outside (minus the Euclidean distance to the polygon).
    """
    V = np.asarray(vertices, dtype=float).reshape(-1, 2)
    p = np.asarray(point, dtype=float).reshape(-1)[:2]
    A, B = V, np.roll(V, -1, axis=0)
    d = B - A
    length = np.linalg.norm(d, axis=1)
    outward = np.stack([d[:, 1], -d[:, 0]], axis=1) / length[:, None]
    slack = np.einsum("ij,ij->i", A - p, outward)
    if np.all(slack >= 0):
        return float(np.min(slack))
    s = np.clip(np.einsum("ij,ij->i", p - A, d) / length**2, 0.0, 1.0)
    closest = A + s[:, None] * d
    return -float(np.min(np.linalg.norm(closest - p, axis=1)))
