"""Convex polyhedra with shrunk facets, the grasped objects of thesis Sec. 5.3.3 (Fig. 5-4, 5-5).

:class:`ConvexPolyhedron` is a contact geometry (:class:`cwslib.contact_geometry.ContactGeometry`)
shared by the grasp (:mod:`cwslib.grasp`), posture (stepping stones) and simulation code. It
gives its facets ``n_k^T x <= b_k``, its vertices and the shrunk polyhedron ``A_s x <= b_s`` of
the supporting-hyperplane facet search, Eq. (5.34)-(5.36), as residuals
(:class:`SupportingPlaneResiduals`) and as cvxpy constraints. :func:`random_polyhedron` draws
the polyhedra of Fig. 5-9 to 5-11, :func:`box_corners` the corners of a box.

Needs numpy and scipy only; cvxpy is imported by
:meth:`ConvexPolyhedron.supporting_plane_constraints` alone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from cwslib.contact_geometry import ContactGeometry, as_point, as_rotation, unit_vector

if TYPE_CHECKING:
    import cvxpy as cp

__all__ = [
    "ConvexPolyhedron",
    "SupportingPlaneResiduals",
    "box_corners",
    "random_polyhedron",
]


class SupportingPlaneResiduals(NamedTuple):
    """Residuals of the facet-search constraints Eq. (5.34)-(5.36) at ``(p, c, d)``.

    Attributes
    ----------
    plane : float
        ``c^T p + d`` (Eq. 5.34, must be 0).
    vertices : float
        ``max_j c^T v_j + d`` (Eq. 5.35, must be <= 0).
    shrunk : float
        ``max(A_s p - b_s)`` (Eq. 5.36, must be <= 0).
    """

    plane: float
    vertices: float
    shrunk: float

    def satisfied(self, tol: float = 1e-9) -> bool:
        """All three constraints hold within ``tol``."""
        return abs(self.plane) <= tol and self.vertices <= tol and self.shrunk <= tol


def _merge_facets(
    hull: ConvexHull, scale: float, tol: float = 1e-8
) -> tuple[NDArray, NDArray, list[NDArray]]:
    """Group qhull's simplicial facets into polygonal facets ``n^T x <= b`` (unit ``n``)."""
    normals: list[NDArray] = []
    offsets: list[float] = []
    members: list[set[int]] = []
    for eq, simplex in zip(hull.equations, hull.simplices, strict=True):
        n, b = eq[:3], -eq[3]
        for k, (nk, bk) in enumerate(zip(normals, offsets, strict=True)):
            if np.linalg.norm(n - nk) <= tol and abs(b - bk) <= tol * scale:
                members[k].update(int(i) for i in simplex)
                break
        else:
            normals.append(n.copy())
            offsets.append(float(b))
            members.append({int(i) for i in simplex})
    return np.array(normals), np.array(offsets), [np.array(sorted(m)) for m in members]


def _plane_basis(n: NDArray) -> tuple[NDArray, NDArray]:
    """Orthonormal ``(u, v)`` with ``u x v = n`` for qhull's unit facet normal ``n``.

    The frame ``(t1, t2)`` of :func:`cwslib.geometry.tangent_basis` (same tangent choice), but
    without re-normalizing ``n``: qhull's normals are unit only to rounding, and dividing by
    their norm moves the facet vertices by an ulp, which reorders qhull's facets of the shrunk
    polyhedron ``P_s`` (its rows ``A_s``) on random polyhedra.
    """
    seed = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = seed - (seed @ n) * n
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def _polygon_centroid(P: NDArray) -> NDArray:
    """Area centroid of a CCW convex polygon ``P`` (K, 2)."""
    x, y = P[:, 0], P[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    if abs(area) < 1e-300:
        return P.mean(axis=0)
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)


