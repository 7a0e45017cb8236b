"""The exact Ferrari-Canny epsilon metric of a grasp (thesis Sec. 5.3.4, Eq. 5.37-5.41).

The grasp wrench set with total contact force at most one is the convex hull of the wrenches
of *all* cone edges of *all* contacts (Eq. 5.37),

    W = ConvexHull({ v_ij = [e_ij; (p_i - r) x e_ij] }),

the "L1" grasp wrench space (not the per-contact Minkowski sum), with torques about the
reference point ``r``. The epsilon metric with disturbance metric ``Q_w`` is the largest
``eps`` such that the ellipsoid ``{w : w^T Q_w w <= eps^2}`` lies inside ``W`` (Eq. 5.39:
every halfspace ``a^T w + b >= 0`` containing ``W`` with ``a^T Q_w^-1 a = 1`` has
``b >= eps``). It is the "true" metric that the SOS programs (5.41)/(5.42) bound from below
(Fig. 5-16, 5-20).

It is computed exactly with qhull: for a facet ``n^T w + b <= 0`` of ``W``, the support of
the ellipsoid ``{Q_w^-1/2 u : |u| <= eps}`` along ``n`` is ``eps |Q_w^-1/2 n|``, so the
ellipsoid is inside iff ``eps sqrt(n^T Q_w^-1 n) <= -b`` for every facet and

    eps = min over facets of  -b / sqrt(n^T Q_w^-1 n).

Scaling ``Q_w`` by ``k^2`` therefore scales ``eps`` by ``k`` (the ellipsoid for a given
``eps`` shrinks by ``1/k``).

Conventions
-----------
* Torque reference point: ``reference_point`` (a point, or a
  :class:`~cwslib.contact_geometry.ContactGeometry` whose ``centre`` is used); the world origin
  when omitted, as in Sec. 5.3.4 ("the disturbance wrench is applied at the origin of the
  world coordinate"), where the object's centre is at the origin.
* Edges: unit length by default (:attr:`cwslib.contacts.Contact.edges`, as in the thesis
  code); ``edge_normalization="unit_normal"`` scales each edge to unit normal component
  (``c^T e = 1``, Sec. 5.3.2, Eq. 5.38).
* No force closure (origin not strictly inside ``W``, or ``W`` flat, i.e. rank < 6, or
  qhull failing on a degenerate input): a result with ``force_closure=False`` and
  ``epsilon = 0``; never an exception.
* Second-order cones (``num_edges=None``): :func:`soc_epsilon_bracket` brackets the metric of
  Eq. (5.38) between inscribed and circumscribed linearizations; :func:`soc_epsilon_exact`
  computes it from the exact support function (:func:`soc_support`) of the set of discs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize
from scipy.spatial import ConvexHull, QhullError

from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact
from cwslib.margin import Bracket, disturbance_metric

__all__ = [
    "EdgeNormalization",
    "EpsilonResult",
    "EpsilonBracket",
    "reference_point_of",
    "grasp_wrenches",
    "epsilon_from_wrenches",
    "epsilon_metric",
    "soc_epsilon_bracket",
    "SOCEpsilon",
    "soc_support",
    "soc_epsilon_exact",
]

EdgeNormalization = Literal["unit_length", "unit_normal"]


def reference_point_of(reference_point: ArrayLike | ContactGeometry | None) -> NDArray:
    """The torque reference point: a geometry's ``centre``, a point, or the origin (None)."""
    if reference_point is None:
        return np.zeros(3)
    if isinstance(reference_point, ContactGeometry):
        return np.asarray(reference_point.centre, dtype=float).copy()
    r = np.asarray(reference_point, dtype=float).reshape(3)
    if not np.all(np.isfinite(r)):
        raise ValueError(f"reference_point must be finite, got {r}")
    return r


def grasp_wrenches(
    contacts: Sequence[Contact],
    reference_point: ArrayLike | ContactGeometry | None = None,
    edge_normalization: EdgeNormalization = "unit_length",
) -> NDArray[np.float64]:
    """Edge wrenches ``v_ij = [e_ij; (p_i - r) x e_ij]`` of Eq. (5.37), shape (M, 6).

    Parameters
    ----------
    contacts : sequence of Contact
        Linearized contacts (``num_edges`` not None).
    reference_point : array_like or ContactGeometry, optional
        Torque reference point ``r`` (world origin by default).
    edge_normalization : {"unit_length", "unit_normal"}
        ``|e| = 1`` (thesis code) or ``c^T e = 1`` (Sec. 5.3.2).
    """
    if edge_normalization not in ("unit_length", "unit_normal"):
        raise ValueError(f"unknown edge_normalization {edge_normalization!r}")
    r = reference_point_of(reference_point)
    rows = []
    for c in contacts:
        if not c.is_linearized:
            raise ValueError(
                "second-order-cone contact: use soc_epsilon_bracket or Contact.linearized(n)"
            )
        E = c.edges
        if edge_normalization == "unit_normal":
            E = E / (E @ c.normal)[:, None]
        rows.append(np.hstack([E, np.cross(c.position - r, E)]))
    return np.vstack(rows) if rows else np.zeros((0, 6))


