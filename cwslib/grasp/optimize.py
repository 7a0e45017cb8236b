"""Grasp optimization: bilinear alternation (Algorithm 1) and binary search (Algorithm 2).

Both maximize the SOS lower bound of the epsilon metric, Eq. (5.41) (linearized cones,
unit-length edges) or Eq. (5.42) (second-order cones), over the contact points and cone axes
(thesis Sec. 5.3.4-5.3.5, Fig. 5-14 to 5-20). Conventions are those of
:mod:`cwslib.grasp.sos_bound` (whitened wrench frame, torques about the object's centre);
contacts are parametrized as in :mod:`cwslib.grasp.synthesis` (normalized frame
``p = centre + L p'``, quaternion cones, surface equations, Eq. 5.34-5.36 for polyhedra).

Algorithm 1, bilinear alternation (:func:`bilinear_alternation`)
    Start from a force-closure grasp; ``l0`` is fixed once from its certificate (``l0 = 1``
    for linearized cones, where that is tight; the ``l0`` of a bisection certificate with
    ``l0`` free for second-order cones). Then repeat

    1. fix ``p_i, c_i, l0``; maximize ``eps`` over ``l1`` and the SOS multipliers ``l2``
       (``l3``): an SDP (:func:`cwslib.grasp.sos_bound.grasp_epsilon_sos`);
    2. fix the multipliers ``l0, l2, l3`` of step 1; search ``p_i, c_i, l1`` and ``eps``
       subject to (5.41a) / (5.42a), the contact-region constraints, ``eps >= eps_k`` and a
       trust region ``|p_i' - p_i'^(k)| <= rho``: a BMI (:class:`cwslib.bmi.BMIProblem`).
       The thesis fixes ``eps`` here and only asks for a feasible point ("quality no worse");
       this implementation keeps ``eps >= eps_k`` as that requirement and adds ``eps`` to the
       BMI objective (weight ``objective_weight``) so that the step makes progress.

    An iteration is accepted only when the BMI converged and, after projecting the points
    onto the surface, step 1 certifies an SOS bound and the exact metric no smaller than
    before (up to ``accept_tol``); otherwise the trust region is halved and step 2 retried.
    So both recorded sequences are non-decreasing by construction.

Algorithm 2, binary search (:func:`binary_search`)
    Bisection on ``eps``: for a trial ``eps`` a BMI feasibility problem searches ``p_i, c_i``
    (facets included, Eq. 5.34-5.36), ``l0`` (``l0 - 1`` SOS) and ``l1``; converged means the
    lower end moves up, otherwise the upper end moves down. The thesis searches every
    multiplier jointly with the contacts; lifting ``l2_ij x v_ij`` needs one 43 x 43 PSD
    block per edge (16 for 4 contacts, Clarabel seconds per SDP), so here the SOS multipliers
    ``l2_ij`` (``l3_i``) are those of the incumbent grasp's certificate (re-computed by one SDP
    after every accepted step) while ``l0`` is free: the products left in the BMI are those of
    the contact kinematics, as in step 2 of Algorithm 1. The lower end starts at the
    incumbent's certified bound (a certificate is at hand) rather than 0; the upper end at
    ``upper_factor`` times the incumbent's exact metric.

Every iteration records the contacts, the SOS bound and the exact metric
(:func:`cwslib.grasp.sos_bound.exact_epsilon`); :meth:`OptimizationResult.table_rows` gives the
rows ``iteration, contact, px, py, pz, nx, ny, nz, tx, ty, tz, mu, num_edges, sos_eps,
exact_eps``.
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

from cwslib.bmi import CONVERGED, BMIProblem
from cwslib.contacts import Contact
from cwslib.errors import SolverError
from cwslib.grasp.geometry import ContactGeometry, ConvexPolyhedron
from cwslib.grasp.sos_bound import (
    NVARS,
    GraspSOSCertificate,
    add_certificate,
    exact_epsilon,
    grasp_epsilon_sos,
    linear_form,
    quadratic_form,
    whitening,
)
from cwslib.grasp.synthesis import (
    ContactVariables,
    add_contact_variables,
    characteristic_length,
    contacts_from_solution,
)
from cwslib.sos import Polynomial, SOSProgram

__all__ = [
    "SPHERE_Q_W",
    "POLYHEDRON_Q_W",
    "ELLIPSOID_Q_W",
    "CYLINDER_Q_W",
    "IterationRecord",
    "OptimizationResult",
    "TABLE_COLUMNS",
    "diamond_polyhedron",
    "build_certificate_bmi",
    "bilinear_alternation",
    "binary_search",
    "pairwise_angles",
    "facets_of",
]

SPHERE_Q_W = np.diag([10.0, 10.0, 10.0, 1000.0, 1000.0, 1000.0])
"""``Q_w`` of the thesis code's sphere grasp."""
POLYHEDRON_Q_W = np.diag([10.0, 10.0, 10.0, 250.0, 250.0, 250.0])
"""``Q_w`` of the thesis code's polyhedron grasp."""
ELLIPSOID_Q_W = np.diag([10.0, 10.0, 10.0, 200.0, 200.0, 200.0])
"""``Q_w`` of the thesis code's ellipsoid grasp."""
CYLINDER_Q_W = np.diag([10.0, 10.0, 10.0, 500.0, 500.0, 500.0])
"""``Q_w`` of the thesis code's cylinder (arm) grasp."""

