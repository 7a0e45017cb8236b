"""Force-closure grasp synthesis as a BMI (thesis Sec. 5.3.1-5.3.3, Eq. 5.27-5.36).

Find contact points ``p_i`` on the object's surface and friction-cone axes ``c_i`` (inward
normals) such that the grasp is in force closure, Eq. (5.27):

    G G^T >= eps_G I                     (5.27a, eps_G = 0.01 min(1, L)^2, L the object size)
    G f = 0,  f_i in int(FC_i)           (5.27b-c)
    p_i in S_i                           (5.27d)

with the grasp matrix ``G`` of Eq. (5.28). The products ``p_i x f_i`` (torques), ``p_i p_i^T``
(in ``G G^T``), the rotation of each cone and the surface equations are bilinear, so the
problem is posed with :class:`cwslib.bmi.BMIProblem` and solved by the sequential SDP of
appendix A.3 (Algorithm 4). Per contact:

* linearized cones (Eq. 5.31-5.33): a unit quaternion ``z_i`` (``z^T z = 1``, Eq. 5.31a), the
  rotation ``R_i = R(z_i)`` (declared, tied linearly to the lifted ``z z^T``), axis
  ``c_i = R_i e_z`` (5.31b), edges ``e_ij = R_i e0_j`` (5.32) with the unit-length edges
  ``e0_j`` of :func:`cwslib.contacts.friction_cone_edges` (so ``R_i``'s first column is the
  :class:`~cwslib.contacts.Contact` tangent), and ``f_i = R_i sum_j w_ij e0_j`` with
  ``w_ij >= w_min > 0`` (5.33, strict interior);
* second-order cones (Eq. 5.29-5.30): a unit axis ``c_i`` (``c^T c = 1``) and
  ``sqrt(1 + mu^2) c_i^T f_i >= |f_i| + s_min`` (5.30a, strict interior).

Contact regions (Sec. 5.3.3), in the object frame scaled by ``L`` (``p = centre + L p'``):

* sphere ``|p'|^2 = 1``, axis ``c = -p'`` (linear);
* cylinder ``p'^T P p' = 1`` in its frame with the band, axis ``c = -P p'`` (linear);
* ellipsoid ``p' = R diag(a / L) u``, ``|u|^2 = 1``, axis ``c = -k R diag(L / a) u``,
  ``k >= 0`` (bilinear ``k u``);
* convex polyhedron: the supporting-hyperplane facet search of Eq. (5.34)-(5.36): plane
  ``n^T p + d = 0`` with outward normal ``n = -c`` (bilinear), all vertices on one side
  (5.35, linear), ``p`` in the shrunk polyhedron ``A_s p <= b_s`` (5.36, linear); the facet is
  *not* prescribed.

Forces are normalized by ``sum w = 1`` (linearized) or ``sum c^T f = 1`` (second-order).

Every result is re-checked independently of the BMI (:func:`verify_grasp`): the points are
projected onto the admissible surface (``geometry.project``; the distance before projection
is reported), the normals re-derived from the geometry, and force closure measured by the
exact metric (:func:`cwslib.grasp.quality.epsilon_metric` for linearized cones, the SOCP test
:func:`cwslib.grasp.force_closure.force_closure_conic` and the bracket
:func:`cwslib.grasp.quality.soc_epsilon_bracket` for second-order cones).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import CONVERGED, BMIProblem, BMIResult
from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact, friction_cone_edges
from cwslib.geometry import skew_expr
from cwslib.grasp.force_closure import force_closure_conic
from cwslib.grasp.quadrics import Cylinder, Ellipsoid, Sphere
from cwslib.grasp.quality import epsilon_metric, soc_epsilon_bracket
from cwslib.polyhedron import ConvexPolyhedron

__all__ = [
    "ContactVariables",
    "GraspVerification",
    "SynthesisResult",
    "characteristic_length",
    "rank_threshold",
    "quaternion_rotation",
    "add_contact_variables",
    "contacts_from_solution",
    "verify_grasp",
    "synthesize_force_closure",
]


def characteristic_length(geometry: ContactGeometry) -> float:
    """The length ``L`` of the normalized frame ``p = centre + L p'`` (object size).

    Sphere: radius; ellipsoid: largest semi-axis; cylinder: max(radius, half height);
    polyhedron: largest vertex distance from the centre.
    """
    if isinstance(geometry, Sphere):
        return geometry.radius
    if isinstance(geometry, Ellipsoid):
        return float(np.max(geometry.semi_axes))
    if isinstance(geometry, Cylinder):
        return max(geometry.radius, 0.5 * geometry.height)
    if isinstance(geometry, ConvexPolyhedron):
        return float(np.max(np.linalg.norm(geometry.vertices - geometry.centre, axis=1)))
    raise TypeError(f"unsupported geometry {type(geometry).__name__}")


def rank_threshold(length: float) -> float:
    """``eps_G = 0.01 min(1, L)^2`` of Eq. (5.27a) (the thesis code's value), world units."""
    return 0.01 * min(1.0, float(length)) ** 2


def quaternion_rotation(Z: Any) -> list[list[Any]]:
    """Entries of ``R(z)`` (Eq. 5.31) as linear functions of ``Z = z z^T`` (4 x 4).

    ``z = (w, x, y, z)``; works on numpy arrays and cvxpy expressions alike.
    """
    w, x, y, z = 0, 1, 2, 3
    return [
        [Z[w, w] + Z[x, x] - Z[y, y] - Z[z, z], 2 * (Z[x, y] - Z[w, z]), 2 * (Z[x, z] + Z[w, y])],
        [2 * (Z[x, y] + Z[w, z]), Z[w, w] - Z[x, x] + Z[y, y] - Z[z, z], 2 * (Z[y, z] - Z[w, x])],
        [2 * (Z[x, z] - Z[w, y]), 2 * (Z[y, z] + Z[w, x]), Z[w, w] - Z[x, x] - Z[y, y] + Z[z, z]],
    ]


@dataclass
class ContactVariables:
    """BMI variables of one contact in the normalized object frame.

    Attributes
    ----------
    index : int
    p : cvxpy Expression, shape (3,)
        Normalized position ``p'`` (affine in declared variables).
    axis : cvxpy Expression, shape (3,)
        Inward cone axis ``c`` (affine in declared variables).
    R : cvxpy Variable or None
        Rotation ``[t1, t2, c]`` of the linearized cone (None for a second-order cone).
    edges : list of cvxpy Expression
        ``e_ij = R e0_j`` (linearized only).
    declared : dict of str to cvxpy Variable
        The declared variables (names as in :attr:`cwslib.bmi.BMIResult.x`).
    """

    index: int
    p: cp.Expression
    axis: cp.Expression
    R: cp.Variable | None
    edges: list[cp.Expression]
    declared: dict[str, cp.Variable] = field(default_factory=dict)


def _frame(geometry: ContactGeometry, length: float | None) -> tuple[NDArray, float]:
    return np.asarray(geometry.centre, float), (
        characteristic_length(geometry) if length is None else float(length)
    )


def add_contact_variables(
    prob: BMIProblem,
    geometry: ContactGeometry,
    index: int,
    mu: float,
    num_edges: int | None,
    *,
    length: float | None = None,
) -> tuple[ContactVariables, list[cp.Constraint]]:
    """Declare contact ``index``'s position, cone axis (and rotation) and its region constraints.

    Parameters
    ----------
    prob : BMIProblem
    geometry : Sphere, Ellipsoid, Cylinder or ConvexPolyhedron
    index : int
        Used in the variable names (``p{index}``, ``z{index}``, ...).
    mu : float
        Friction coefficient (sets the edges ``e0_j``).
    num_edges : int or None
        Edges of the linearized cone, None for a second-order cone.
    length : float, optional
        ``L`` of the normalized frame (:func:`characteristic_length` by default).

    Returns
    -------
    (ContactVariables, list of cvxpy constraints)
    """
    centre, L = _frame(geometry, length)
    declared: dict[str, cp.Variable] = {}
    axis, R, edges, cons = _cone_variables(prob, index, mu, num_edges, declared)
    p, region = _region_constraints(prob, geometry, index, axis, centre, L, declared)
    return ContactVariables(index, p, axis, R, edges, declared), cons + region


def _cone_variables(
    prob: BMIProblem, i: int, mu: float, num_edges: int | None, declared: dict[str, cp.Variable]
) -> tuple[cp.Expression, cp.Variable | None, list[cp.Expression], list[cp.Constraint]]:
    """Cone axis ``c`` (unit, Eq. 5.29), and for a linearized cone the rotation and edges.

    Linearized: quaternion ``z`` with ``z^T z = 1`` (Eq. 5.31a), ``R = R(z)`` (declared, tied
    to the lifted ``z z^T``), ``c = R e_z`` (5.31b), edges ``e_ij = R e0_j`` (5.32). Returns
    ``(axis, R or None, edges, constraints)``; the declared variables go into ``declared``.
    """
    cons: list[cp.Constraint] = []
    if num_edges is None:
        c = prob.variable(f"c{i}", 3)
        declared[f"c{i}"] = c
        cons.append(cp.sum(prob.product(c, c)) == 1)  # Eq. (5.29)
        return c, None, [], cons
    z = prob.variable(f"z{i}", 4)
    R = prob.variable(f"R{i}", (3, 3))
    declared.update({f"z{i}": z, f"R{i}": R})
    Z = prob.bilinear(z, z)
    Rz = quaternion_rotation(Z)
    cons += [cp.trace(Z) == 1]  # Eq. (5.31a)
    cons += [R[a, b] == Rz[a][b] for a in range(3) for b in range(3)]
    # R^T R = I on the lifted R entries (redundant at rank one, but it keeps the
    # relaxation from averaging rotations with opposite axes into c = 0)
    RR = prob.bilinear(cp.vec(R, order="F"), cp.vec(R, order="F"))
    for a in range(3):
        for b in range(a, 3):
            dot = sum(RR[3 * a + k, 3 * b + k] for k in range(3))
            cons.append(dot == (1.0 if a == b else 0.0))  # c^T c = 1 is Eq. (5.29)
    E0 = friction_cone_edges([0.0, 0.0, 1.0], mu, num_edges, [1.0, 0.0, 0.0])
    return R[:, 2], R, [R @ e for e in E0], cons  # Eq. (5.31b), (5.32)


def _region_constraints(
    prob: BMIProblem,
    geometry: ContactGeometry,
    i: int,
    axis: cp.Expression,
    centre: NDArray[np.float64],
    L: float,
    declared: dict[str, cp.Variable],
) -> tuple[cp.Expression, list[cp.Constraint]]:
    """The normalized position ``p'`` on the contact region and the axis as its normal.

    See the module docstring for each geometry (Sec. 5.3.3, Eq. 5.34-5.36 for polyhedra).
    """
    cons: list[cp.Constraint] = []
    if isinstance(geometry, Sphere):
        p = prob.variable(f"p{i}", 3)
        declared[f"p{i}"] = p
        cons += [cp.sum(prob.product(p, p)) == 1, axis == -p]
    elif isinstance(geometry, Cylinder):
        p = prob.variable(f"p{i}", 3)
        declared[f"p{i}"] = p
        Rc = geometry.rotation
        s = geometry.radius / L
        Pm = Rc @ np.diag([1.0, 1.0, 0.0]) @ Rc.T
        PP = prob.bilinear(p, p)
        cons += [cp.trace(Pm @ PP) == s**2, axis == -(Pm @ p) / s]
        G, g = geometry.linear_inequalities()
        cons.append(G @ p <= (g - G @ centre) / L)
    elif isinstance(geometry, Ellipsoid):
        u = prob.variable(f"u{i}", 3)
        k = prob.variable(f"k{i}", nonneg=True)
        declared.update({f"u{i}": u, f"k{i}": k})
        Re, a = geometry.rotation, geometry.semi_axes
        p = Re @ cp.multiply(a / L, u)
        cons += [cp.sum(prob.product(u, u)) == 1]
        ku = prob.product(k, u)
        cons += [axis == -(Re @ cp.multiply(L / a, ku))]
    elif isinstance(geometry, ConvexPolyhedron):
        p = prob.variable(f"p{i}", 3)
        d = prob.variable(f"d{i}")
        declared.update({f"p{i}": p, f"d{i}": d})
        n_out = -axis
        Vn = (geometry.vertices - centre) / L
        A_s, b_s = geometry.shrunk_hrep()
        cons += [
            -cp.sum(prob.product(axis, p)) + d == 0,  # Eq. (5.34)
            Vn @ n_out + d <= 0,  # Eq. (5.35)
            A_s @ p <= (b_s - A_s @ centre) / L,  # Eq. (5.36)
        ]
    else:
        raise TypeError(f"unsupported geometry {type(geometry).__name__}")
    return p, cons


def contacts_from_solution(
    geometry: ContactGeometry,
    variables: Sequence[ContactVariables],
    mu: float,
    num_edges: int | None,
    *,
    length: float | None = None,
) -> tuple[list[Contact], NDArray[np.float64]]:
    """Contacts from the solved BMI: projected onto the surface, geometric inward normals.

    The tangent of a linearized cone is the first column of the solved rotation (so the edges
    are the BMI's ``e_ij`` up to the projection). Returns the contacts and the distances of
    the raw BMI points to the admissible surface (before projection).
    """
    centre, L = _frame(geometry, length)
    out, dist = [], []
    for cv in variables:
        raw = centre + L * np.asarray(cv.p.value, dtype=float).reshape(3)
        dist.append(geometry.distance_to_surface(raw))
        p = geometry.project(raw)
        n = geometry.inward_normal(p)
        tangent = None
        if cv.R is not None and cv.R.value is not None:
            t = np.asarray(cv.R.value, dtype=float)[:, 0]
            t = t - (t @ n) * n
            if np.linalg.norm(t) > 1e-6:
                tangent = t
        out.append(Contact(p, n, mu, num_edges, tangent=tangent))
    return out, np.array(dist)


@dataclass(frozen=True)
class GraspVerification:
    """Independent check of a grasp (no BMI quantities used).

    Attributes
    ----------
    on_surface : bool
        Every contact within ``tol`` of the admissible surface.
    max_distance : float
        Largest ``geometry.distance_to_surface`` of the contacts.
    force_closure : bool
        Exact epsilon > 0 (linearized) / SOCP force closure and bracket lower > 0 (SOC).
    epsilon : float
        Exact epsilon (linearized) or the bracket's lower end (second-order), with ``Q_w``.
    epsilon_upper : float
        Equal to ``epsilon`` for linearized cones; the bracket's upper end otherwise.
    rank_margin : float
        ``lambda_min(G G^T)`` (world units, torques about the centre), Eq. (5.27a).
    """

    on_surface: bool
    max_distance: float
    force_closure: bool
    epsilon: float
    epsilon_upper: float
    rank_margin: float

    @property
    def ok(self) -> bool:
        """On the surface and in force closure."""
        return self.on_surface and self.force_closure


def verify_grasp(
    geometry: ContactGeometry,
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    tol: float = 1e-6,
) -> GraspVerification:
    """Check a grasp independently: on the surface to ``tol`` and exact epsilon > 0."""
    from cwslib.grasp.force_closure import grasp_rank_margin

    contacts = list(contacts)
    dmax = max(geometry.distance_to_surface(c.position) for c in contacts)
    rank_margin = grasp_rank_margin([c.position for c in contacts], geometry)
    if all(c.is_linearized for c in contacts):
        e = epsilon_metric(contacts, Q_w, reference_point=geometry)
        fc, lo, hi = e.force_closure and e.epsilon > 0, e.epsilon, e.epsilon
    else:
        fcr = force_closure_conic(contacts)
        br = soc_epsilon_bracket(contacts, Q_w, reference_point=geometry)
        fc, lo, hi = bool(fcr.force_closure) and br.lower > 0, br.lower, br.upper
    return GraspVerification(dmax <= tol, dmax, fc, lo, hi, rank_margin)


@dataclass
class SynthesisResult:
    """Outcome of :func:`synthesize_force_closure`.

    Attributes
    ----------
    contacts : list of Contact
        The synthesized contacts (projected onto the surface, geometric inward normals);
        empty when the BMI returned no point.
    status : str
        ``"converged"``, ``"certified_infeasible"`` or ``"not_converged"`` (of the last
        attempt), see :mod:`cwslib.bmi`.
    num_sdp : int
        SDPs solved over all attempts.
    verification : GraspVerification or None
        Independent check of ``contacts``.
    raw_distance : ndarray
        Distance of the BMI's points to the surface before projection.
    attempts : int
        BMI solves run (one per seed until a verified grasp).
    solve_time_s : float
    bmi : BMIResult or None
        The last BMI result.
    facets : list of int
        Facet index of each contact (polyhedron only).
    """

    contacts: list[Contact]
    status: str
    num_sdp: int
    verification: GraspVerification | None
    raw_distance: NDArray[np.float64]
    attempts: int
    solve_time_s: float
    bmi: BMIResult | None = field(default=None, repr=False)
    facets: list[int] = field(default_factory=list)

    @property
    def success(self) -> bool:
        """BMI converged and the independent verification passed."""
        return self.status == CONVERGED and self.verification is not None and self.verification.ok


def build_force_closure_bmi(
    geometry: ContactGeometry,
    num_contacts: int,
    mu: float,
    num_edges: int | None,
    *,
    length: float | None = None,
    weight_floor: float = 0.1,
) -> tuple[BMIProblem, list[ContactVariables]]:
    """The BMI of Eq. (5.27)-(5.36) (see the module docstring), in the normalized frame.

    ``weight_floor``: strict interior margin as a fraction of the uniform weight
    (``w_ij >= weight_floor / (n n_e)``; second-order: slack ``weight_floor / n``).
    """
    centre, L = _frame(geometry, length)
    prob = BMIProblem()
    cons: list[cp.Constraint] = []
    cvs: list[ContactVariables] = []
    total_force: Any = 0
    total_torque: Any = 0
    normal_sum: Any = 0
    GGt_tl: Any = 0
    GGt_off: Any = 0
    GGt_br: Any = 0
    n = num_contacts
    for i in range(n):
        cv, ci = add_contact_variables(prob, geometry, i, mu, num_edges, length=L)
        cons += ci
        f = prob.variable(f"f{i}", 3)
        cv.declared[f"f{i}"] = f
        if num_edges is not None:
            assert cv.R is not None
            w = prob.variable(f"w{i}", num_edges)
            cv.declared[f"w{i}"] = w
            E0 = friction_cone_edges([0.0, 0.0, 1.0], mu, num_edges, [1.0, 0.0, 0.0])
            RW = prob.bilinear(cp.vec(cv.R, order="F"), w)  # (9, ne): R_ab w_j
            # f = R E0^T w : f_a = sum_b sum_j R_ab E0[j, b] w_j
            rows = []
            for a_ in range(3):
                terms = 0
                for b_ in range(3):
                    terms = terms + RW[a_ + 3 * b_, :] @ E0[:, b_]
                rows.append(terms)
            cons += [f == cp.hstack(rows), w >= weight_floor / (n * num_edges)]
            normal_sum = normal_sum + cp.sum(w)
        else:
            cf = cp.sum(prob.product(cv.axis, f))
            s = weight_floor / n
            cons.append(cp.norm(f, 2) <= math.sqrt(1.0 + mu * mu) * cf - s)  # Eq. (5.30a)
            normal_sum = normal_sum + cf
        total_force = total_force + f
        total_torque = total_torque + prob.cross(cv.p, f)
        PP = prob.bilinear(cv.p, cv.p)
        Sx = skew_expr(cv.p)
        GGt_tl = GGt_tl + np.eye(3)
        GGt_off = GGt_off + Sx
        GGt_br = GGt_br + (cp.trace(PP) * np.eye(3) - PP)
        cvs.append(cv)
    eps_G = rank_threshold(L)
    D2inv = np.diag([1.0, 1.0, 1.0, 1.0 / L**2, 1.0 / L**2, 1.0 / L**2])
    GGt = cp.bmat([[GGt_tl, -GGt_off], [GGt_off, GGt_br]])
    GGt = 0.5 * (GGt + GGt.T)
    cons += [
        total_force == 0,  # Eq. (5.27b)
        total_torque == 0,
        normal_sum == 1,
        GGt - eps_G * D2inv >> 0,  # Eq. (5.27a) in world units
    ]
    prob.add_constraints(cons)
    return prob, cvs


def synthesize_force_closure(
    geometry: ContactGeometry,
    num_contacts: int = 3,
    mu: float = 1.0,
    num_edges: int | None = 4,
    *,
    Q_w: ArrayLike | None = None,
    seeds: Sequence[int] = (0, 1, 2),
    tol: float = 1e-4,
    max_iterations: int = 100,
    restarts: int = 1,
    stall_iterations: int | None = 30,
    surface_tol: float = 1e-6,
    solver: str = "CLARABEL",
) -> SynthesisResult:
    """Find a force-closure grasp on ``geometry`` with the sequential SDP, Eq. (5.27).

    Tries the BMI with each seed in turn (the randomization of Algorithm 4) until the result
    converges *and* passes :func:`verify_grasp`.

    Parameters
    ----------
    geometry : Sphere, Ellipsoid, Cylinder or ConvexPolyhedron
    num_contacts : int
    mu : float
    num_edges : int or None
        Edges of the linearized cones (Eq. 5.31-5.33); None for second-order cones (Eq. 5.30).
    Q_w : array_like, optional
        Metric of the reported exact epsilon (identity by default).
    seeds : sequence of int
        Seeds tried in order.
    tol, max_iterations, restarts, stall_iterations, solver
        Passed to :meth:`cwslib.bmi.BMIProblem.solve` (``tol`` is the rank-gap tolerance in
        the normalized frame).
    surface_tol : float
        On-surface tolerance of the verification (metres).

    Returns
    -------
    SynthesisResult
    """
    if num_contacts < 2:
        raise ValueError("force closure needs at least 2 contacts")
    t0 = time.perf_counter()
    prob, cvs = build_force_closure_bmi(geometry, num_contacts, mu, num_edges)
    total_sdp = 0
    result: SynthesisResult | None = None
    for attempt, seed in enumerate(seeds, start=1):
        res = prob.solve(
            solver=solver,
            tol=tol,
            max_iterations=max_iterations,
            restarts=restarts,
            seed=seed,
            stall_iterations=stall_iterations,
        )
        total_sdp += res.num_sdp
        contacts: list[Contact] = []
        ver = None
        dist = np.full(num_contacts, np.inf)
        if res.x:
            contacts, dist = contacts_from_solution(geometry, cvs, mu, num_edges)
            ver = verify_grasp(geometry, contacts, Q_w, tol=surface_tol)
        facets = (
            [geometry.facet_index(c.position) for c in contacts]
            if isinstance(geometry, ConvexPolyhedron)
            else []
        )
        result = SynthesisResult(
            contacts=contacts,
            status=res.status,
            num_sdp=total_sdp,
            verification=ver,
            raw_distance=dist,
            attempts=attempt,
            solve_time_s=time.perf_counter() - t0,
            bmi=res,
            facets=facets,
        )
        if result.success or res.status == "certified_infeasible":
            break
    assert result is not None
    return result
