"""The admissible contact region ``S_i`` of Eq. (5.27d): the interface of every contact geometry.

A geometry of the grasped object (the quadrics of :mod:`cwslib.grasp.quadrics`, the polyhedra
of :mod:`cwslib.polyhedron`) is usable numerically and when writing optimization constraints:

* ``project(p)``: the closest point of the admissible contact surface to ``p``;
* ``surface_point(params)``: a point of the surface from a parametrization (documented per
  class);
* ``inward_normal(p)``: the unit inward surface normal (the friction-cone axis of a contact
  pushing on the object, :attr:`cwslib.contacts.Contact.normal`);
* ``contains_on_surface(p, tol)``: ``p`` is within ``tol`` of the admissible surface;
* ``sample_surface(n, rng)``: points drawn uniformly (by area) from the admissible surface;
* ``contact(p, mu, num_edges)``: a :class:`cwslib.contacts.Contact` at ``p`` with the inward
  normal.

Points are world-frame 3-vectors (metres). This module needs numpy only (no solver), so the
polyhedra stay importable by the simulator.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact

__all__ = ["ContactGeometry", "as_point", "as_rotation", "unit_vector"]


def as_point(p: ArrayLike) -> NDArray[np.float64]:
    """``p`` as a finite float 3-vector; ``ValueError`` otherwise."""
    x = np.asarray(p, dtype=float).reshape(3)
    if not np.all(np.isfinite(x)):
        raise ValueError(f"point must be finite, got {x}")
    return x


def as_rotation(R: ArrayLike | None) -> NDArray[np.float64]:
    """``R`` as a proper 3x3 rotation matrix (identity for None); ``ValueError`` otherwise."""
    if R is None:
        return np.eye(3)
    M = np.asarray(R, dtype=float).reshape(3, 3)
    if not np.allclose(M.T @ M, np.eye(3), atol=1e-9) or np.linalg.det(M) < 0:
        raise ValueError("rotation must be a proper rotation matrix (R^T R = I, det R = 1)")
    return M


def unit_vector(v: NDArray[np.float64], what: str) -> NDArray[np.float64]:
    """``v / |v|``; ``ValueError`` naming ``what`` for a zero vector."""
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
        x = as_point(p)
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
        x = self.project(p) if project else as_point(p)
        return Contact(x, self.inward_normal(x), mu, num_edges, tangent=tangent)

    def contacts(
        self, points: ArrayLike, mu: float, num_edges: int | None = 4, *, project: bool = True
    ) -> list[Contact]:
        """One :meth:`contact` per row of ``points`` (shape (N, 3))."""
        P = np.atleast_2d(np.asarray(points, dtype=float))
        return [self.contact(p, mu, num_edges, project=project) for p in P]