@dataclass(frozen=True)
class EpsilonResult:
    """The epsilon metric of a grasp and how it was obtained.

    Attributes
    ----------
    epsilon : float
        The metric: the largest ``eps`` with ``{w^T Q_w w <= eps^2}`` inside the grasp wrench
        set; ``0.0`` without force closure.
    signed_epsilon : float
        ``min_k -b_k / sqrt(n_k^T Q_w^-1 n_k)`` over the hull's facets: equal to ``epsilon``
        with force closure, negative (minus the largest normalized facet violation) when the
        origin is outside a full-dimensional hull, ``0.0`` for a flat hull.
    force_closure : bool
        The origin is strictly inside the hull (``signed_epsilon`` above the tolerance).
    status : str
        ``"force_closure"``, ``"origin_on_boundary"``, ``"origin_outside"``, ``"degenerate"``
        (rank < 6 or qhull failed) or ``"empty"``.
    rank : int
        Affine dimension of the edge wrenches.
    num_wrenches, num_facets : int
    limiting_normal : ndarray or None
        Unit outward normal ``n`` of the facet that attains the minimum.
    limiting_offset : float or None
        Its offset ``b`` (``n^T w + b <= 0`` inside).
    worst_wrench : ndarray or None
        The touching point ``eps Q_w^-1 n / sqrt(n^T Q_w^-1 n)`` of the ellipsoid, i.e. the
        direction of the hardest disturbance (force closure only).
    reference_point : ndarray
        Torque reference point used.
    detail : str
        Qhull's message for a degenerate input, else empty.
    """

    epsilon: float
    signed_epsilon: float
    force_closure: bool
    status: str
    rank: int
    num_wrenches: int
    num_facets: int = 0
    limiting_normal: NDArray[np.float64] | None = field(default=None, repr=False)
    limiting_offset: float | None = None
    worst_wrench: NDArray[np.float64] | None = field(default=None, repr=False)
    reference_point: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3), repr=False)
    detail: str = ""

    def __float__(self) -> float:
        return self.epsilon


def _affine_rank(W: NDArray, rtol: float = 1e-9) -> int:
    if len(W) < 2:
        return 0
    s = np.linalg.svd(W - W.mean(axis=0), compute_uv=False)
    return int(np.sum(s > rtol * max(s[0], 1e-300))) if s[0] > 0 else 0


def epsilon_from_wrenches(
    wrenches: ArrayLike,
    Q_w: ArrayLike | None = None,
    *,
    tol: float = 1e-9,
    reference_point: ArrayLike | None = None,
) -> EpsilonResult:
    """Epsilon metric of ``ConvexHull(wrenches)`` about the origin (Eq. 5.37, 5.39).

    Parameters
    ----------
    wrenches : array_like, shape (M, 6)
        Points whose convex hull is the grasp wrench set.
    Q_w : array_like, shape (6, 6), optional
        Symmetric positive definite disturbance metric (identity by default).
    tol : float
        Relative tolerance: force closure needs ``signed_epsilon > tol * max_i |w_i|_Q``.
    reference_point : array_like, optional
        Recorded in the result only.

    Returns
    -------
    EpsilonResult
    """
    W = np.atleast_2d(np.asarray(wrenches, dtype=float))
    ref = np.zeros(3) if reference_point is None else np.asarray(reference_point, float)
    if W.size == 0:
        return EpsilonResult(0.0, 0.0, False, "empty", 0, 0, reference_point=ref)
    if W.ndim != 2 or W.shape[1] != 6 or not np.all(np.isfinite(W)):
        raise ValueError(f"wrenches must be a finite (M, 6) array, got shape {W.shape}")
    Q = np.eye(6) if Q_w is None else np.asarray(Q_w, dtype=float)
    Qinv = disturbance_metric(np.zeros(3), Q)  # validates Q_w; T(0, I) = I, so this is Q^-1
    m = len(W)
    rank = _affine_rank(W)
    if rank < 6:
        return EpsilonResult(0.0, 0.0, False, "degenerate", rank, m, reference_point=ref)
    try:
        hull = ConvexHull(W)
    except QhullError as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else "QhullError"
        return EpsilonResult(
            0.0, 0.0, False, "degenerate", rank, m, reference_point=ref, detail=msg
        )
    N, b = hull.equations[:, :6], hull.equations[:, 6]
    den = np.sqrt(np.einsum("ij,jk,ik->i", N, Qinv, N))
    vals = -b / den
    k = int(np.argmin(vals))
    signed = float(vals[k])
    thr = tol * float(np.sqrt(np.max(np.einsum("ij,jk,ik->i", W, Q, W))))
    if signed > thr:
        status, fc = "force_closure", True
        worst = signed * (Qinv @ N[k]) / den[k]
    else:
        status = "origin_on_boundary" if signed >= -thr else "origin_outside"
        fc, worst = False, None
    return EpsilonResult(
        epsilon=signed if fc else 0.0,
        signed_epsilon=signed,
        force_closure=fc,
        status=status,
        rank=rank,
        num_wrenches=m,
        num_facets=len(b),
        limiting_normal=N[k].copy(),
        limiting_offset=float(b[k]),
        worst_wrench=worst,
        reference_point=ref,
    )


