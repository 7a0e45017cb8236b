"""Quadric contact surfaces: sphere, ellipsoid and cylinder band (thesis Sec. 5.3.3, Eq. 5.27d).

Each is a :class:`cwslib.contact_geometry.ContactGeometry` whose surface is the quadric
equality ``p^T Q p + q^T p + q0 = 0`` of :meth:`QuadricGeometry.quadric` (sphere:
``|p - c|^2 = r^2``; ellipsoid: ``(p - c)^T A (p - c) = 1``; cylinder: ``x^2 + y^2 = r^2`` in
its frame), whose gradient ``2 Q p + q`` is an outward normal, plus linear inequalities
``G p <= g`` (the cylinder's grasp band ``z_lo <= z <= z_hi``): the constraint data of the BMI
of appendix A.3 (:mod:`cwslib.grasp.synthesis`).
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contact_geometry import ContactGeometry, as_point, as_rotation, unit_vector
from cwslib.grasp.closest_point import closest_on_ellipsoid
from cwslib.sos import Polynomial

__all__ = ["Quadric", "QuadricGeometry", "Sphere", "Ellipsoid", "Cylinder"]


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
        return 2.0 * self.Q @ as_point(p) + self.q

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
        return -unit_vector(self.quadric().gradient(p), "the surface normal")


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
        self.centre = as_point(centre)
        self.radius = float(radius)

    def quadric(self) -> Quadric:
        """``|p|^2 - 2 c^T p + |c|^2 - r^2 = 0``."""
        c = self.centre
        return Quadric(np.eye(3), -2.0 * c, float(c @ c - self.radius**2))

    def project(self, p: ArrayLike) -> NDArray[np.float64]:
        """Radial projection ``c + r (p - c) / |p - c|`` (``+x`` at the centre)."""
        d = as_point(p) - self.centre
        n = np.linalg.norm(d)
        u = d / n if n > 1e-300 else np.array([1.0, 0.0, 0.0])
        return self.centre + self.radius * u

    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """``c + r d / |d|`` for the direction ``d = params`` (3,)."""
        return self.centre + self.radius * unit_vector(as_point(params), "the direction")

    def sample_surface(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """Uniform points on the sphere (normalized Gaussian directions)."""
        u = rng.standard_normal((n, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        return self.centre + self.radius * u

    def __repr__(self) -> str:
        return f"Sphere(centre={self.centre.tolist()}, radius={self.radius})"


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
        self.centre = as_point(centre)
        self.semi_axes = a
        self.rotation = as_rotation(rotation)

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
        y = self.rotation.T @ (as_point(p) - self.centre)
        order = np.argsort(-self.semi_axes, kind="stable")
        x_sorted = closest_on_ellipsoid(self.semi_axes[order], np.abs(y[order]))
        x = np.empty(3)
        x[order] = x_sorted
        x = np.where(y < 0, -x, x)
        return self.centre + self.rotation @ x

    def surface_point(self, params: ArrayLike) -> NDArray[np.float64]:
        """``c + R diag(a) u / |u|`` for ``u = params`` (3,)."""
        u = unit_vector(as_point(params), "the parameter vector")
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
        self.centre = as_point(centre)
        self.radius = float(radius)
        self.height = float(height)
        self.rotation = as_rotation(rotation)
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
        y = self.rotation.T @ (as_point(p) - self.centre)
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
