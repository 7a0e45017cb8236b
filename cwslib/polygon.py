"""Planar convex polygons from half-planes (for support regions and CWS slices)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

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

    Boundedness is decided from the normals (they must positively span the plane), the
    interior point is the Chebyshev centre (an LP) and the vertices come from qhull's
    half-space intersection; float double description was found to drop vertices of
    nearly parallel half-plane sets. Raises :class:`UnboundedRegionError` if the region is
    unbounded and :class:`CWSError` if it is empty or has no interior.
    """
    G = np.asarray(G, dtype=float).reshape(-1, 2)
    h = np.asarray(h, dtype=float).reshape(-1)
    scale = np.linalg.norm(G, axis=1)
    keep = scale > 1e-12
    if np.any(~keep & (h < -tol)):
        raise CWSError("the polygon is empty (a constant half-plane is violated)")
    G, h = G[keep] / scale[keep, None], h[keep] / scale[keep]
    angles = np.sort(np.arctan2(G[:, 1], G[:, 0]))
    gaps = np.diff(np.append(angles, angles[:1] + 2 * np.pi)) if len(angles) else [2 * np.pi]
    if np.max(gaps) >= np.pi - 1e-12:
        raise UnboundedRegionError("the region is unbounded")
    res = linprog([0.0, 0.0, -1.0], A_ub=np.hstack([G, np.ones((len(G), 1))]), b_ub=h,
                  bounds=[(None, None), (None, None), (None, 1e6)], method="highs")
    if res.status != 0:
        raise CWSError(f"the polygon is empty (Chebyshev LP status {res.status})")
    centre, radius = res.x[:2], res.x[2]
    if radius <= tol:
        raise CWSError("the polygon is empty or has no interior")
    hs = HalfspaceIntersection(np.hstack([G, -h[:, None]]), centre)
    pts = hs.intersections[np.all(np.isfinite(hs.intersections), axis=1)]
    hull = ConvexHull(pts)
    V = pts[hull.vertices]  # qhull orders 2-D hull vertices counter-clockwise
    if polygon_area(V) < 0:
        V = V[::-1]
    return V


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