TABLE_COLUMNS = (
    "iteration",
    "contact",
    "px",
    "py",
    "pz",
    "nx",
    "ny",
    "nz",
    "tx",
    "ty",
    "tz",
    "mu",
    "num_edges",
    "sos_eps",
    "exact_eps",
)
"""Columns of :meth:`OptimizationResult.table_rows`."""


def diamond_polyhedron(
    half_width: float = 0.05, half_height: float = 0.07, shrink: float = 0.2
) -> ConvexPolyhedron:
    """A diamond (square bipyramid, 8 triangular facets) centred at the origin (Fig. 5-18)."""
    w, h = half_width, half_height
    V = np.array([[w, 0, 0], [-w, 0, 0], [0, w, 0], [0, -w, 0], [0, 0, h], [0, 0, -h]], float)
    return ConvexPolyhedron(V, shrink=shrink, centre=np.zeros(3))


def pairwise_angles(contacts: Sequence[Contact], centre: ArrayLike) -> NDArray[np.float64]:
    """Angles (degrees) between the contacts' directions from ``centre``, pairs ``i < j``."""
    c = np.asarray(centre, float)
    U = np.array([(k.position - c) / np.linalg.norm(k.position - c) for k in contacts])
    out = []
    for i in range(len(U)):
        for j in range(i + 1, len(U)):
            out.append(math.degrees(math.acos(float(np.clip(U[i] @ U[j], -1.0, 1.0)))))
    return np.array(out)


@dataclass
class IterationRecord:
    """One iteration of Algorithm 1 or 2.

    Attributes
    ----------
    iteration : int
        0 for the initial grasp.
    contacts : list of Contact
        The incumbent grasp after the iteration.
    eps_sos : float
        Certified SOS lower bound of the incumbent (Eq. 5.41 / 5.42).
    eps_exact : float
        Exact metric (linearized) or the lower end of the second-order bracket.
    eps_exact_upper : float
        Equal to ``eps_exact`` (linearized) or the bracket's upper end.
    accepted : bool
        Whether the iteration changed the incumbent.
    trial_eps : float or None
        Binary search: the ``eps`` tested; alternation: the BMI's ``eps``.
    bmi_status : str
        Status of the iteration's BMI (``""`` for iteration 0).
    num_sdp : int
        SDPs solved in the iteration (BMI and certificates).
    time_s : float
        Wall time of the iteration.
    note : str
    """

    iteration: int
    contacts: list[Contact]
    eps_sos: float
    eps_exact: float
    eps_exact_upper: float
    accepted: bool
    trial_eps: float | None = None
    bmi_status: str = ""
    num_sdp: int = 0
    time_s: float = 0.0
    note: str = ""