def epsilon_metric(
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    reference_point: ArrayLike | ContactGeometry | None = None,
    edge_normalization: EdgeNormalization = "unit_length",
    tol: float = 1e-9,
) -> EpsilonResult:
    """Exact Ferrari-Canny epsilon metric of linearized contacts (Eq. 5.37, 5.39).

    The largest ``eps`` such that ``{w : w^T Q_w w <= eps^2}`` lies in the convex hull of
    all edge wrenches ``[e_ij; (p_i - r) x e_ij]``; see the module docstring.

    Parameters
    ----------
    contacts : sequence of Contact
        Linearized contacts; their ``normal`` must point into the object.
    Q_w : array_like, shape (6, 6), optional
        Disturbance metric (identity by default); the thesis code used
        ``diag(10, 10, 10, 1000, 1000, 1000)`` for the sphere grasp.
    reference_point : array_like or ContactGeometry, optional
        Torque reference point (the object's centre; the world origin by default).
    edge_normalization : {"unit_length", "unit_normal"}
        Edge scaling (unit length as in the thesis code by default).
    tol : float
        Relative force-closure tolerance (see :func:`epsilon_from_wrenches`).

    Returns
    -------
    EpsilonResult
        ``float(result)`` is the metric, ``0.0`` without force closure.
    """
    r = reference_point_of(reference_point)
    W = grasp_wrenches(contacts, r, edge_normalization)
    return epsilon_from_wrenches(W, Q_w, tol=tol, reference_point=r)


@dataclass(frozen=True)
class EpsilonBracket(Bracket):
    """Bounds ``lower <= eps <= upper`` on the epsilon metric of second-order cones.

    ``width`` and ``mid`` as in :class:`cwslib.margin.Bracket`.

    Attributes
    ----------
    lower, upper : float
        Metrics (clipped at 0) of the inscribed and circumscribed linearizations.
    num_edges : int
        Edges per second-order cone in the last refinement.
    force_closure : bool or None
        True when the inscribed grasp has force closure, False when the circumscribed one
        has none, None when undecided.
    """

    lower: float
    upper: float
    num_edges: int
    force_closure: bool | None


def soc_epsilon_bracket(
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    reference_point: ArrayLike | ContactGeometry | None = None,
    rtol: float = 1e-3,
    min_edges: int = 8,
    max_edges: int = 32,
) -> EpsilonBracket:
    """Bracket the epsilon metric of Eq. (5.38) (nonlinear friction cones).

    Eq. (5.38) takes contact forces with unit normal component, ``f^T c = 1``,
    ``|f|^2 <= 1 + mu^2``: each cone contributes a disc of forces. The inscribed
    ``N``-gon (edges ``c + mu (cos t_k t1 + sin t_k t2)``) lies in the disc and the
    circumscribed one (friction ``mu / cos(pi / N)``) contains it, so their exact metrics
    (:func:`epsilon_metric` with ``edge_normalization="unit_normal"``) bound the true one.
    ``N`` doubles from ``min_edges`` until ``upper - lower <= rtol * upper`` or ``N`` would
    exceed ``max_edges``. Linearized contacts are used as they are (unit normal edges).

    Returns
    -------
    EpsilonBracket
    """
    contacts = list(contacts)
    if min_edges < 3:
        raise ValueError(f"min_edges must be >= 3, got {min_edges}")
    r = reference_point_of(reference_point)
    n = int(min_edges)
    while True:
        inner = [c if c.is_linearized else c.linearized(n) for c in contacts]
        outer = [c if c.is_linearized else c.linearized(n, circumscribed=True) for c in contacts]
        lo = epsilon_metric(inner, Q_w, reference_point=r, edge_normalization="unit_normal")
        hi = epsilon_metric(outer, Q_w, reference_point=r, edge_normalization="unit_normal")
        width = hi.epsilon - lo.epsilon
        if width <= rtol * hi.epsilon or 2 * n > max_edges:
            fc = True if lo.force_closure else (False if not hi.force_closure else None)
            return EpsilonBracket(lo.epsilon, hi.epsilon, n, fc)
        n *= 2


