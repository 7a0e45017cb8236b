"""The contact wrench set: generators, Minkowski sums, H-representation (Eq. 3.4-3.8, 4.2-4.3).

The CWS of linearized contacts is ``K_1 + ... + K_n1 + P_1 + ... + P_n2`` (Eq. 3.8): cones
spanned by the wrench rays ``[e; p x e]`` of unbounded contacts (Eq. 3.5) plus polytopes with
vertices ``{0, max_force [e; p x e]}`` of bounded contacts (Eq. 3.7). Its H-representation
``{w : A w <= b}`` (Eq. 4.3) comes from the double-description method (pycddlib). Float cdd
can silently drop facets of nearly degenerate stances (e.g. feet tilted by 1e-5 rad), so for
pointed cones the facets are also computed by qhull on a slice of the cone, and the rows of
both that every generator satisfies are kept; cones containing a line use cdd alone.

Both work in a normalized frame: the origin moved to the contacts' centroid, torques divided by
the contacts' spread and forces by the largest force bound, so every generator is O(1). The rows
are mapped back to the world frame and normalized to unit length.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass

import cdd
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import null_space
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from cwslib.contacts import Contact
from cwslib.errors import CWSError, DegenerateWrenchSetError, EmptyContactSetError
from cwslib.geometry import force_to_wrench, wrench_transform

__all__ = [
    "ContactWrenchSet",
    "contact_wrench_set",
    "wrench_rays",
    "wrench_vertices",
    "normalizing_transform",
    "hrep_from_generators",
    "hrep_from_generators_qhull",
]

_MAX_MINKOWSKI_POINTS = 200_000


def wrench_rays(contacts: Sequence[Contact]) -> NDArray[np.float64]:
    """Rays ``[e; p x e]`` of the unbounded linearized contacts (Eq. 3.5, 4.2), shape (R, 6)."""
    rays = [c.edges @ force_to_wrench(c.position).T for c in contacts if not c.is_bounded]
    return np.vstack(rays) if rays else np.zeros((0, 6))


def wrench_vertices(contacts: Sequence[Contact]) -> NDArray[np.float64]:
    """Vertices of the Minkowski sum of the bounded contacts' polytopes (Eq. 3.7, 5.12).

    Every sum of one vertex per bounded contact (the zero vertex included), shape
    ``(prod(n_e + 1), 6)``; ``[[0]*6]`` when no contact is bounded.
    """
    per_contact = [
        np.vstack([np.zeros(6), c.max_force * c.edges @ force_to_wrench(c.position).T])
        for c in contacts
        if c.is_bounded
    ]
    count = int(np.prod([len(v) for v in per_contact])) if per_contact else 1
    if count > _MAX_MINKOWSKI_POINTS:
        raise CWSError(
            f"{count} Minkowski-sum vertices from {len(per_contact)} bounded contacts: too many"
        )
    if not per_contact:
        return np.zeros((1, 6))
    total = np.zeros((1, 6))
    for verts in per_contact:
        total = (total[:, None, :] + verts[None, :, :]).reshape(-1, 6)
    return total


def normalizing_transform(contacts: Sequence[Contact]) -> NDArray[np.float64]:
    """Linear map ``K`` to the normalized wrench frame used for numerics.

    ``K = diag(I/F, I/(F L)) T(-c, I)`` with ``c`` the contacts' centroid, ``L`` their spread
    (at least 1 mm) and ``F`` the largest force bound (1 N when all contacts are unbounded).
    """
    P = np.array([c.position for c in contacts])
    centre = P.mean(axis=0)
    spread = max(float(np.max(np.linalg.norm(P - centre, axis=1))), 1e-3)
    bounds = [c.max_force for c in contacts if c.is_bounded]
    force = max(bounds) if bounds else 1.0
    D = np.diag([1 / force] * 3 + [1 / (force * spread)] * 3)
    return D @ wrench_transform(-centre)


def hrep_from_generators(
    rays: NDArray[np.float64], points: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """H-representation of ``cone(rays) + conv(points)`` by double description.

    Returns
    -------
    A, b : ndarray
        Inequalities ``A x <= b`` with unit-norm rows (trivial rows dropped).
    E : ndarray
        Equalities ``E x = 0`` (rows of cdd's linearity set); non-empty means no interior.
    """
    dim = rays.shape[1] if rays.size else points.shape[1]
    gens = np.vstack(
        [
            np.hstack([np.ones((len(points), 1)), points]),
            np.hstack([np.zeros((len(rays), 1)), rays]),
        ]
    )
    try:
        mat = cdd.matrix_from_array(gens, rep_type=cdd.RepType.GENERATOR)
        poly = cdd.polyhedron_from_matrix(mat)
        ineq = cdd.copy_inequalities(poly)
    except (RuntimeError, ValueError) as exc:  # cdd reports numerical inconsistency this way
        raise CWSError(f"double description failed: {exc}") from exc
    H = np.array(ineq.array, dtype=float).reshape(-1, dim + 1)
    lin = sorted(ineq.lin_set)
    eq_mask = np.zeros(len(H), dtype=bool)
    eq_mask[lin] = True
    b, A = H[:, 0], -H[:, 1:]
    norms = np.linalg.norm(A, axis=1)
    keep = norms > 1e-10
    E = A[eq_mask & keep] / norms[eq_mask & keep, None]
    sel = ~eq_mask & keep
    return A[sel] / norms[sel, None], b[sel] / norms[sel], E


def _homogenize(rays: NDArray, points: NDArray) -> NDArray:
    """Generators of the cone ``{(x, t) : x in t P}`` over ``P = cone(rays) + conv(points)``."""
    return np.vstack([np.hstack([rays, np.zeros((len(rays), 1))]),
                      np.hstack([points, np.ones((len(points), 1))])])


def pointing_direction(G: NDArray, tol: float = 1e-9) -> NDArray | None:
    """A direction ``d`` with ``d . g > 0`` for every generator (rows of ``G``), from an LP;
    ``None`` when the cone contains a line (is not pointed)."""
    Gn = G / np.linalg.norm(G, axis=1, keepdims=True)
    n = G.shape[1]
    res = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.hstack([-Gn, np.ones((len(Gn), 1))]),
                  b_ub=np.zeros(len(Gn)), bounds=[(-1, 1)] * n + [(None, 1)], method="highs")
    if res.status != 0 or -res.fun <= tol:
        return None
    return res.x[:n]


def _cone_facets_qhull(G: NDArray, d: NDArray) -> NDArray:
    """Facet normals ``a`` (``a . g <= 0``) of the pointed full-dimensional cone ``cone(G)``:
    the convex hull (qhull) of the generators scaled onto the hyperplane ``d . x = 1``."""
    P = G / (G @ d)[:, None]
    B = null_space(d[None, :])
    x0 = d / (d @ d)
    hull = ConvexHull((P - x0) @ B)
    e, f = hull.equations[:, :-1] @ B.T, hull.equations[:, -1]
    return e + (f - e @ x0)[:, None] * d[None, :]


def hrep_from_generators_qhull(
    rays: NDArray[np.float64], points: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """``A x <= b`` of ``cone(rays) + conv(points)`` by qhull, or ``None`` when the
    (homogenized) cone contains a line. Unit rows, duplicates of triangulated facets kept."""
    bounded = bool(np.any(np.linalg.norm(points, axis=1) > 0))
    G = _homogenize(rays, points) if bounded else rays
    d = pointing_direction(G)
    if d is None:
        return None
    try:
        F = _cone_facets_qhull(G, d)
    except QhullError as exc:
        raise CWSError(f"qhull failed on the wrench generators: {exc}") from exc
    A, b = (F[:, :-1], -F[:, -1]) if bounded else (F, np.zeros(len(F)))
    norms = np.linalg.norm(A, axis=1)
    keep = norms > 1e-10
    return A[keep] / norms[keep, None], b[keep] / norms[keep]


def _dedupe(A: NDArray, b: NDArray, tol: float = 1e-6) -> tuple[NDArray, NDArray]:
    """Drop rows equal (to ``tol``) to an earlier row."""
    H = np.hstack([A, b[:, None]])
    _, first = np.unique(np.round(H, 9), axis=0, return_index=True)  # exact repeats first
    first.sort()
    A, b, H = A[first], b[first], H[first]
    if len(H) <= 1500:  # vectorized: row i is dropped if an earlier row j is within tol
        close = np.max(np.abs(H[:, None, :] - H[None, :, :]), axis=2) <= tol
        keep = ~np.any(np.tril(close, k=-1), axis=1)
        return A[keep], b[keep]
    kept: list[int] = []
    for i in range(len(H)):
        if not kept or np.min(np.max(np.abs(H[kept] - H[i]), axis=1)) > tol:
            kept.append(i)
    return A[kept], b[kept]


def _sound_rows(A: NDArray, b: NDArray, rays: NDArray, points: NDArray,
                tol: float = 1e-7) -> NDArray[np.bool_]:
    """Rows valid for every generator (``a . r <= tol``, ``a . v <= b + tol``) that are
    facets: tight on generators spanning a hyperplane (others only support a lower face)."""
    G = _homogenize(rays, points)
    slack = G @ np.hstack([A, -b[:, None]]).T  # (generators, rows), <= 0 when valid
    ok = np.max(slack, axis=0) <= tol
    dim = G.shape[1]
    for i in np.flatnonzero(ok):
        tight = G[np.abs(slack[:, i]) <= 1e3 * tol]
        ok[i] = len(tight) >= dim - 1 and np.linalg.matrix_rank(tight, tol=1e-6) >= dim - 1
    return ok


@dataclass(frozen=True, eq=False)
class ContactWrenchSet:
    """A polyhedral contact wrench set ``{w : A w <= b}`` in the world frame (Eq. 4.3).

    Attributes
    ----------
    A : ndarray, shape (m, 6)
        Outward facet normals (unit rows), wrenches as ``[force; torque about the origin]``.
    b : ndarray, shape (m,)
        Offsets; zero for facets through the origin (every facet of a pure cone).
    rays : ndarray, shape (R, 6)
        Generating rays (Eq. 3.5).
    vertices : ndarray, shape (V, 6)
        Generating points of the bounded part (Eq. 5.12), zero included.
    method : str
        ``"cdd"`` (double description only, for sets containing a line) or ``"cdd+qhull"``.

    A set with no rows is the whole wrench space (e.g. squeezing hands with enough force).
    """

    A: NDArray[np.float64]
    b: NDArray[np.float64]
    rays: NDArray[np.float64]
    vertices: NDArray[np.float64]
    method: str = "cdd"

    @property
    def num_facets(self) -> int:
        """Number of facets ``n_a`` of Eq. (4.3)."""
        return len(self.b)

    def violation(self, wrench: ArrayLike) -> NDArray[np.float64]:
        """``max_i (a_i^T w - b_i)`` for each wrench (rows of ``wrench``); <= 0 inside."""
        W = np.atleast_2d(np.asarray(wrench, dtype=float))
        if self.num_facets == 0:  # the whole wrench space
            return np.full(len(W), -np.inf)
        return np.max(W @ self.A.T - self.b, axis=1)

    def contains(self, wrench: ArrayLike, tol: float = 1e-9) -> NDArray[np.bool_] | bool:
        """Membership test ``A w <= b + tol`` (vectorized over rows)."""
        inside = self.violation(wrench) <= tol
        return bool(inside[0]) if np.ndim(wrench) == 1 else inside


_CACHE: OrderedDict[tuple, ContactWrenchSet] = OrderedDict()
_CACHE_SIZE = 256


def contact_wrench_set(contacts: Sequence[Contact], cache: bool = True) -> ContactWrenchSet:
    """The contact wrench set of linearized contacts (Eq. 3.8) in H-representation (Eq. 4.3).

    Cached by the contact set (``cache=False`` recomputes, e.g. for timing). Raises
    :class:`EmptyContactSetError` for no contacts, :class:`DegenerateWrenchSetError` when
    the set has no interior (e.g. a single point contact, or all contacts on one line),
    and ``ValueError`` for second-order cones (linearize them with
    :meth:`Contact.linearized`).
    """
    contacts = list(contacts)
    if not contacts:
        raise EmptyContactSetError("the contact set is empty: the contact wrench set is {0}")
    soc = [i for i, c in enumerate(contacts) if not c.is_linearized]
    if soc:
        raise ValueError(
            f"contacts {soc} use second-order cones; the H-representation needs linearized "
            "cones (Contact.linearized), or use cws_margin, which brackets them"
        )
    key = tuple(c.key() for c in contacts)
    if cache and key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    rays = wrench_rays(contacts)
    points = wrench_vertices(contacts)
    K = normalizing_transform(contacts)
    rays_n = rays @ K.T
    if len(rays_n):
        rays_n /= np.linalg.norm(rays_n, axis=1, keepdims=True)
    points_n = points @ K.T
    G = _homogenize(rays_n, points_n)
    rank = np.linalg.matrix_rank(G, tol=1e-9)
    if rank < G.shape[1]:
        raise DegenerateWrenchSetError(
            f"the contact wrench set of {len(contacts)} contacts has no interior "
            f"(its generators span {rank - 1} of 6 wrench dimensions); add contacts or friction"
        )
    # Double description (cdd) and, for pointed cones, qhull on a slice: float cdd can drop
    # facets of nearly degenerate stances, so the rows of both that every generator satisfies
    # are kept (each is a valid inequality; the union is complete if either method is).
    qh = hrep_from_generators_qhull(rays_n, points_n)
    try:
        A_n, b, _ = hrep_from_generators(rays_n, points_n)
    except CWSError:
        if qh is None:
            raise
        A_n, b = np.zeros((0, 6)), np.zeros(0)  # cdd gave up: qhull's rows alone
    if qh is not None:
        # qhull's rows are facets by construction; keep cdd's only where they add a facet
        Aq, bq = _dedupe(*qh)
        Hq, Hc = np.hstack([Aq, bq[:, None]]), np.hstack([A_n, b[:, None]])
        new = np.min(np.max(np.abs(Hc[:, None, :] - Hq[None, :, :]), axis=2), axis=1) > 1e-6
        extra = np.flatnonzero(new)
        extra = extra[_sound_rows(A_n[extra], b[extra], rays_n, points_n)]
        A_n, b = np.vstack([Aq, A_n[extra]]), np.concatenate([bq, b[extra]])
        method = "cdd+qhull"
    else:
        sound = _sound_rows(A_n, b, rays_n, points_n)
        if not np.all(sound):
            raise CWSError(
                f"double description returned {int(np.sum(~sound))} invalid facets for a "
                "wrench set that contains a line"
            )
        method = "cdd"
    A_n, b = _dedupe(A_n, b)
    A = A_n @ K
    norms = np.linalg.norm(A, axis=1)
    cws = ContactWrenchSet(A / norms[:, None], b / norms, rays, points, method)
    _CACHE[key] = cws
    if len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return cws