@dataclass
class OptimizationResult:
    """History of :func:`bilinear_alternation` or :func:`binary_search`.

    Attributes
    ----------
    method : str
        ``"bilinear_alternation"`` or ``"binary_search"``.
    history : list of IterationRecord
        Iteration 0 is the initial grasp.
    solve_time_s : float
    bracket : tuple of float or None
        Final ``(lower, upper)`` of the binary search.
    """

    method: str
    history: list[IterationRecord] = field(default_factory=list)
    solve_time_s: float = 0.0
    bracket: tuple[float, float] | None = None

    @property
    def contacts(self) -> list[Contact]:
        """The final (best) grasp."""
        return self.history[-1].contacts

    @property
    def eps_sos(self) -> list[float]:
        """SOS bound of the incumbent after each iteration."""
        return [h.eps_sos for h in self.history]

    @property
    def eps_exact(self) -> list[float]:
        """Exact metric of the incumbent after each iteration."""
        return [h.eps_exact for h in self.history]

    @property
    def num_sdp(self) -> int:
        """SDPs solved in total."""
        return sum(h.num_sdp for h in self.history)

    def table_rows(self, accepted_only: bool = False) -> list[dict[str, Any]]:
        """One row per iteration and contact, keys :data:`TABLE_COLUMNS`.

        ``num_edges`` is None (an empty CSV cell) for a second-order cone; ``exact_eps`` is the
        bracket's lower end.
        """
        rows = []
        for h in self.history:
            if accepted_only and h.iteration > 0 and not h.accepted:
                continue
            for k, c in enumerate(h.contacts):
                rows.append(
                    {
                        "iteration": h.iteration,
                        "contact": k,
                        "px": float(c.position[0]),
                        "py": float(c.position[1]),
                        "pz": float(c.position[2]),
                        "nx": float(c.normal[0]),
                        "ny": float(c.normal[1]),
                        "nz": float(c.normal[2]),
                        "tx": float(c.tangent[0]),
                        "ty": float(c.tangent[1]),
                        "tz": float(c.tangent[2]),
                        "mu": float(c.mu),
                        "num_edges": None if c.num_edges is None else int(c.num_edges),
                        "sos_eps": h.eps_sos,
                        "exact_eps": h.eps_exact,
                    }
                )
        return rows


def _skew(p: cp.Expression) -> cp.Expression:
    z = cp.Constant(0.0)
    return cp.bmat([[z, -p[2], p[1]], [p[2], z, -p[0]], [-p[1], p[0], z]])


def build_certificate_bmi(
    geometry: ContactGeometry,
    reference: Sequence[Contact],
    Qh: NDArray[np.float64],
    certificate: GraspSOSCertificate,
    *,
    eps: float | None = None,
    eps_floor: float | None = None,
    free_l0: bool = False,
    trust_radius: float | None = None,
    length: float | None = None,
) -> tuple[BMIProblem, list[ContactVariables], cp.Variable | None]:
    """The BMI of Eq. (5.41a) / (5.42a) in the contacts with the SOS multipliers fixed.

    Parameters
    ----------
    geometry : ContactGeometry
    reference : sequence of Contact
        The incumbent grasp (number of contacts, ``mu``, cone model, trust-region centre).
    Qh : ndarray
        ``Q_w^(1/2)`` (:func:`cwslib.grasp.sos_bound.whitening`).
    certificate : GraspSOSCertificate
        Supplies the fixed ``l2`` (``l3``) and, unless ``free_l0``, ``l0``.
    eps : float, optional
        Fixed level (Algorithm 2). When None, ``eps`` is a BMI variable (returned) with
        ``eps >= eps_floor`` (Algorithm 1, step 2).
    free_l0 : bool
        ``l0 = 1 + SOS`` free (needs a fixed ``eps``) instead of the certificate's.
    trust_radius : float, optional
        ``|p_i' - p_i'^ref| <= trust_radius`` in the normalized frame.
    length : float, optional
        ``L`` of the normalized frame.

    Returns
    -------
    (BMIProblem, list of ContactVariables, eps variable or None)
    """
    reference = list(reference)
    centre = np.asarray(geometry.centre, float)
    L = characteristic_length(geometry) if length is None else float(length)
    mu = reference[0].mu
    ne = reference[0].num_edges
    prob = BMIProblem()
    prog = SOSProgram(NVARS)
    cons: list[cp.Constraint] = []
    cvs: list[ContactVariables] = []
    lin_terms: list[Polynomial] = []
    quad_terms: list[Polynomial] = []
    for i, ref in enumerate(reference):
        cv, ci = add_contact_variables(prob, geometry, i, mu, ne, length=L)
        cons += ci
        if trust_radius is not None:
            p_ref = (ref.position - centre) / L
            cons.append(cp.norm(cv.p - p_ref, 2) <= trust_radius)
        if ne is not None:
            for e in cv.edges:
                v = Qh @ cp.hstack([e, L * prob.cross(cv.p, e)])
                lin_terms.append(linear_form(v))
        else:
            g = prob.variable(f"g{i}", 6)
            cv.declared[f"g{i}"] = g
            cons.append(g == Qh @ cp.hstack([cv.axis, L * prob.cross(cv.p, cv.axis)]))
            lin_terms.append(linear_form(g))
            GG = prob.bilinear(g, g)
            PP = prob.bilinear(cv.p, cv.p)
            S = _skew(cv.p)
            eye = np.eye(3)
            GGt = cp.bmat([[eye, -L * S], [L * S, L**2 * (cp.trace(PP) * eye - PP)]])
            HH = Qh @ GGt @ Qh
            M6 = (1.0 + mu * mu) * GG - mu * mu * HH
            M6 = 0.5 * (M6 + M6.T)
            M = cp.bmat(
                [
                    [M6, cp.reshape(g, (6, 1), order="F")],
                    [cp.reshape(g, (1, 6), order="F"), np.ones((1, 1))],
                ]
            )
            quad_terms.append(quadratic_form(M))
        cvs.append(cv)
    eps_var: cp.Variable | None = None
    if eps is None:
        if free_l0:
            raise ValueError("free_l0 needs a fixed eps (l0 eps would be bilinear)")
        eps_var = prob.variable("eps")
        level: Any = eps_var
        if eps_floor is not None:
            cons.append(eps_var >= eps_floor)
    else:
        level = float(eps)
    add_certificate(
        prog,
        level,
        None if free_l0 else certificate.l0,
        lin_terms,
        quad_terms,
        l2=certificate.l2,
        l3=certificate.l3 if quad_terms else None,
        l0_floor=1.0,
    )
    prob.add_constraints(cons, prog.constraints)
    return prob, cvs, eps_var


