"""Contact surfaces of the posture problem: planes, stepping stones, robot contacts (Sec. 5.4).

A contact of the posture problem (:class:`PostureContact`) puts points of a robot frame on a
:class:`PlanarSurface` (fixed normal, optional region ``A x <= b``) or on a
:class:`~cwslib.polyhedron.ConvexPolyhedron` whose contact facet is searched with the
supporting-hyperplane constraints Eq. (5.34)-(5.36), e.g. a :func:`stepping_stone`.
:func:`shortest_arc_rotation` orients the friction cone about a searched normal.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.geometry import tangent_basis
from cwslib.polyhedron import ConvexPolyhedron

__all__ = [
    "PlanarSurface",
    "PostureContact",
    "Surface",
    "shortest_arc_rotation",
    "stepping_stone",
]


def shortest_arc_rotation(c: Any) -> Any:
    """Rotation taking ``e_z`` to the unit vector ``c`` by the shortest arc.

    ``R = I + K + K^2 / (1 + c_z)`` with ``K = [e_z x c]_x``; smooth except at ``c = -e_z``.
    Its columns ``(t1, t2, c)`` orient the friction cone of a contact whose normal ``c`` is a
    decision variable (facet search), the same frame as :func:`cwslib.geometry.tangent_basis`
    with ``tangent = t1``. Works on numpy arrays and casadi expressions.
    """
    if isinstance(c, ca.SX | ca.MX | ca.DM):
        K = ca.vertcat(ca.horzcat(0, 0, c[0]), ca.horzcat(0, 0, c[1]), ca.horzcat(-c[0], -c[1], 0))
        return ca.SX.eye(3) + K + ca.mtimes(K, K) / (1 + c[2])
    c = np.asarray(c, dtype=float).reshape(3)
    K = np.array([[0.0, 0.0, c[0]], [0.0, 0.0, c[1]], [-c[0], -c[1], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c[2])


@dataclass(frozen=True)
class PlanarSurface:
    """A flat contact surface ``{x : n^T (x - x0) = 0}``, optionally limited to ``A x <= b``.

    Parameters
    ----------
    point : array_like, shape (3,)
        A point ``x0`` of the plane.
    normal : array_like, shape (3,)
        Unit normal pointing out of the surface, towards the robot: the friction cone axis of
        a contact on it (:attr:`cwslib.contacts.Contact.normal`).
    A, b : array_like, optional
        Admissible region of the contact points, world frame (e.g. the extent of a table).
    """

    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    A: NDArray[np.float64] | None = None
    b: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        n = np.asarray(self.normal, dtype=float).reshape(3)
        object.__setattr__(self, "normal", n / np.linalg.norm(n))
        object.__setattr__(self, "point", np.asarray(self.point, dtype=float).reshape(3))
        if (self.A is None) != (self.b is None):
            raise ValueError("give both A and b, or neither")
        if self.A is not None:
            A = np.asarray(self.A, dtype=float).reshape(-1, 3)
            b = np.asarray(self.b, dtype=float).reshape(-1)
            if len(A) != len(b):
                raise ValueError("A and b have different numbers of rows")
            object.__setattr__(self, "A", A)
            object.__setattr__(self, "b", b)

    @classmethod
    def horizontal(
        cls,
        height: float = 0.0,
        x: tuple[float, float] | None = None,
        y: tuple[float, float] | None = None,
    ) -> PlanarSurface:
        """The plane ``z = height`` (normal ``+z``), optionally limited to a box in x and y."""
        rows, rhs = [], []
        for axis, lim in ((0, x), (1, y)):
            if lim is not None:
                e = np.eye(3)[axis]
                rows += [e, -e]
                rhs += [lim[1], -lim[0]]
        A = np.array(rows) if rows else None
        b = np.array(rhs) if rows else None
        return cls(np.array([0.0, 0.0, height]), np.array([0.0, 0.0, 1.0]), A, b)

    def tangents(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """In-plane unit vectors ``(t1, t2)`` of :func:`cwslib.geometry.tangent_basis`."""
        t1, t2, _ = tangent_basis(self.normal)
        return t1, t2


def stepping_stone(
    centre_xy: ArrayLike,
    top_half: float = 0.03,
    bottom_half: float = 0.09,
    height: float = 0.05,
    shrink: float = 0.3,
    yaw: float = 0.0,
) -> ConvexPolyhedron:
    """A stepping stone: square frustum from ``z = 0`` to ``z = height`` (Sec. 5.4.2).

    The top facet is a square of half side ``top_half``, the four side facets slant down to a
    square of half side ``bottom_half`` on the ground; every facet's admissible region is
    shrunk by ``shrink`` (Fig. 5-4) for the supporting-hyperplane search, Eq. (5.34)-(5.36).
    """
    c = np.asarray(centre_xy, dtype=float).reshape(2)
    cz, sz = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[cz, -sz], [sz, cz]])
    sq = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)
    top = np.hstack([c + top_half * sq @ Rz.T, np.full((4, 1), height)])
    bot = np.hstack([c + bottom_half * sq @ Rz.T, np.zeros((4, 1))])
    return ConvexPolyhedron(np.vstack([top, bot]), shrink=shrink)


#: A contact surface: a fixed plane, or a polyhedron whose contact facet is searched.
Surface = PlanarSurface | ConvexPolyhedron


@dataclass(frozen=True)
class PostureContact:
    """A contact of the posture problem: points of a robot frame on an environment surface.

    Parameters
    ----------
    frame : str
        Pinocchio frame carrying the contact points.
    surface : PlanarSurface or ConvexPolyhedron
        A fixed plane (constant contact normal), or a convex polyhedron whose contact facet
        is searched with the supporting-hyperplane constraints Eq. (5.34)-(5.36) (single
        point contacts only; the normal is then a decision variable).
    mu : float
        Friction coefficient.
    num_edges : int
        Edges of the linearized friction cone (Eq. 3.2).
    max_force : float or None
        Bounded contact force polytope ``ConvexHull(0, max_force e_k)`` (Eq. 3.3, 5.46).
    points : array_like, shape (k, 3)
        Contact points in the frame (default: its origin); e.g. the four sole corners.
    align : bool
        Constrain the frame's z axis to the surface normal (a flat sole), planar surfaces only.
    min_normal_z : float
        Facet search: lower bound on the z component of the contact normal (rules out the
        stone's bottom facet and the singularity of :func:`shortest_arc_rotation`).
    radius : float
        Radius of a round foot: ``points`` are then the centres of its collision sphere and
        the contact point is ``centre - radius n`` (``n`` the surface or searched facet
        normal), the point where the collision geometry touches the surface.
    side_axis : array_like, shape (3,), optional
        For a foot that is round only about one axis (Solo-12's wheel-shaped foot, a sphere
        cut by two planes normal to this frame axis): keep ``|n . R side_axis| <=
        max_side_cos`` so that the surface touches the round rim, where the contact point
        is ``centre - radius n`` (outside that cone of normals the flat side would touch).
    max_side_cos : float
        See ``side_axis``.
    label : str
        Name in reports (default: ``frame``).
    role : str
        What the contact is (``"foot"``, ``"hand"``; free text, for reports and scenes).
    keep_out : array_like, shape (k, 4)
        Rows ``(x, y, z, h)``: points of the frame (e.g. along a shank) that stay at least
        ``h`` on the robot's side of the contact plane (the surface's plane, or the searched
        supporting plane Eq. 5.34-5.35, outside of which the whole polyhedron lies), so that
        the limb does not dig into the surface next to its foot.
    """

    frame: str
    surface: Surface
    mu: float = 1.0
    num_edges: int = 4
    max_force: float | None = None
    points: NDArray[np.float64] = field(default_factory=lambda: np.zeros((1, 3)))
    align: bool = False
    min_normal_z: float = 0.3
    radius: float = 0.0
    side_axis: NDArray[np.float64] | None = None
    max_side_cos: float = 1.0
    label: str = ""
    role: str = "foot"
    keep_out: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 4)))

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float).reshape(-1, 3)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "keep_out", np.asarray(self.keep_out, float).reshape(-1, 4))
        if self.is_facet_search and (len(pts) != 1 or self.align):
            raise ValueError("facet-search contacts are single points without alignment")
        if self.radius < 0:
            raise ValueError(f"radius must be >= 0, got {self.radius}")
        if self.side_axis is not None:
            a = np.asarray(self.side_axis, dtype=float).reshape(3)
            object.__setattr__(self, "side_axis", a / np.linalg.norm(a))
        if not self.label:
            object.__setattr__(self, "label", self.frame)

    def facet_of(self, centre: ArrayLike) -> int:
        """Facet of a facet-search contact whose sphere centre (or contact point, radius 0)
        is ``centre``: the admissible facet (normal z >= :attr:`min_normal_z`) of largest
        signed distance. For a sphere resting inside facet ``k``'s region this is ``k``
        (distance ``radius`` there, less to every other plane)."""
        poly = self.surface
        if not isinstance(poly, ConvexPolyhedron):
            raise TypeError("facet_of needs a facet-search contact")
        d = poly.facet_normals @ np.asarray(centre, dtype=float).reshape(3) - poly.facet_offsets
        d[poly.facet_normals[:, 2] < self.min_normal_z] = -np.inf
        return int(np.argmax(d))

    @property
    def is_facet_search(self) -> bool:
        """True when the contact facet of a polyhedron is a decision (Eq. 5.34-5.36)."""
        return isinstance(self.surface, ConvexPolyhedron)

