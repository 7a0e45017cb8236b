"""Contact geometries of the grasped object (thesis Sec. 5.3.3, Eq. 5.27d and 5.34-5.36).

Every geometry is an admissible contact region ``S_i`` of Eq. (5.27d) with one interface,
usable numerically and when writing optimization constraints:

* ``project(p)``: the closest point of the admissible contact surface to ``p``;
* ``surface_point(params)``: a point of the surface from a parametrization (documented per
  class);
* ``inward_normal(p)``: the unit inward surface normal (the friction-cone axis of a contact
  pushing on the object, :attr:`cwslib.contacts.Contact.normal`);
* ``contains_on_surface(p, tol)``: ``p`` is within ``tol`` of the admissible surface;
* ``sample_surface(n, rng)``: points drawn uniformly (by area) from the admissible surface;
* ``contact(p, mu, num_edges)``: a :class:`cwslib.contacts.Contact` at ``p`` with the inward
  normal.

Constraint data for an optimizer (the BMI solver of appendix A.3):

* the quadric surfaces (:class:`Sphere`, :class:`Ellipsoid`, :class:`Cylinder`) give
  :meth:`QuadricGeometry.quadric`, the equality ``p^T Q p + q^T p + q0 = 0`` (sphere:
  ``|p - c|^2 = r^2``; ellipsoid: ``(p - c)^T A (p - c) = 1``; cylinder: ``x^2 + y^2 = r^2`` in
  its frame), whose gradient ``2 Q p + q`` is an outward normal, plus linear inequalities
  ``G p <= g`` (the cylinder's grasp band ``z_lo <= z <= z_hi``);
* :class:`ConvexPolyhedron` gives its facets ``n_k^T x <= b_k``, its vertices and the shrunk
  polyhedron ``A_s x <= b_s`` of the supporting-hyperplane facet search, Eq. (5.34)-(5.36),
  as residuals and as cvxpy constraints.

Points are world-frame 3-vectors (metres).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import NamedTuple

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from cwslib.contacts import Contact
from cwslib.sos import Polynomial

__all__ = [
    "ContactGeometry",
    "Quadric",
    "QuadricGeometry",
    "Sphere",
    "Ellipsoid",
    "Cylinder",
    "ConvexPolyhedron",
    "SupportingPlaneResiduals",
    "random_polyhedron",
    "surface_mesh",
]


def _point(p: ArrayLike) -> NDArray[np.float64]:
    x = np.asarray(p, dtype=float).reshape(3)
    if not np.all(np.isfinite(x)):
        raise ValueError(f"point must be finite, got {x}")
    return x


def _rotation(R: ArrayLike | None) -> NDArray[np.float64]:
    if R is None:
        return np.eye(3)
    M = np.asarray(R, dtype=float).reshape(3, 3)
    if not np.allclose(M.T @ M, np.eye(3), atol=1e-9) or np.linalg.det(M) < 0:
        raise ValueError("rotation must be a proper rotation matrix (R^T R = I, det R = 1)")
    return M


def _unit(v: NDArray[np.float64], what: str) -> NDArray[np.float64]:
    n = float(np.linalg.norm(v))
    if not n > 1e-300:
        raise ValueError(f"{what} is undefined here (zero vector)")
    return v / n


class ContactGeometry(ABC):
    """Admissible contact region ``S_i`` of Eq. (5.27d): the common interface.

    Attributes
    ----------
    centre : ndarray, shape (3,)
        The object's centre, the default torque reference point of the grasp metrics
        (:func:`cwslib.grasp.quality.epsilon_metric`).
    """

    centre: NDArray[np.float64]

    @abstractmethod
    def project(self, p: ArrayLike) -> NDArray[np.float64]:
        """Closest point of the admissible contact surface to ``p``, shape (3,)."""

    @abstractmethod
    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """A point of the surface from its parameters (see the class docstring)."""

    @abstractmethod
    def inward_normal(self, p: ArrayLike) -> NDArray[np.float64]:
        """Unit inward normal at the surface point ``p``, shape (3,)."""

    @abstractmethod
    def sample_surface(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """``n`` points uniform (by area) on the admissible surface, shape (n, 3)."""

    def distance_to_surface(self, p: ArrayLike) -> float:
        """Euclidean distance from ``p`` to the admissible contact surface."""
        x = _point(p)
        return float(np.linalg.norm(x - self.project(x)))

    def contains_on_surface(self, p: ArrayLike, tol: float = 1e-6) -> bool:
        """True when ``p`` lies within ``tol`` (metres) of the admissible surface, Eq. (5.27d)."""
        return self.distance_to_surface(p) <= tol

    def contact(
        self,
        p: ArrayLike,
        mu: float,
        num_edges: int | None = 4,
        tangent: ArrayLike | None = None,
        *,
        project: bool = True,
    ) -> Contact:
        """A :class:`Contact` at ``p`` (projected onto the surface) with the inward normal.

        Parameters
        ----------
        p : array_like, shape (3,)
        mu : float
            Friction coefficient.
        num_edges : int or None
            Edges of the linearized cone (Eq. 3.2, 5.32); ``None`` for the second-order cone.
        tangent : array_like, optional
            Direction of the first cone edge's tangential part.
        project : bool
            Project ``p`` onto the admissible surface first (default).
        """
        x = self.project(p) if project else _point(p)
        return Contact(x, self.inward_normal(x), mu, num_edges, tangent=tangent)

    def contacts(
        self, points: ArrayLike, mu: float, num_edges: int | None = 4, *, project: bool = True
    ) -> list[Contact]:
        """One :meth:`contact` per row of ``points`` (shape (N, 3))."""
        P = np.atleast_2d(np.asarray(points, dtype=float))
        return [self.contact(p, mu, num_edges, project=project) for p in P]


class Quadric(NamedTuple):
    """The quadratic surface equation ``h(p) = p^T Q p + q^T p + q0 = 0``.

    ``h < 0`` inside the solid, so ``grad h = 2 Q p + q`` points outward and the inward unit
    normal of a contact is ``-(2 Q p + q) / |2 Q p + q|``. In a BMI (appendix A.3) the
    normal constraint is bilinear: ``c = -k (2 Q p + q)``, ``k >= 0``, ``c^T c = 1``
    (Eq. 5.29).
    """

    Q: NDArray[np.float64]
    q: NDArray[np.float64]
    q0: float

    def residual(self, p: ArrayLike) -> NDArray[np.float64] | float:
        """``h(p)`` for one point (3,) or many (N, 3)."""
        P = np.atleast_2d(np.asarray(p, dtype=float))
        r = np.einsum("ni,ij,nj->n", P, self.Q, P) + P @ self.q + self.q0
        return r if np.ndim(p) > 1 else float(r[0])

    def gradient(self, p: ArrayLike) -> NDArray[np.float64]:
        """``2 Q p + q``, an outward normal of the level set through ``p``."""
        return 2.0 * self.Q @ _point(p) + self.q

    def polynomial(self) -> Polynomial:
        """``h`` as a :class:`cwslib.sos.Polynomial` in the 3 indeterminates ``p``."""
        return Polynomial.quadratic(self.Q, self.q, self.q0)


class QuadricGeometry(ContactGeometry):
    """A contact surface given by a quadric equality and linear inequalities.

    Subclasses define :meth:`quadric` and, when the admissible region is a band of the
    surface, :meth:`linear_inequalities` (``G p <= g``).
    """

    @abstractmethod
    def quadric(self) -> Quadric:
        """The surface equation ``p^T Q p + q^T p + q0 = 0`` in world coordinates."""

    def linear_inequalities(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Linear constraints ``G p <= g`` of the admissible region (none by default)."""
        return np.zeros((0, 3)), np.zeros(0)

    def inward_normal(self, p: ArrayLike) -> NDArray[np.float64]:
        """``-(2 Q p + q) / |2 Q p + q|``: the inward normal of the level set through ``p``."""
        return -_unit(self.quadric().gradient(p), "the surface normal")