def _record(
    it: int,
    contacts: list[Contact],
    cert: GraspSOSCertificate,
    Q_w: NDArray,
    geometry: ContactGeometry,
    **kw: Any,
) -> IterationRecord:
    lo, hi = exact_epsilon(contacts, Q_w, geometry)
    return IterationRecord(it, contacts, cert.eps, lo, hi, **kw)


def _certify(
    contacts: Sequence[Contact],
    Q_w: NDArray,
    geometry: ContactGeometry,
    l0: Any,
    solver: str,
) -> GraspSOSCertificate:
    return grasp_epsilon_sos(contacts, Q_w, reference_point=geometry, l0=l0, solver=solver)


def bilinear_alternation(
    geometry: ContactGeometry,
    initial: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    l0: str = "auto",
    max_iterations: int = 8,
    trust_radius: float = 0.3,
    min_trust_radius: float = 0.02,
    objective_weight: float = 2.0,
    rtol: float = 1e-3,
    accept_tol: float = 1e-9,
    bmi_tol: float = 1e-4,
    bmi_iterations: int = 30,
    stall_iterations: int | None = 6,
    bmi_restarts: int = 0,
    seed: int = 0,
    solver: str = "CLARABEL",
    time_limit_s: float | None = None,
) -> OptimizationResult:
    """Algorithm 1: maximize the SOS epsilon bound by alternating an SDP and a BMI.

    Parameters
    ----------
    geometry : ContactGeometry
        A sphere in the thesis' example (any geometry of :mod:`cwslib.grasp.synthesis`).
    initial : sequence of Contact
        A force-closure grasp on ``geometry`` (all linearized, or all second-order).
    Q_w : array_like, optional
        Disturbance metric (:data:`SPHERE_Q_W` by default).
    l0 : {"auto", "one", "feasibility", "bisection"}
        How ``l0`` is fixed once at the start (:func:`grasp_epsilon_sos`; ``"auto"``: 1 for
        linearized cones, a bisection certificate's ``l0`` for second-order cones).
    max_iterations : int
        Alternation iterations (each one SDP for step 1 plus one BMI for step 2, more when a
        step is retried with a smaller trust region).
    trust_radius, min_trust_radius : float
        Initial and smallest trust-region radius (normalized frame); halved on a step that
        does not improve both metrics.
    objective_weight : float
        Weight of ``-eps`` in the BMI's objective; halved (with the trust radius scaled by
        0.7) whenever the BMI does not converge, and recovered by 1.5x after an accepted step.
    rtol : float
        Stop when an accepted iteration improves the SOS bound by less than ``rtol``
        (relative).
    accept_tol : float
        Relative slack of the monotonicity test of an iteration.
    bmi_tol, bmi_iterations, bmi_restarts, stall_iterations, seed, solver
        Settings of :meth:`cwslib.bmi.BMIProblem.solve`.
    time_limit_s : float, optional
        Stop starting new iterations after this wall time.

    Returns
    -------
    OptimizationResult
    """
    t_start = time.perf_counter()
    Q = np.asarray(SPHERE_Q_W if Q_w is None else Q_w, dtype=float)
    Qh = whitening(Q)
    contacts = list(initial)
    cert = grasp_epsilon_sos(contacts, Q, reference_point=geometry, l0=l0, solver=solver)
    if not np.isfinite(cert.eps):
        raise ValueError("the initial grasp has no SOS certificate (not in force closure?)")
    l0_poly = cert.l0  # fixed for the rest of the run (step 1 of every iteration)
    out = OptimizationResult("bilinear_alternation")
    rec = _record(0, contacts, cert, Q, geometry, accepted=True, num_sdp=cert.num_sdp)
    rec.time_s = time.perf_counter() - t_start
    out.history.append(rec)
    rho = trust_radius
    weight = objective_weight
    for it in range(1, max_iterations + 1):
        if time_limit_s is not None and time.perf_counter() - t_start > time_limit_s:
            break
        t_it = time.perf_counter()
        best = out.history[-1]
        n_sdp = 0
        accepted = False
        note = ""
        status = ""
        trial = None
        while rho >= min_trust_radius and not accepted:
            prob, cvs, eps_var = build_certificate_bmi(
                geometry, contacts, Qh, cert, eps_floor=best.eps_sos, trust_radius=rho
            )
            prob.maximize(eps_var, weight=weight)
            res = prob.solve(
                solver=solver,
                tol=bmi_tol,
                max_iterations=bmi_iterations,
                restarts=bmi_restarts,
                seed=seed + it,
                stall_iterations=stall_iterations,
            )
            n_sdp += res.num_sdp
            status = res.status
            if res.status != CONVERGED:
                note = f"BMI {res.status} at rho={rho:g}, weight={weight:g}"
                rho *= 0.7
                weight *= 0.5
                continue
            trial = float(res.x["eps"])
            new_contacts, _ = contacts_from_solution(
                geometry, cvs, contacts[0].mu, contacts[0].num_edges
            )
            try:
                new_cert = _certify(new_contacts, Q, geometry, l0_poly, solver)
            except SolverError as exc:
                note = f"step 1 failed at rho={rho:g}: {exc}"
                rho *= 0.5
                continue
            n_sdp += new_cert.num_sdp
            lo, hi = exact_epsilon(new_contacts, Q, geometry)
            ok_sos = new_cert.eps >= best.eps_sos * (1.0 - accept_tol)
            ok_exact = lo >= best.eps_exact * (1.0 - accept_tol)
            if ok_sos and ok_exact:
                accepted = True
                contacts, cert = new_contacts, new_cert
                rec = IterationRecord(
                    it, contacts, new_cert.eps, lo, hi, True, trial, status, n_sdp, 0.0, note
                )
            else:
                note = (
                    f"rejected at rho={rho:g}: sos {new_cert.eps:.6g} exact {lo:.6g} "
                    f"(incumbent {best.eps_sos:.6g}, {best.eps_exact:.6g})"
                )
                rho *= 0.5
        if not accepted:
            rec = IterationRecord(
                it,
                contacts,
                best.eps_sos,
                best.eps_exact,
                best.eps_exact_upper,
                False,
                trial,
                status,
                n_sdp,
                0.0,
                note or "trust region below minimum",
            )
        rec.time_s = time.perf_counter() - t_it
        out.history.append(rec)
        if not accepted:
            break
        if rec.eps_sos - best.eps_sos < rtol * max(abs(best.eps_sos), 1e-12):
            break
        rho = min(trust_radius, 1.5 * rho)
        weight = min(objective_weight, 1.5 * weight)
    out.solve_time_s = time.perf_counter() - t_start
    return out


