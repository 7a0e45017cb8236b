"""Point contacts and their friction models (thesis Sec. 3.1, Eq. 3.1-3.3)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.geometry import tangent_basis

__all__ = ["Contact", "friction_cone_edges"]


def friction_cone_edges(
    normal: ArrayLike, mu: float, num_edges: int, tangent: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Unit edges of the linearized friction cone, Eq. (3.2).

    Edge ``k`` is ``[mu cos t_k, mu sin t_k, 1]`` in the contact frame ``(t1, t2, n)`` of
    :func:`cwslib.geometry.tangent_basis`, scaled to unit length, ``t_k = 2 pi k / num_edges``.
    The polygonal cone is inscribed in the second-order cone of Eq. (3.1).

    Returns
    -------
    ndarray, shape (num_edges, 3)
    """
    if num_edges < 3:
        raise ValueError(f"num_edges must be >= 3, got {num_edges}")
    t1, t2, n = tangent_basis(normal, tangent)
    theta = 2.0 * np.pi * np.arange(num_edges) / num_edges
    edges = n[None, :] + mu * (np.cos(theta)[:, None] * t1 + np.sin(theta)[:, None] * t2)
    return edges / math.sqrt(1.0 + mu * mu)


@dataclass(frozen=True, eq=False)
class Contact:
    """A point contact with Coulomb friction.

    Parameters
    ----------
    position : array_like, shape (3,)
        Contact point in the world frame, metres.
    normal : array_like, shape (3,)
        Direction of the normal contact force (into the robot), normalized on construction.
    mu : float
        Friction coefficient, >= 0.
    num_edges : int or None
        Edges of the linearized cone (Eq. 3.2); ``None`` is the second-order cone (Eq. 3.1).
    max_force : float or None
        When given, the bounded set of Eq. (3.3): ``ConvexHull(0, max_force * e_k)`` for a
        linearized cone; for a second-order cone, the cone capped where the force on its
        boundary reaches ``max_force`` (the convex hull of 0 and that circle).
    tangent : array_like or None
        Direction of edge 0's tangential part (projected onto the contact plane). Defaults
        to the world x axis projected (y when the normal is near x).
    """

    position: NDArray[np.float64]
    normal: NDArray[np.float64]
    mu: float
    num_edges: int | None = 4
    max_force: float | None = None
    tangent: NDArray[np.float64] = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        p = np.asarray(self.position, dtype=float).reshape(3)
        if not np.all(np.isfinite(p)):
            raise ValueError(f"contact position must be finite, got {p}")
        t1, _, n = tangent_basis(self.normal, self.tangent)
        if not (np.isfinite(self.mu) and self.mu >= 0):
            raise ValueError(f"mu must be a finite number >= 0, got {self.mu}")
        if self.num_edges is not None and int(self.num_edges) < 3:
            raise ValueError(f"num_edges must be >= 3 (or None), got {self.num_edges}")
        if self.max_force is not None and not (self.max_force > 0):
            raise ValueError(f"max_force must be > 0 (or None), got {self.max_force}")
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "normal", n)
        object.__setattr__(self, "tangent", t1)
        object.__setattr__(self, "mu", float(self.mu))
        if self.num_edges is not None:
            object.__setattr__(self, "num_edges", int(self.num_edges))
        if self.max_force is not None:
            object.__setattr__(self, "max_force", float(self.max_force))

    @property
    def is_linearized(self) -> bool:
        """True for a polyhedral cone (Eq. 3.2), False for the second-order cone (Eq. 3.1)."""
        return self.num_edges is not None

    @property
    def is_bounded(self) -> bool:
        """True when the contact force is bounded by ``max_force`` (Eq. 3.3)."""
        return self.max_force is not None

    @property
    def edges(self) -> NDArray[np.float64]:
        """Unit edges of the linearized cone, shape ``(num_edges, 3)`` (Eq. 3.2)."""
        if self.num_edges is None:
            raise ValueError("a second-order cone has no edges; use Contact.linearized(n)")
        return friction_cone_edges(self.normal, self.mu, self.num_edges, self.tangent)

    def linearized(self, num_edges: int, circumscribed: bool = False) -> Contact:
        """A linearized stand-in for this contact's second-order cone.

        ``circumscribed=False`` gives the inscribed polygonal cone (edges on the cone);
        ``circumscribed=True`` the polygonal cone whose faces touch the cone, i.e. friction
        ``mu / cos(pi / num_edges)``. A bounded contact keeps the height of its cap, so the
        inscribed set is inside and the circumscribed one contains the capped cone.
        """
        mu = self.mu / math.cos(math.pi / num_edges) if circumscribed else self.mu
        max_force = self.max_force
        if max_force is not None:
            max_force *= math.sqrt((1 + mu * mu) / (1 + self.mu * self.mu))
        return Contact(self.position, self.normal, mu, num_edges, max_force, self.tangent)

    def transformed(self, rotation: ArrayLike, translation: ArrayLike) -> Contact:
        """The same contact after the rigid motion ``x -> R x + t``."""
        R = np.asarray(rotation, dtype=float)
        return Contact(
            R @ self.position + np.asarray(translation, dtype=float),
            R @ self.normal,
            self.mu,
            self.num_edges,
            self.max_force,
            R @ self.tangent,
        )

    def key(self) -> tuple:
        """A hashable key identifying the contact's wrench set (for caches); computed once
        (the contact is frozen)."""
        cached = self.__dict__.get("_key")
        if cached is not None:
            return cached
        key = (
            tuple(np.round(self.position, 12)),
            tuple(np.round(self.normal, 12)),
            tuple(np.round(self.tangent, 12)),
            round(self.mu, 12),
            self.num_edges,
            self.max_force,
        )
        object.__setattr__(self, "_key", key)
        return key

    def __repr__(self) -> str:
        return (
            f"Contact(position={self.position.tolist()}, normal={self.normal.tolist()}, "
            f"mu={self.mu}, num_edges={self.num_edges}, max_force={self.max_force})"
        )