def _closest_in_polygon(P: NDArray, x: NDArray) -> NDArray:
    """Closest point of the CCW convex polygon ``P`` (K, 2) to ``x`` (2,)."""
    Q = np.roll(P, -1, axis=0)
    E = Q - P
    cross = E[:, 0] * (x[1] - P[:, 1]) - E[:, 1] * (x[0] - P[:, 0])
    if np.all(cross >= 0):
        return x.copy()
    L2 = np.einsum("ij,ij->i", E, E)
    t = np.clip(np.einsum("ij,ij->i", x - P, E) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    C = P + t[:, None] * E
    return C[np.argmin(np.linalg.norm(C - x, axis=1))]


def _fan_triangles(polygons: list[NDArray]) -> tuple[list[tuple[int, NDArray]], NDArray]:
    """Fan triangles ``(facet, (3, 2) corners)`` of 2-D convex polygons and their areas."""
    tris: list[tuple[int, NDArray]] = []
    areas = []
    for k, S2 in enumerate(polygons):
        for j in range(1, len(S2) - 1):
            tri = np.stack([S2[0], S2[j], S2[j + 1]])
            e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
            areas.append(0.5 * abs(e1[0] * e2[1] - e1[1] * e2[0]))
            tris.append((k, tri))
    return tris, np.array(areas)


def _volume_centroid(V: NDArray, hull: ConvexHull) -> tuple[float, NDArray]:
    """Volume and volume centroid of ``hull`` (tetrahedra from the vertex mean)."""
    o = V.mean(axis=0)
    T = V[hull.simplices]
    vol = np.abs(np.einsum("ij,ij->i", T[:, 0] - o, np.cross(T[:, 1] - o, T[:, 2] - o))) / 6
    volume = float(vol.sum())
    return volume, (vol[:, None] * (T.sum(axis=1) + o) / 4.0).sum(axis=0) / volume


def box_corners(
    half_extents: ArrayLike,
    centre: ArrayLike = (0.0, 0.0, 0.0),
    rotation: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """The 8 corners ``centre + R s h`` of a box, ``s`` in ``{-1, 1}^3`` (x slowest), (8, 3)."""
    h = np.asarray(half_extents, dtype=float).reshape(3)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return (signs * h) @ as_rotation(rotation).T + as_point(centre)


class ConvexPolyhedron(ContactGeometry):
    """Convex polyhedron ``P = ConvexHull(v_1, ..., v_Np)`` with shrunk facets (Sec. 5.3.3).

    Each facet ``k`` is ``{x : n_k^T x = b_k}`` inside ``n_k^T x <= b_k`` (``n_k`` the unit
    outward normal). Its admissible contact region (Fig. 5-4) is the facet polygon scaled by
    ``1 - shrink`` about its area centroid, so contacts stay away from edges and corners; the
    shrunk polyhedron ``P_s = {x : A_s x <= b_s}`` is the convex hull of these regions
    (Fig. 5-5). With ``shrink = 0`` the whole boundary is admissible and ``P_s = P``.

    ``surface_point(d)`` is the boundary point hit by the ray from ``centre`` in direction
    ``d`` (3,); it lies on a facet but may be outside that facet's shrunk region.

    Parameters
    ----------
    vertices : array_like, shape (N, 3)
        Points whose convex hull is the polyhedron (non-extreme points are dropped).
    shrink : float
        Fraction in ``[0, 1)`` by which each facet's admissible region is scaled down.
    centre : array_like, shape (3,), optional
        The object's centre; the volume centroid by default.
    """

    def __init__(
        self, vertices: ArrayLike, shrink: float = 0.0, centre: ArrayLike | None = None
    ) -> None:
        V = np.atleast_2d(np.asarray(vertices, dtype=float))
        if V.ndim != 2 or V.shape[1] != 3 or len(V) < 4 or not np.all(np.isfinite(V)):
            raise ValueError("vertices must be a finite (N >= 4, 3) array")
        if not (0.0 <= shrink < 1.0):
            raise ValueError(f"shrink must be in [0, 1), got {shrink}")
        try:
            hull = ConvexHull(V)
            V = V[hull.vertices]
            hull = ConvexHull(V)
        except QhullError as exc:
            raise ValueError(f"the vertices span no 3-D polyhedron: {exc}") from None
        scale = float(np.max(np.abs(V - V.mean(axis=0))))
        normals, offsets, members = _merge_facets(hull, scale)
        self.vertices = V
        self.facet_normals = normals
        self.facet_offsets = offsets
        self.shrink = float(shrink)
        self._scale = scale
        self._facet_polygons(members)
        # the shrunk polyhedron P_s (Eq. 5.36)
        hs = ConvexHull(np.vstack(self.shrunk_facet_vertices))
        self.A_s, self.b_s, _ = _merge_facets(hs, scale)
        self.volume, vc = _volume_centroid(V, hull)
        self.centre = vc if centre is None else as_point(centre)
        # fan triangles of the admissible regions and their areas (for sampling)
        self._tri, self._tri_areas = _fan_triangles(self._shrunk2d)

    def _facet_polygons(self, members: list[NDArray]) -> None:
        """Facet polygons (CCW about the outward normal) and their shrunk regions (Fig. 5-4)."""
        self._bases: list[tuple[NDArray, NDArray]] = []
        self._poly2d: list[NDArray] = []
        self._shrunk2d: list[NDArray] = []
        self.facet_vertices: list[NDArray] = []
        self.shrunk_facet_vertices: list[NDArray] = []
        V = self.vertices
        for n, b, idx in zip(self.facet_normals, self.facet_offsets, members, strict=True):
            u, v = _plane_basis(n)
            P2 = np.stack([V[idx] @ u, V[idx] @ v], axis=1)
            mid = P2.mean(axis=0)
            P2 = P2[np.argsort(np.arctan2(P2[:, 1] - mid[1], P2[:, 0] - mid[0]))]
            g = _polygon_centroid(P2)
            S2 = g + (1.0 - self.shrink) * (P2 - g)
            self._bases.append((u, v))
            self._poly2d.append(P2)
            self._shrunk2d.append(S2)
            self.facet_vertices.append(self._lift(P2, n, b, u, v))
            self.shrunk_facet_vertices.append(self._lift(S2, n, b, u, v))

    @staticmethod
    def _lift(P2: NDArray, n: NDArray, b: float, u: NDArray, v: NDArray) -> NDArray:
        return b * n + P2[:, :1] * u + P2[:, 1:] * v

    # ----- constructors -------------------------------------------------------------
    @classmethod
    def from_hrep(
        cls, A: ArrayLike, b: ArrayLike, shrink: float = 0.0, centre: ArrayLike | None = None
    ) -> ConvexPolyhedron:
        """The bounded polyhedron ``{x : A x <= b}``; raises ``ValueError`` if unbounded/empty."""
        A = np.asarray(A, dtype=float).reshape(-1, 3)
        b = np.asarray(b, dtype=float).reshape(-1)
        norms = np.linalg.norm(A, axis=1)
        # Chebyshev centre: max r s.t. A x + r |a_i| <= b
        res = linprog(
            np.r_[0.0, 0.0, 0.0, -1.0],
            A_ub=np.hstack([A, norms[:, None]]),
            b_ub=b,
            bounds=[(None, None)] * 3 + [(0.0, None)],
            method="highs",
        )
        if res.status == 3:
            raise ValueError("the polyhedron {x : A x <= b} is unbounded")
        if res.status != 0 or res.x[3] <= 1e-12:
            raise ValueError("the polyhedron {x : A x <= b} has no interior")
        x0 = res.x[:3]
        try:
            hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), x0)
        except QhullError as exc:
            raise ValueError(f"the polyhedron {{x : A x <= b}} is unbounded: {exc}") from None
        V = hs.intersections
        if not np.all(np.isfinite(V)) or np.abs(V).max() > 1e12 * (1 + np.abs(x0).max()):
            raise ValueError("the polyhedron {x : A x <= b} is unbounded")
        return cls(V, shrink=shrink, centre=centre)

    @classmethod
    def box(
        cls,
        half_extents: ArrayLike,
        centre: ArrayLike = (0.0, 0.0, 0.0),
        rotation: ArrayLike | None = None,
        shrink: float = 0.0,
    ) -> ConvexPolyhedron:
        """A box ``centre + R [-h, h]`` with half-extents ``h`` (3,), see :func:`box_corners`."""
        return cls(box_corners(half_extents, centre, rotation), shrink=shrink, centre=centre)

    # ----- facet data ---------------------------------------------------------------
    @property
    def num_facets(self) -> int:
        """Number of (polygonal) facets."""
        return len(self.facet_normals)

    def shrunk_hrep(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(A_s, b_s)`` of the shrunk polyhedron ``P_s`` (Eq. 5.36), unit rows."""
        return self.A_s, self.b_s

    def facet_index(self, p: ArrayLike) -> int:
        """Index of the facet plane nearest to ``p`` (``|n_k^T p - b_k|`` smallest)."""
        x = as_point(p)
        return int(np.argmin(np.abs(self.facet_normals @ x - self.facet_offsets)))

    def project_to_facet(self, p: ArrayLike, k: int, admissible: bool = True) -> NDArray:
        """Closest point to ``p`` of facet ``k`` (of its shrunk region if ``admissible``)."""
        x = as_point(p)
        u, v = self._bases[k]
        poly = self._shrunk2d[k] if admissible else self._poly2d[k]
        y = _closest_in_polygon(poly, np.array([x @ u, x @ v]))
        return self.facet_normals[k] * self.facet_offsets[k] + y[0] * u + y[1] * v

    # ----- interface ----------------------------------------------------------------
    def project(self, p: ArrayLike, admissible: bool = True) -> NDArray[np.float64]:
        """Closest point of the admissible region (union of shrunk facets) to ``p``.

        With ``admissible=False``, the closest point of the whole boundary.
        """
        x = as_point(p)
        C = np.array([self.project_to_facet(x, k, admissible) for k in range(self.num_facets)])
        return C[np.argmin(np.linalg.norm(C - x, axis=1))]

    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """Boundary point ``centre + t d`` on the ray from the centre along ``d = params``."""
        d = unit_vector(as_point(params), "the direction")
        nd = self.facet_normals @ d
        slack = self.facet_offsets - self.facet_normals @ self.centre
        if np.any(slack <= 0):
            raise ValueError("the centre must be strictly inside the polyhedron")
        t = np.min(slack[nd > 0] / nd[nd > 0])
        return self.centre + t * d

    def inward_normal(self, p: ArrayLike) -> NDArray[np.float64]:
        """``-n_k`` of the facet plane nearest to ``p`` (see :meth:`facet_index`)."""
        return -self.facet_normals[self.facet_index(p)]

    def sample_surface(
        self, n: int, rng: np.random.Generator, admissible: bool = True
    ) -> NDArray[np.float64]:
        """Area-uniform points of the shrunk facets (of the full facets if not ``admissible``)."""
        if not admissible and self.shrink > 0:
            return ConvexPolyhedron(self.vertices, 0.0, self.centre).sample_surface(n, rng)
        picks = rng.choice(len(self._tri), size=n, p=self._tri_areas / self._tri_areas.sum())
        r1, r2 = rng.random(n), rng.random(n)
        s = np.sqrt(r1)
        out = np.empty((n, 3))
        for i, (j, a, b) in enumerate(zip(picks, 1.0 - s, s * (1.0 - r2), strict=True)):
            k, tri = self._tri[j]
            y = a * tri[0] + b * tri[1] + (1.0 - a - b) * tri[2]
            u, v = self._bases[k]
            out[i] = self.facet_normals[k] * self.facet_offsets[k] + y[0] * u + y[1] * v
        return out

    # ----- the supporting-hyperplane facet search, Eq. (5.34)-(5.36) ---------------
    def supporting_plane_residuals(
        self, p: ArrayLike, c: ArrayLike, d: float
    ) -> SupportingPlaneResiduals:
        """Residuals of Eq. (5.34)-(5.36) for a contact ``p`` and plane ``c^T x + d = 0``.

        ``c`` is the plane's *outward* normal (Eq. 5.35 puts every vertex on the side
        ``c^T v + d <= 0``); the contact force's cone axis is ``-c``.
        """
        x, cv = as_point(p), as_point(c)
        return SupportingPlaneResiduals(
            plane=float(cv @ x + d),
            vertices=float(np.max(self.vertices @ cv + d)),
            shrunk=float(np.max(self.A_s @ x - self.b_s)),
        )

    def supporting_plane_constraints(
        self,
        p: ArrayLike | cp.Expression,
        c: ArrayLike | cp.Expression,
        d: float | cp.Expression,
        *,
        include_bilinear: bool = True,
    ) -> list[cp.Constraint]:
        """Eq. (5.34)-(5.36) as cvxpy constraints on the contact ``p`` and plane ``(c, d)``.

        (5.35) ``V c + d <= 0`` and (5.36) ``A_s p <= b_s`` are linear. (5.34)
        ``c^T p + d = 0`` is bilinear when both ``p`` and ``c`` are decision variables: then
        pass ``include_bilinear=False`` and impose it through the BMI lifting (the lifted
        entries ``X[c_i, p_i]``, appendix A.3); with one of them fixed it is linear and
        included. The unit-length condition ``c^T c = 1`` (Eq. 5.29) is not included.
        """
        import cvxpy as cp

        def expr(z: object) -> cp.Expression:
            return z if isinstance(z, cp.Expression) else cp.Constant(np.asarray(z, float))

        pe, ce, de = expr(p), expr(c), expr(d)
        cons: list[cp.Constraint] = [self.vertices @ ce + de <= 0, self.A_s @ pe <= self.b_s]
        if include_bilinear:
            if not (pe.is_constant() or ce.is_constant()):
                raise TypeError(
                    "Eq. (5.34) c^T p + d = 0 is bilinear in (p, c); pass include_bilinear=False "
                    "and impose it through the BMI lifting"
                )
            cons.insert(0, ce @ pe + de == 0)
        return cons

    def __repr__(self) -> str:
        return (
            f"ConvexPolyhedron({len(self.vertices)} vertices, {self.num_facets} facets, "
            f"shrink={self.shrink})"
        )


def random_polyhedron(
    num_facets: int,
    seed: int | np.random.Generator | None = 0,
    radius: float = 0.05,
    shrink: float = 0.2,
    max_tries: int = 50,
) -> ConvexPolyhedron:
    """A random convex polyhedron with exactly ``num_facets`` triangular facets (Fig. 5-9 to 5-11).

    The convex hull of ``num_facets / 2 + 2`` points drawn uniformly on the sphere of
    ``radius`` about the origin is simplicial with ``2 V - 4`` facets (Euler's formula), so
    the facet count is exact; a draw whose hull merges nearly coplanar facets is redrawn.

    Parameters
    ----------
    num_facets : int
        Even, at least 4.
    seed : int, Generator or None
        Random draw.
    radius : float
        Circumscribed radius (metres).
    shrink : float
        Admissible-region shrink of every facet (:class:`ConvexPolyhedron`).
    max_tries : int
        Draws before giving up.

    Returns
    -------
    ConvexPolyhedron
        Centred (``centre``) at its volume centroid.
    """
    if num_facets < 4 or num_facets % 2:
        raise ValueError(f"num_facets must be even and >= 4, got {num_facets}")
    rng = np.random.default_rng(seed)
    nv = num_facets // 2 + 2
    for _ in range(max_tries):
        V = rng.normal(size=(nv, 3))
        V *= radius / np.linalg.norm(V, axis=1, keepdims=True)
        try:
            poly = ConvexPolyhedron(V, shrink=shrink)
        except ValueError:
            continue
        if poly.num_facets == num_facets and len(poly.vertices) == nv:
            return poly
    raise RuntimeError(f"no simplicial polyhedron with {num_facets} facets in {max_tries} draws")