def binary_search(
    geometry: ContactGeometry,
    initial: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    upper: float | None = None,
    upper_factor: float = 2.0,
    max_steps: int = 8,
    rtol: float = 0.02,
    trust_radius: float | None = None,
    bmi_tol: float = 1e-4,
    bmi_iterations: int = 30,
    bmi_restarts: int = 0,
    stall_iterations: int | None = 6,
    seed: int = 0,
    solver: str = "CLARABEL",
    time_limit_s: float | None = None,
) -> OptimizationResult:
    """Algorithm 2: bisection on ``eps`` with a BMI feasibility problem per step.

    Parameters
    ----------
    geometry : ContactGeometry
        The diamond polyhedron in the thesis' example (:func:`diamond_polyhedron`).
    initial : sequence of Contact
        A force-closure grasp (its certificate supplies the fixed SOS multipliers).
    Q_w : array_like, optional
        Disturbance metric (:data:`POLYHEDRON_Q_W` by default).
    upper : float, optional
        Initial upper end of the bisection (``upper_factor`` times the initial exact metric
        by default).
    max_steps : int
        Bisection steps.
    rtol : float
        Stop when ``upper - lower < rtol * upper``.
    trust_radius : float, optional
        Optional trust region (normalized frame); None lets contacts move to any facet.
    bmi_tol, bmi_iterations, bmi_restarts, stall_iterations, seed, solver
        Settings of :meth:`cwslib.bmi.BMIProblem.solve`. A non-converged BMI lowers the
        upper end; since that proves nothing, the upper end is reset to ``upper_factor``
        times the lower end whenever a certified level passes it.
    time_limit_s : float, optional
        Stop starting new steps after this wall time.

    Returns
    -------
    OptimizationResult
        ``history[k].trial_eps`` is the level tested at step ``k``; ``bracket`` the final
        ``(lower, upper)``.
    """
    t_start = time.perf_counter()
    Q = np.asarray(POLYHEDRON_Q_W if Q_w is None else Q_w, dtype=float)
    Qh = whitening(Q)
    contacts = list(initial)
    cert = _certify(contacts, Q, geometry, "one", solver)
    out = OptimizationResult("binary_search")
    rec = _record(0, contacts, cert, Q, geometry, accepted=True, num_sdp=cert.num_sdp)
    rec.time_s = time.perf_counter() - t_start
    out.history.append(rec)
    lo = cert.eps
    hi = upper if upper is not None else upper_factor * max(rec.eps_exact, lo)
    for step in range(1, max_steps + 1):
        if hi - lo < rtol * hi:
            break
        if time_limit_s is not None and time.perf_counter() - t_start > time_limit_s:
            break
        t_it = time.perf_counter()
        best = out.history[-1]
        mid = 0.5 * (lo + hi)
        prob, cvs, _ = build_certificate_bmi(
            geometry, contacts, Qh, cert, eps=mid, free_l0=True, trust_radius=trust_radius
        )
        res = prob.solve(
            solver=solver,
            tol=bmi_tol,
            max_iterations=bmi_iterations,
            restarts=bmi_restarts,
            seed=seed + step,
            stall_iterations=stall_iterations,
        )
        n_sdp = res.num_sdp
        accepted = False
        note = ""
        if res.status == CONVERGED:
            new_contacts, _ = contacts_from_solution(
                geometry, cvs, contacts[0].mu, contacts[0].num_edges
            )
            new_cert = _certify(new_contacts, Q, geometry, "one", solver)
            n_sdp += new_cert.num_sdp
            elo, ehi = exact_epsilon(new_contacts, Q, geometry)
            if new_cert.eps >= best.eps_sos and elo >= best.eps_exact:
                accepted = True
                lo = max(lo, new_cert.eps)  # the re-certified bound (l0 = 1), not mid
                if new_cert.eps < mid:
                    note = f"BMI converged at {mid:.6g}, re-certified {new_cert.eps:.6g}"
                if lo >= hi:  # a BMI failure above is no proof: search higher
                    hi = upper_factor * lo
                contacts, cert = new_contacts, new_cert
                rec = IterationRecord(
                    step,
                    contacts,
                    new_cert.eps,
                    elo,
                    ehi,
                    True,
                    mid,
                    res.status,
                    n_sdp,
                    0.0,
                    note,
                )
            else:
                note = f"converged but not better (sos {new_cert.eps:.6g}, exact {elo:.6g})"
                hi = mid
        else:
            hi = mid
            note = f"BMI {res.status}"
        if not accepted:
            rec = IterationRecord(
                step,
                contacts,
                best.eps_sos,
                best.eps_exact,
                best.eps_exact_upper,
                False,
                mid,
                res.status,
                n_sdp,
                0.0,
                note,
            )
        rec.time_s = time.perf_counter() - t_it
        out.history.append(rec)
    out.bracket = (lo, hi)
    out.solve_time_s = time.perf_counter() - t_start
    return out


def facets_of(geometry: ConvexPolyhedron, contacts: Sequence[Contact]) -> list[int]:
    """Facet index of each contact (:meth:`ConvexPolyhedron.facet_index`)."""
    return [geometry.facet_index(c.position) for c in contacts]