class Sphere(QuadricGeometry):
    """Sphere ``|p - c|^2 = r^2`` (Sec. 5.3.3).

    ``surface_point(d)`` is ``c + r d / |d|`` for a direction ``d`` (3,).

    Parameters
    ----------
    centre : array_like, shape (3,)
    radius : float
    """

    def __init__(self, centre: ArrayLike, radius: float) -> None:
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be > 0, got {radius}")
        self.centre = _point(centre)
        self.radius = float(radius)

    def quadric(self) -> Quadric:
        """``|p|^2 - 2 c^T p + |c|^2 - r^2 = 0``."""
        c = self.centre
        return Quadric(np.eye(3), -2.0 * c, float(c @ c - self.radius**2))

    def project(self, p: ArrayLike) -> NDArray[np.float64]:
        """Radial projection ``c + r (p - c) / |p - c|`` (``+x`` at the centre)."""
        d = _point(p) - self.centre
        n = np.linalg.norm(d)
        u = d / n if n > 1e-300 else np.array([1.0, 0.0, 0.0])
        return self.centre + self.radius * u

    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """``c + r d / |d|`` for the direction ``d = params`` (3,)."""
        return self.centre + self.radius * _unit(_point(params), "the direction")

    def sample_surface(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """Uniform points on the sphere (normalized Gaussian directions)."""
        u = rng.standard_normal((n, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        return self.centre + self.radius * u

    def __repr__(self) -> str:
        return f"Sphere(centre={self.centre.tolist()}, radius={self.radius})"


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


def _closest_on_ellipse(e: NDArray, y: NDArray) -> NDArray:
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


def _closest_on_ellipsoid(e: NDArray, y: NDArray) -> NDArray:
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
            x12 = _closest_on_ellipse(np.array([e1, e2]), np.array([y1, y2]))
            return np.array([0.0, x12[0], x12[1]])
        if y0 > 0:
            x02 = _closest_on_ellipse(np.array([e0, e2]), np.array([y0, y2]))
            return np.array([x02[0], 0.0, x02[1]])
        return np.array([0.0, 0.0, e2])
    denom = np.array([e0 * e0 - e2 * e2, e1 * e1 - e2 * e2])
    numer = np.array([e0 * y0, e1 * y1])
    if numer[0] < denom[0] and numer[1] < denom[1]:
        xde = numer / denom
        discr = 1.0 - float(xde @ xde)
        if discr > 0:
            return np.array([e0 * xde[0], e1 * xde[1], e2 * math.sqrt(discr)])
    x01 = _closest_on_ellipse(np.array([e0, e1]), np.array([y0, y1]))
    return np.array([x01[0], x01[1], 0.0])


class Ellipsoid(QuadricGeometry):
    """Ellipsoid ``(p - c)^T A (p - c) = 1`` with ``A = R diag(1 / a^2) R^T`` (Sec. 5.3.3).

    ``surface_point(u)`` is ``c + R diag(a) u / |u|``: the image of the unit sphere, so a
    BMI can write the surface as ``p = c + R diag(a) u`` with ``u^T u = 1``.

    Parameters
    ----------
    centre : array_like, shape (3,)
    semi_axes : array_like, shape (3,)
        Semi-axis lengths ``a`` along the columns of ``rotation``.
    rotation : array_like, shape (3, 3), optional
        Orientation ``R`` of the principal axes (identity by default).
    """

    def __init__(
        self, centre: ArrayLike, semi_axes: ArrayLike, rotation: ArrayLike | None = None
    ) -> None:
        a = np.asarray(semi_axes, dtype=float).reshape(3)
        if not (np.all(np.isfinite(a)) and np.all(a > 0)):
            raise ValueError(f"semi_axes must be > 0, got {a}")
        self.centre = _point(centre)
        self.semi_axes = a
        self.rotation = _rotation(rotation)

    @property
    def shape_matrix(self) -> NDArray[np.float64]:
        """``A = R diag(1 / a^2) R^T``."""
        R = self.rotation
        return R @ np.diag(1.0 / self.semi_axes**2) @ R.T

    def quadric(self) -> Quadric:
        """``(p - c)^T A (p - c) - 1 = 0`` expanded."""
        A, c = self.shape_matrix, self.centre
        return Quadric(A, -2.0 * A @ c, float(c @ A @ c - 1.0))

    def project(self, p: ArrayLike) -> NDArray[np.float64]:
        """Exact closest point on the ellipsoid (inside or outside), Eberly's bisection."""
        y = self.rotation.T @ (_point(p) - self.centre)
        order = np.argsort(-self.semi_axes, kind="stable")
        x_sorted = _closest_on_ellipsoid(self.semi_axes[order], np.abs(y[order]))
        x = np.empty(3)
        x[order] = x_sorted
        x = np.where(y < 0, -x, x)
        return self.centre + self.rotation @ x

    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """``c + R diag(a) u / |u|`` for ``u = params`` (3,)."""
        u = _unit(_point(params), "the parameter vector")
        return self.centre + self.rotation @ (self.semi_axes * u)

    def sample_surface(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """Area-uniform points: ``diag(a) u`` of uniform ``u``, accepted with ``a_min |u/a|``.

        The area element of ``x = diag(a) u`` is ``prod(a) |diag(a)^-1 u|`` times the
        sphere's (Nanson's formula), so this rejection sampling is exact.
        """
        a = self.semi_axes
        out: list[NDArray] = []
        count = 0
        while count < n:
            m = max(16, 2 * (n - count))
            u = rng.standard_normal((m, 3))
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            keep = rng.random(m) < a.min() * np.linalg.norm(u / a, axis=1)
            out.append(u[keep])
            count += int(keep.sum())
        U = np.vstack(out)[:n]
        return self.centre + (U * a) @ self.rotation.T

    def __repr__(self) -> str:
        return f"Ellipsoid(centre={self.centre.tolist()}, semi_axes={self.semi_axes.tolist()})"


class Cylinder(QuadricGeometry):
    """Side surface of a cylinder with a grasp band (Sec. 5.3.3, Fig. 5-6).

    In the cylinder frame (origin at ``centre``, axis the third column of ``rotation``) the
    surface is ``x^2 + y^2 = r^2``; the admissible region is ``z_lo <= z <= z_hi``.
    ``surface_point((theta, z))`` is ``centre + R (r cos theta, r sin theta, z)``.

    Parameters
    ----------
    centre : array_like, shape (3,)
    radius : float
    height : float
        Full height; the solid spans ``|z| <= height / 2``.
    rotation : array_like, shape (3, 3), optional
    band : (float, float), optional
        ``(z_lo, z_hi)`` of the grasp band, within ``[-height/2, height/2]`` (the whole side
        surface by default).
    """

    def __init__(
        self,
        centre: ArrayLike,
        radius: float,
        height: float,
        rotation: ArrayLike | None = None,
        band: tuple[float, float] | None = None,
    ) -> None:
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be > 0, got {radius}")
        if not (np.isfinite(height) and height > 0):
            raise ValueError(f"height must be > 0, got {height}")
        h2 = 0.5 * float(height)
        lo, hi = (-h2, h2) if band is None else (float(band[0]), float(band[1]))
        if not (-h2 - 1e-12 <= lo <= hi <= h2 + 1e-12):
            raise ValueError(f"band {(lo, hi)} must satisfy -h/2 <= z_lo <= z_hi <= h/2")
        self.centre = _point(centre)
        self.radius = float(radius)
        self.height = float(height)
        self.rotation = _rotation(rotation)
        self.band = (lo, hi)

    @property
    def axis(self) -> NDArray[np.float64]:
        """Unit axis (third column of ``rotation``)."""
        return self.rotation[:, 2]

    def quadric(self) -> Quadric:
        """``(p - c)^T R diag(1, 1, 0) R^T (p - c) - r^2 = 0`` expanded."""
        R, c = self.rotation, self.centre
        Q = R @ np.diag([1.0, 1.0, 0.0]) @ R.T
        return Quadric(Q, -2.0 * Q @ c, float(c @ Q @ c - self.radius**2))

    def linear_inequalities(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The band ``z_lo <= axis^T (p - c) <= z_hi`` as ``G p <= g`` (2 rows)."""
        a, c = self.axis, self.centre
        G = np.stack([a, -a])
        g = np.array([self.band[1] + a @ c, -self.band[0] - a @ c])
        return G, g

    def project(self, p: ArrayLike) -> NDArray[np.float64]:
        """Exact closest point of the band: radial in the cross-section, ``z`` clamped."""
        y = self.rotation.T @ (_point(p) - self.centre)
        rho = math.hypot(y[0], y[1])
        u = y[:2] / rho if rho > 1e-300 else np.array([1.0, 0.0])
        z = min(max(y[2], self.band[0]), self.band[1])
        return self.centre + self.rotation @ np.array([self.radius * u[0], self.radius * u[1], z])

    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """``centre + R (r cos theta, r sin theta, z)`` for ``params = (theta, z)``."""
        theta, z = np.asarray(params, dtype=float).reshape(2)
        local = np.array([self.radius * math.cos(theta), self.radius * math.sin(theta), z])
        return self.centre + self.rotation @ local

    def sample_surface(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """Uniform angle and uniform height within the band."""
        theta = rng.uniform(0.0, 2.0 * np.pi, n)
        z = rng.uniform(self.band[0], self.band[1], n)
        local = np.stack([self.radius * np.cos(theta), self.radius * np.sin(theta), z], axis=1)
        return self.centre + local @ self.rotation.T

    def __repr__(self) -> str:
        return (
            f"Cylinder(centre={self.centre.tolist()}, radius={self.radius}, "
            f"height={self.height}, band={self.band})"
        )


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
    """Orthonormal ``(u, v)`` with ``u x v = n``."""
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

        # facet polygons (CCW about the outward normal) and their shrunk regions
        self._bases: list[tuple[NDArray, NDArray]] = []
        self._poly2d: list[NDArray] = []
        self._shrunk2d: list[NDArray] = []
        self.facet_vertices: list[NDArray] = []
        self.shrunk_facet_vertices: list[NDArray] = []
        for n, b, idx in zip(normals, offsets, members, strict=True):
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

        # the shrunk polyhedron P_s (Eq. 5.36)
        Vs = np.vstack(self.shrunk_facet_vertices)
        hs = ConvexHull(Vs)
        self.A_s, self.b_s, _ = _merge_facets(hs, scale)

        # volume centroid (tetrahedra from an interior point)
        o = V.mean(axis=0)
        T = V[hull.simplices]
        vol = np.abs(np.einsum("ij,ij->i", T[:, 0] - o, np.cross(T[:, 1] - o, T[:, 2] - o))) / 6
        self.volume = float(vol.sum())
        vc = (vol[:, None] * (T.sum(axis=1) + o) / 4.0).sum(axis=0) / self.volume
        self.centre = vc if centre is None else _point(centre)

        # facet areas of the admissible regions (for sampling)
        self._tri: list[tuple[int, NDArray]] = []
        areas = []
        for k, S2 in enumerate(self._shrunk2d):
            for j in range(1, len(S2) - 1):
                tri = np.stack([S2[0], S2[j], S2[j + 1]])
                e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
                areas.append(0.5 * abs(e1[0] * e2[1] - e1[1] * e2[0]))
                self._tri.append((k, tri))
        self._tri_areas = np.array(areas)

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
        """A box ``centre + R [-h, h]`` with half-extents ``h`` (3,)."""
        h = np.asarray(half_extents, dtype=float).reshape(3)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        V = (signs * h) @ _rotation(rotation).T + _point(centre)
        return cls(V, shrink=shrink, centre=centre)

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
        x = _point(p)
        return int(np.argmin(np.abs(self.facet_normals @ x - self.facet_offsets)))

    def project_to_facet(self, p: ArrayLike, k: int, admissible: bool = True) -> NDArray:
        """Closest point to ``p`` of facet ``k`` (of its shrunk region if ``admissible``)."""
        x = _point(p)
        u, v = self._bases[k]
        poly = self._shrunk2d[k] if admissible else self._poly2d[k]
        y = _closest_in_polygon(poly, np.array([x @ u, x @ v]))
        return self.facet_normals[k] * self.facet_offsets[k] + y[0] * u + y[1] * v

    # ----- interface ----------------------------------------------------------------
    def project(self, p: ArrayLike, admissible: bool = True) -> NDArray[np.float64]:
        """Closest point of the admissible region (union of shrunk facets) to ``p``.

        With ``admissible=False``, the closest point of the whole boundary.
        """
        x = _point(p)
        C = np.array([self.project_to_facet(x, k, admissible) for k in range(self.num_facets)])
        return C[np.argmin(np.linalg.norm(C - x, axis=1))]

    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """Boundary point ``centre + t d`` on the ray from the centre along ``d = params``."""
        d = _unit(_point(params), "the direction")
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
        x, cv = _point(p), _point(c)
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


def _grid_triangles(nu: int, nv: int) -> NDArray[np.int64]:
    """Triangles of an ``nu x nv`` vertex grid (row-major), two per cell."""
    idx = np.arange(nu * nv).reshape(nu, nv)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def surface_mesh(
    geometry: ContactGeometry, resolution: int = 24
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A triangle mesh of the object's surface, for drawing (Fig. 5-8, 5-14 to 5-19).

    Sphere and ellipsoid: a latitude-longitude grid; cylinder: the whole side surface
    (``|z| <= height / 2``); polyhedron: a fan per facet polygon.

    Parameters
    ----------
    geometry : Sphere, Ellipsoid, Cylinder or ConvexPolyhedron
    resolution : int
        Grid lines per angle (quadrics).

    Returns
    -------
    (vertices (N, 3), triangles (M, 3) of vertex indices)
    """
    n = max(int(resolution), 4)
    if isinstance(geometry, ConvexPolyhedron):
        V, T = [], []
        for P in geometry.facet_vertices:
            base = sum(len(v) for v in V)
            V.append(np.asarray(P, float))
            T += [[base, base + k, base + k + 1] for k in range(1, len(P) - 1)]
        return np.vstack(V), np.asarray(T, dtype=np.int64)
    if isinstance(geometry, Sphere | Ellipsoid):
        th, ph = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 2 * np.pi, 2 * n),
                             indexing="ij")
        U = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)
        U = U.reshape(-1, 3)
        if isinstance(geometry, Sphere):
            V = geometry.centre + geometry.radius * U
        else:
            V = geometry.centre + (U * geometry.semi_axes) @ geometry.rotation.T
        return V, _grid_triangles(n, 2 * n)
    if isinstance(geometry, Cylinder):
        z, ph = np.meshgrid(np.linspace(-geometry.height / 2, geometry.height / 2, n // 2),
                            np.linspace(0, 2 * np.pi, 2 * n), indexing="ij")
        L = np.stack([geometry.radius * np.cos(ph), geometry.radius * np.sin(ph), z], -1)
        V = geometry.centre + L.reshape(-1, 3) @ geometry.rotation.T
        return V, _grid_triangles(n // 2, 2 * n)
    raise TypeError(f"no mesh for {type(geometry).__name__}")
