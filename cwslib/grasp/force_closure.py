"""Force-closure tests for fixed contacts (thesis Sec. 5.3.1-5.3.2, Eq. 5.27-5.30, 5.33).

A grasp has force closure iff the contact forces in the friction cones can resist every
external wrench. For fixed contact points this is convex (Eq. 5.27 with ``p_i`` fixed):

* the grasp matrix ``G`` of Eq. (5.28) (restricted to the cones' spans) has full rank 6
  (Eq. 5.27a, ``G G^T >= alpha I``), and
* some contact forces strictly inside the cones (Eq. 5.27c, 5.30a, 5.33) balance:
  ``G f = 0`` (Eq. 5.27b).

For linearized cones the second condition is an LP on the edge weights: the origin lies in
the relative interior of the convex hull of the edge wrenches iff the optimum of

    max t  s.t.  sum_k lambda_k v_k = 0,  sum_k lambda_k = 1,  lambda_k >= t

is positive (:func:`force_closure_lp`). With second-order cones it is an SOCP
(:func:`force_closure_conic`). Force closure does not depend on the torque reference point
(changing it is an invertible linear map of the wrench space); both tests take torques about
the contacts' centroid for conditioning.

These pieces need no BMI solver; the BMI formulation that searches the contact points too
(Eq. 5.27 with ``p_i`` free) is built elsewhere on :func:`grasp_matrix`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog

from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact
from cwslib.errors import SolverError
from cwslib.geometry import force_to_wrench
from cwslib.grasp.quality import EdgeNormalization, grasp_wrenches, reference_point_of
from cwslib.solvers import solver_options

__all__ = [
    "ForceClosureResult",
    "grasp_matrix",
    "grasp_rank_margin",
    "force_closure_lp",
    "force_closure_conic",
    "is_force_closure",
]


def grasp_matrix(
    points: ArrayLike, reference_point: ArrayLike | ContactGeometry | None = None
) -> NDArray[np.float64]:
    """The grasp matrix ``G = [I ... I; [p_1 - r]x ... [p_n - r]x]`` of Eq. (5.28), (6, 3n).

    ``G f`` is the total wrench about ``r`` (world origin by default) of contact forces
    ``f = [f_1; ...; f_n]``.
    """
    P = np.atleast_2d(np.asarray(points, dtype=float))
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {P.shape}")
    r = reference_point_of(reference_point)
    if len(P) == 0:
        return np.zeros((6, 0))
    return np.hstack([force_to_wrench(p - r) for p in P])


def grasp_rank_margin(
    points: ArrayLike, reference_point: ArrayLike | ContactGeometry | None = None
) -> float:
    """``lambda_min(G G^T)``: Eq. (5.27a) ``G G^T >= alpha I`` holds iff it is >= alpha."""
    G = grasp_matrix(points, reference_point)
    if G.shape[1] == 0:
        return 0.0
    return float(np.linalg.eigvalsh(G @ G.T)[0])


@dataclass(frozen=True)
class ForceClosureResult:
    """Outcome of a force-closure test.

    Attributes
    ----------
    force_closure : bool
    margin : float
        Optimal value: ``t*`` (the smallest edge weight, weights summing to 1) for the LP;
        ``s*`` (the smallest cone-interior slack, normal forces summing to 1) for the SOCP.
        Positive iff the balancing forces can be strictly inside the cones.
    rank : int
        Rank of the wrenches the cones can generate (must be 6).
    forces : ndarray, shape (n, 3)
        The balancing contact forces found (``G f = 0``).
    method : str
        ``"lp"`` or ``"socp"``.
    status : str
        The solver's status.
    weights : ndarray or None
        Edge weights ``lambda`` (LP only).
    """

    force_closure: bool
    margin: float
    rank: int
    forces: NDArray[np.float64] = field(repr=False)
    method: str
    status: str
    weights: NDArray[np.float64] | None = field(default=None, repr=False)

    def __bool__(self) -> bool:
        return self.force_closure


def _centroid(contacts: Sequence[Contact]) -> NDArray:
    return np.mean([c.position for c in contacts], axis=0)


def _rank(M: NDArray, rtol: float = 1e-9) -> int:
    if M.size == 0:
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.sum(s > rtol * max(s[0], 1e-300))) if s[0] > 0 else 0


def force_closure_lp(
    contacts: Sequence[Contact],
    *,
    edge_normalization: EdgeNormalization = "unit_length",
    tol: float = 1e-9,
) -> ForceClosureResult:
    """Force closure of linearized contacts by LP (HiGHS).

    ``max t`` s.t. ``sum_k lambda_k v_k = 0``, ``sum_k lambda_k = 1``, ``lambda_k >= t``
    over the edge wrenches ``v_k`` (Eq. 5.37); force closure iff ``rank [v_k] = 6`` and
    ``t* > tol / M`` (``M`` edges; ``t* <= 1 / M``).

    Parameters
    ----------
    contacts : sequence of Contact
        Linearized contacts (normals into the object).
    edge_normalization : {"unit_length", "unit_normal"}
        Edge scaling; it changes ``t*`` but not the verdict.
    tol : float
        Relative tolerance on ``t* M``.
    """
    contacts = list(contacts)
    if not contacts:
        return ForceClosureResult(False, 0.0, 0, np.zeros((0, 3)), "lp", "empty")
    V = grasp_wrenches(contacts, _centroid(contacts), edge_normalization)
    m = len(V)
    rank = _rank(V)
    # variables x = [lambda (m), t]; minimize -t
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_eq = np.zeros((7, m + 1))
    A_eq[:6, :m] = V.T
    A_eq[6, :m] = 1.0
    b_eq = np.r_[np.zeros(6), 1.0]
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])  # t - lambda_k <= 0
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=np.zeros(m),
        A_eq=A_eq,
        b_eq=b_eq,
        bounds=[(0.0, None)] * m + [(None, None)],
        method="highs",
    )
    if res.status == 2:  # infeasible: the origin is not in the hull at all
        return ForceClosureResult(
            False, -np.inf, rank, np.zeros((len(contacts), 3)), "lp", "infeasible"
        )
    if res.status != 0:
        raise SolverError("force_closure_lp", str(res.status), res.message)
    lam, t = res.x[:m], float(res.x[-1])
    forces, k = [], 0
    for ct in contacts:
        E = ct.edges
        if edge_normalization == "unit_normal":
            E = E / (E @ ct.normal)[:, None]
        forces.append(lam[k : k + len(E)] @ E)
        k += len(E)
    fc = rank == 6 and t * m > tol
    return ForceClosureResult(fc, t, rank, np.array(forces), "lp", "optimal", lam)


def force_closure_conic(
    contacts: Sequence[Contact], *, tol: float = 1e-6, solver: str = "CLARABEL"
) -> ForceClosureResult:
    """Force closure of linearized and/or second-order cones by SOCP, Eq. (5.27)-(5.33).

    ``max s`` over contact forces ``f_i`` with ``G f = 0`` (Eq. 5.27b), ``sum_i c_i^T f_i
    = 1`` and, per contact, ``mu c_i^T f_i - |(I - c_i c_i^T) f_i| >= s`` (second-order
    cone, Eq. 5.30a) or ``f_i = sum_j w_ij e_ij`` with ``w_ij >= s`` (linearized, Eq. 5.33);
    a frictionless second-order contact is the ray ``f_i = w_i c_i``, ``w_i >= s``. Force
    closure iff the cones' wrench span has rank 6 (Eq. 5.27a) and ``s* > tol``.

    Parameters
    ----------
    contacts : sequence of Contact
    tol : float
        Absolute tolerance on ``s*`` (interior-point accuracy is ~1e-8).
    solver : str
        cvxpy solver name.
    """
    contacts = list(contacts)
    if not contacts:
        return ForceClosureResult(False, 0.0, 0, np.zeros((0, 3)), "socp", "empty")
    r = _centroid(contacts)
    s = cp.Variable()
    forces, cons, gens = [], [], []
    total_normal = 0
    wrench = 0
    for ct in contacts:
        G = force_to_wrench(ct.position - r)
        n = ct.normal
        if ct.is_linearized or ct.mu == 0.0:
            E = ct.edges if ct.is_linearized else n[None, :]
            w = cp.Variable(len(E))
            f = E.T @ w
            cons.append(w >= s)
            gens.append(G @ E.T)
        else:
            f = cp.Variable(3)
            P = np.eye(3) - np.outer(n, n)
            cons.append(cp.norm(P @ f, 2) <= ct.mu * (n @ f) - s)
            gens.append(G)
        forces.append(f)
        total_normal = total_normal + n @ f
        wrench = wrench + G @ f
    cons += [wrench == 0, total_normal == 1, s <= 1]
    prob = cp.Problem(cp.Maximize(s), cons)
    try:
        prob.solve(solver=solver, **solver_options(solver))
    except cp.SolverError as exc:
        raise SolverError("force_closure_conic", "error", str(exc)) from None
    rank = _rank(np.hstack(gens))
    if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return ForceClosureResult(
            False, -np.inf, rank, np.zeros((len(contacts), 3)), "socp", prob.status
        )
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or s.value is None:
        raise SolverError("force_closure_conic", str(prob.status))
    F = np.array([np.asarray(f.value, dtype=float).reshape(3) for f in forces])
    sv = float(s.value)
    return ForceClosureResult(rank == 6 and sv > tol, sv, rank, F, "socp", prob.status)


def is_force_closure(contacts: Sequence[Contact]) -> bool:
    """Force closure: :func:`force_closure_lp` for linearized contacts, else the SOCP."""
    contacts = list(contacts)
    if all(c.is_linearized for c in contacts):
        return force_closure_lp(contacts).force_closure
    return force_closure_conic(contacts).force_closure