def soc_support(
    contacts: Sequence[Contact],
    directions: ArrayLike,
    reference_point: ArrayLike | ContactGeometry | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact support function of the second-order-cone wrench set of Eq. (5.38).

    The set is the convex hull of the discs ``{[f; (p_i - r) x f] : c_i^T f = 1,
    |f - c_i| <= mu_i}`` (unit normal component, ``|f|^2 <= 1 + mu^2``). Along ``a = [a_f;
    a_t]``, with ``g_i = a_f + a_t x (p_i - r)`` and ``P_i = I - c_i c_i^T``,

        h(a) = max_i  g_i^T c_i + mu_i |P_i g_i|.

    Parameters
    ----------
    contacts : sequence of Contact
        Second-order cones (a linearized contact is treated as its second-order cone).
    directions : array_like, shape (K, 6) or (6,)
    reference_point : array_like or ContactGeometry, optional

    Returns
    -------
    h : ndarray, shape (K,)
        ``h(a_k)``.
    grad : ndarray, shape (K, 6)
        A (sub)gradient of ``h`` at ``a_k`` (the gradient of the active contact's term).
    """
    vals, grads = _soc_terms(contacts, directions, reference_point_of(reference_point))
    i = np.argmax(vals, axis=1)
    k = np.arange(len(vals))
    return vals[k, i], grads[k, i]


def _soc_terms(contacts: Sequence[Contact], directions: ArrayLike,
               r: NDArray) -> tuple[NDArray, NDArray]:
    """Per-contact terms ``g_i^T c_i + mu_i |P_i g_i|`` of :func:`soc_support`, shape (K, m),
    and their gradients in ``a``, shape (K, m, 6)."""
    A = np.atleast_2d(np.asarray(directions, dtype=float))
    P = np.array([c.position - r for c in contacts])  # (m, 3)
    C = np.array([c.normal for c in contacts])
    mu = np.array([c.mu for c in contacts])
    G = A[:, None, :3] + np.cross(A[:, None, 3:], P[None])  # (K, m, 3)
    gc = np.einsum("kmj,mj->km", G, C)
    T = G - gc[..., None] * C[None]
    tn = np.linalg.norm(T, axis=2)
    V = C[None] + (mu[None] / np.where(tn > 0, tn, 1.0))[..., None] * T  # d term / d g
    return gc + mu[None] * tn, np.concatenate([V, np.cross(P[None], V)], axis=2)


@dataclass(frozen=True)
class SOCEpsilon:
    """The epsilon metric of second-order cones (Eq. 5.38) from the exact support function.

    Attributes
    ----------
    epsilon : float
        ``min h(a) / sqrt(a^T Q_w^-1 a)`` at the best local minimizer found (an upper bound of
        the metric attained by an explicit direction; equal to it at the global minimum).
    lower : float
        The metric of the inscribed ``num_edges``-gon linearization (a proven lower bound).
    direction : ndarray, shape (6,)
        The minimizing ``a`` (normalized, ``a^T Q_w^-1 a = 1``).
    num_edges : int
        Edges of the inscribed linearization.
    starts : int
        Local minimizations run.
    """

    epsilon: float
    lower: float
    direction: NDArray[np.float64] = field(repr=False)
    num_edges: int
    starts: int

    @property
    def gap_rel(self) -> float:
        """``(epsilon - lower) / epsilon``: the relative width of the proven bracket."""
        return float((self.epsilon - self.lower) / self.epsilon) if self.epsilon > 0 else 0.0


def _local_min(contacts: Sequence[Contact], r: NDArray, S: NDArray,
               u0: NDArray) -> tuple[float, NDArray]:
    """Minimize ``h(S u)`` over ``|u| = 1`` from ``u0`` (epigraph form, SLSQP), returning the
    value and ``u``; ``h`` is evaluated exactly at the returned ``u``."""
    m = len(contacts)

    def terms(u: NDArray) -> tuple[NDArray, NDArray]:
        vals, grads = _soc_terms(contacts, S @ u, r)
        return vals[0], grads[0] @ S

    cons = [
        {"type": "ineq", "fun": lambda x: x[6] - terms(x[:6])[0],
         "jac": lambda x: np.hstack([-terms(x[:6])[1], np.ones((m, 1))])},
        {"type": "eq", "fun": lambda x: np.array([x[:6] @ x[:6] - 1.0]),
         "jac": lambda x: np.hstack([2.0 * x[:6], [0.0]])[None]},
    ]
    u0 = u0 / np.linalg.norm(u0)
    x0 = np.append(u0, soc_support(contacts, S @ u0, r)[0][0])
    sol = minimize(lambda x: x[6], x0, jac=lambda x: np.eye(7)[6], constraints=cons,
                   method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    u = sol.x[:6] / np.linalg.norm(sol.x[:6])
    return float(soc_support(contacts, S @ u, r)[0][0]), u


def soc_epsilon_exact(
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    reference_point: ArrayLike | ContactGeometry | None = None,
    num_edges: int = 16,
    starts: int = 4,
) -> SOCEpsilon:
    """The epsilon metric of second-order friction cones (Eq. 5.38) without linearization.

    The ellipsoid ``{w^T Q_w w <= eps^2}`` lies in the wrench set ``W`` iff
    ``eps sqrt(a^T Q_w^-1 a) <= h(a)`` for every ``a`` (``h`` the support function of ``W``,
    :func:`soc_support`), so with ``a = Q_w^(1/2) u``

        eps = min over |u| = 1 of  h(Q_w^(1/2) u).

    The minimum over the sphere is not convex: it is searched by SLSQP from the ``starts``
    facet normals of the inscribed ``num_edges``-gon hull with the smallest exact support
    ratio. Every value returned is attained by an explicit direction (so ``epsilon`` is
    never below the metric), and the inscribed hull's metric, ``lower``, is a proven lower
    bound (its gap shrinks as ``num_edges^-2``).

    Parameters
    ----------
    contacts : sequence of Contact
        Second-order-cone contacts (``num_edges=None``) with force closure.
    Q_w : array_like, shape (6, 6), optional
    reference_point : array_like or ContactGeometry, optional
    num_edges : int
        Edges of the inscribed linearization (lower bound and start directions).
    starts : int
        Local minimizations.

    Returns
    -------
    SOCEpsilon
        ``epsilon = lower = 0`` when the inscribed linearization has no force closure.
    """
    contacts = [c if not c.is_linearized else Contact(c.position, c.normal, c.mu, None,
                                                      c.max_force, c.tangent)
                for c in contacts]
    if num_edges < 3 or starts < 1:
        raise ValueError(f"need num_edges >= 3 and starts >= 1, got {num_edges}, {starts}")
    r = reference_point_of(reference_point)
    Q = np.eye(6) if Q_w is None else np.asarray(Q_w, dtype=float)
    w, U = np.linalg.eigh(Q)
    S = (U * np.sqrt(w)) @ U.T  # Q_w^(1/2)
    inner = [c.linearized(num_edges) for c in contacts]
    W = grasp_wrenches(inner, r, "unit_normal")
    if _affine_rank(W) < 6:
        return SOCEpsilon(0.0, 0.0, np.zeros(6), num_edges, 0)
    hull = ConvexHull(W)
    N, b = hull.equations[:, :6], hull.equations[:, 6]
    Sinv = np.linalg.inv(S)
    den = np.linalg.norm(N @ Sinv, axis=1)  # sqrt(n^T Q^-1 n)
    lower = float(np.min(-b / den))
    if lower <= 0:
        return SOCEpsilon(0.0, 0.0, np.zeros(6), num_edges, 0)
    U0 = (N @ Sinv) / den[:, None]  # u = Q^(-1/2) n / |.|: directions a = S u along n
    ratio = soc_support(contacts, U0 @ S, r)[0]
    best_val, best_u = np.inf, U0[0]
    for k in np.argsort(ratio)[:starts]:
        val, u = _local_min(contacts, r, S, U0[k])
        if val < best_val:
            best_val, best_u = val, u
    return SOCEpsilon(best_val, lower, S @ best_u, num_edges, min(starts, len(U0)))
