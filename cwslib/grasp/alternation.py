"""Algorithm 1 of the thesis: bilinear alternation on the SOS epsilon bound (Sec. 5.3.4).

Maximizes the SOS lower bound of the epsilon metric, Eq. (5.41) (linearized cones, unit-length
edges) or Eq. (5.42) (second-order cones), over the contact points and cone axes (Fig. 5-14 to
5-17). Start from a force-closure grasp; ``l0`` is fixed from its certificate (the ``l0`` of a
bisection certificate with ``l0 - 1`` SOS; ``l0 = 1`` is loose near the even grasp, see
``bilinear_alternation``'s ``l0``) and re-fixed at the incumbent whenever the alternation stalls
(the thesis' step 1 takes ``l0`` from step 2). Then repeat

1. fix ``p_i, c_i, l0``; maximize ``eps`` over ``l1`` and the SOS multipliers ``l2`` (``l3``):
   an SDP (:func:`cwslib.grasp.sos_bound.grasp_epsilon_sos`);
2. fix the multipliers ``l0, l2, l3`` of step 1; search ``p_i, c_i, l1`` and ``eps`` subject to
   (5.41a) / (5.42a), the contact-region constraints, ``eps >= eps_k`` and a trust region
   ``|p_i' - p_i'^(k)| <= rho``: a BMI (:func:`cwslib.grasp.certificate_bmi.build_certificate_bmi`).
   The thesis fixes ``eps`` here and only asks for a feasible point ("quality no worse"); this
   implementation keeps ``eps >= eps_k`` as that requirement and adds ``eps`` to the BMI
   objective (weight ``objective_weight``) so that the step makes progress
   (``step2="feasibility"`` runs the thesis' step instead). Its Algorithm 4 starts at the
   incumbent grasp (``warm_start``), so a step usually costs one SDP.

Measured on the 3-contact sphere from a non-degenerate start (``experiments.grasp``): with
``l0 = 1`` the alternation stalls about 10 deg from even (eps 87 % of the optimum, the step-1
multipliers ``l1`` growing to ~600); with the ``l0`` of an ``l0``-free certificate, refreshed
at stalls, it ends within 2 deg and 2 % of the even grasp. The line search below lands on kinks
where the fixed-``l0`` bound is loose and stalls earlier (0.437 against 0.488).

Optionally (``extrapolate``) each accepted step is followed by a line search along it, scored
by the exact metric and certified by step 1 (not in the thesis).

An iteration is accepted only when the BMI converged and, after projecting the points onto the
surface, step 1 certifies an SOS bound and the exact metric no smaller than before (up to
``accept_tol``); otherwise the trust region is halved and step 2 retried. So both recorded
sequences are non-decreasing by construction.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import CONVERGED
from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact
from cwslib.errors import SolverError
from cwslib.grasp.certificate_bmi import build_certificate_bmi, incumbent_point
from cwslib.grasp.examples import SPHERE_Q_W
from cwslib.grasp.records import IterationRecord, OptimizationResult, SDPTimings
from cwslib.grasp.sos_bound import (
    GraspSOSCertificate,
    certificate_solver_options,
    exact_epsilon,
    grasp_epsilon_sos,
    whitening,
)
from cwslib.grasp.steps import (
    BMISettings,
    certify,
    initial_record,
    read_contacts,
    unchanged_record,
)

__all__ = ["bilinear_alternation"]


@dataclass
class _Problem:
    """What stays fixed during a run: the object, the metric, ``l0`` and the settings."""

    geometry: ContactGeometry
    Q: NDArray[np.float64]
    Qh: NDArray[np.float64]
    l0: Any  # replaced when refreshed (bilinear_alternation's l0_refreshes)
    bmi: BMISettings
    accept_tol: float
    step2: str
    stats: SDPTimings
    warm_start: bool = True
    recertify: bool = False


@dataclass
class _State:
    """The incumbent grasp, its certificate and the trust-region radius and weight."""

    contacts: list[Contact]
    cert: GraspSOSCertificate
    rho: float
    weight: float


@dataclass
class _Attempt:
    """Outcome of one step 2 (and step 1 on its result) at the current trust radius."""

    num_sdp: int
    status: str
    trial: float | None = None
    note: str = ""
    record: IterationRecord | None = None  # set when accepted
    cert: GraspSOSCertificate | None = None
    rho_factor: float = 1.0
    weight_factor: float = 1.0


def _attempt(ctx: _Problem, st: _State, it: int, best: IterationRecord, seed: int) -> _Attempt:
    """Step 2 at radius ``st.rho``, then step 1 on the projected contacts and the test."""
    t_build = time.perf_counter()
    if ctx.step2 == "feasibility":  # the thesis' step 2: eps fixed at eps_k, l0 and l1 free
        prob, cvs, eps_var = build_certificate_bmi(
            ctx.geometry,
            st.contacts,
            ctx.Qh,
            st.cert,
            eps=min(best.eps_sos, st.cert.eps),
            free_l0=True,
            trust_radius=st.rho,
        )
    else:
        prob, cvs, eps_var = build_certificate_bmi(
            ctx.geometry,
            st.contacts,
            ctx.Qh,
            st.cert,
            eps_floor=min(best.eps_sos, st.cert.eps),
            trust_radius=st.rho,
        )
        prob.maximize(eps_var, weight=st.weight)
    prob.compile()
    initial = None
    if ctx.warm_start:
        pt = incumbent_point(ctx.geometry, st.contacts, ctx.Qh)
        initial = {k: v for k, v in pt.items() if k in prob.variables}
    build_s = time.perf_counter() - t_build
    res = ctx.bmi.solve(prob, seed, initial)
    ctx.stats.add_bmi(res, build_s)
    out = _Attempt(res.num_sdp, res.status)
    if res.status != CONVERGED:
        out.note = f"BMI {res.status} at rho={st.rho:g}, weight={st.weight:g}"
        out.rho_factor, out.weight_factor = 0.7, 0.5
        return out
    out.trial = float(res.x["eps"]) if eps_var is not None else best.eps_sos
    new_contacts = read_contacts(ctx.geometry, cvs, st.contacts)
    try:
        new_cert = certify(new_contacts, ctx.Q, ctx.geometry, ctx.l0, ctx.bmi.solver)
    except SolverError as exc:
        out.note = f"step 1 failed at rho={st.rho:g}: {exc}"
        out.rho_factor = 0.5
        return out
    ctx.stats.add_certificate(new_cert)
    out.num_sdp += new_cert.num_sdp
    lo, hi = exact_epsilon(new_contacts, ctx.Q, ctx.geometry)
    ok_sos = new_cert.eps >= best.eps_sos * (1.0 - ctx.accept_tol)
    ok_exact = lo >= best.eps_exact * (1.0 - ctx.accept_tol)
    if ctx.recertify and ok_exact and not ok_sos:
        # the fixed l0 is loose at the new grasp: its bound with l0 free decides
        try:
            free = grasp_epsilon_sos(new_contacts, ctx.Q, reference_point=ctx.geometry,
                                     l0="bisection", bisection_from=best.eps_sos,
                                     solver=ctx.bmi.solver)
        except SolverError:
            free = None
        if free is not None and np.isfinite(free.eps):
            ctx.stats.add_certificate(free)
            out.num_sdp += free.num_sdp
            if free.eps >= best.eps_sos * (1.0 - ctx.accept_tol):
                new_cert, ok_sos, ctx.l0 = free, True, free.l0
    if ok_sos and ok_exact:
        out.record = IterationRecord(it, new_contacts, new_cert.eps, lo, hi, True, out.trial)
        out.cert = new_cert
        return out
    out.note = (
        f"rejected at rho={st.rho:g}: sos {new_cert.eps:.6g} exact {lo:.6g} "
        f"(incumbent {best.eps_sos:.6g}, {best.eps_exact:.6g})"
    )
    out.rho_factor = 0.5
    return out


def _iteration(
    ctx: _Problem, st: _State, it: int, best: IterationRecord, min_rho: float, seed: int
) -> IterationRecord:
    """One iteration: attempts with a shrinking trust region until one is accepted."""
    n_sdp = 0
    note = ""
    status = ""
    trial = None
    while st.rho >= min_rho:
        a = _attempt(ctx, st, it, best, seed)
        n_sdp += a.num_sdp
        status = a.status
        if a.trial is not None:
            trial = a.trial
        if a.record is not None and a.cert is not None:
            st.contacts, st.cert = a.record.contacts, a.cert
            a.record.bmi_status, a.record.num_sdp, a.record.note = status, n_sdp, note
            return a.record
        note = a.note
        st.rho *= a.rho_factor
        if a.weight_factor != 1.0:
            st.weight *= a.weight_factor
    return unchanged_record(it, best, trial, status, n_sdp, note or "trust region below minimum")


def _extrapolate(
    ctx: _Problem,
    st: _State,
    prev: IterationRecord,
    rec: IterationRecord,
    factors: Sequence[float],
) -> None:
    """Line search along the accepted step: contacts ``p + f (p - p_prev)`` projected on the
    surface, scored by the exact metric; the best one replaces ``rec``'s grasp when step 1
    certifies it no worse (one SDP). Not in the thesis: it only accelerates the slow,
    certified-monotone progress of Algorithm 1."""
    g = ctx.geometry
    best_c, best_e = None, rec.eps_exact
    for f in factors:
        trial = []
        for c0, c1 in zip(prev.contacts, rec.contacts, strict=True):
            q = g.project(c1.position + f * (c1.position - c0.position))
            trial.append(Contact(q, g.inward_normal(q), c1.mu, c1.num_edges, tangent=c1.tangent))
        e, _ = exact_epsilon(trial, ctx.Q, g)
        if e > best_e:
            best_c, best_e = trial, e
    if best_c is None:
        return
    try:
        cert = certify(best_c, ctx.Q, g, ctx.l0, ctx.bmi.solver)
    except SolverError:
        return
    ctx.stats.add_certificate(cert)
    rec.num_sdp += cert.num_sdp
    if cert.eps >= rec.eps_sos:
        lo, hi = exact_epsilon(best_c, ctx.Q, g)
        rec.contacts, rec.eps_sos, rec.eps_exact, rec.eps_exact_upper = best_c, cert.eps, lo, hi
        rec.note = (rec.note + "; " if rec.note else "") + "extrapolated"
        st.contacts, st.cert = best_c, cert


def bilinear_alternation(
    geometry: ContactGeometry,
    initial: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    l0: str = "auto",
    max_iterations: int = 8,
    trust_radius: float = 0.3,
    min_trust_radius: float = 0.02,
    objective_weight: float = 20.0,
    rtol: float = 1e-3,
    accept_tol: float = 1e-9,
    bmi_tol: float = 1e-4,
    bmi_iterations: int = 30,
    stall_iterations: int | None = 6,
    bmi_restarts: int = 0,
    seed: int = 0,
    solver: str = "CLARABEL",
    time_limit_s: float | None = None,
    step2: str = "maximize",
    extrapolate: Sequence[float] = (),
    warm_start: bool = True,
    l0_refreshes: int = 3,
    patience: int = 2,
    recertify: bool = False,
) -> OptimizationResult:
    """Algorithm 1: maximize the SOS epsilon bound by alternating an SDP and a BMI.

    Parameters
    ----------
    geometry : ContactGeometry
        A sphere in the thesis' example (any geometry of :mod:`cwslib.grasp.synthesis`).
    initial : sequence of Contact
        A force-closure grasp on ``geometry`` (all linearized, or all second-order).
    Q_w : array_like, optional
        Disturbance metric (:data:`~cwslib.grasp.examples.SPHERE_Q_W` by default).
    l0 : {"auto", "one", "feasibility", "bisection"}
        How ``l0`` is fixed at the start (:func:`grasp_epsilon_sos`; ``"auto"`` is
        ``"bisection"``, the ``l0`` of a certificate with ``l0 - 1`` SOS, for both cone
        models: ``l0 = 1`` is tight on generic grasps but 7 % low on the even sphere grasp,
        where its ``l1`` grows to ~2500 and the step-2 SDPs fail, so the alternation with
        ``l0 = 1`` stalls about 10 deg from even).
    max_iterations : int
        Alternation iterations (each one SDP for step 1 plus one BMI for step 2, more when a
        step is retried with a smaller trust region).
    trust_radius, min_trust_radius : float
        Initial and smallest trust-region radius (normalized frame); halved on a step that
        does not improve both metrics.
    objective_weight : float
        Weight of ``-eps`` in the BMI's objective; halved (with the trust radius scaled by
        0.7) whenever the BMI does not converge, and recovered by 1.5x after an accepted step.
        Against the proximal term ``|x - x_k|^2`` of the warm-started Algorithm 4 it sets the
        step length (20: about twice the progress per iteration of 2 on the sphere; 100 makes
        a third of the BMIs fail).
    rtol : float
        An iteration that improves the SOS bound by less than ``rtol`` (relative) stalls:
        ``l0`` is refreshed (below) and the run goes on; it stops at a stall after
        ``l0_refreshes`` refreshes.
    accept_tol : float
        Relative slack of the monotonicity test of an iteration.
    bmi_tol, bmi_iterations, bmi_restarts, stall_iterations, seed, solver
        Settings of :meth:`cwslib.bmi.BMIProblem.solve` (``seed + iteration`` per iteration).
    time_limit_s : float, optional
        Stop starting new iterations after this wall time.
    step2 : {"maximize", "feasibility"}
        ``"maximize"``: step 2 with ``eps >= eps_k`` a variable maximized (this
        implementation's modification); ``"feasibility"``: the thesis' step 2, ``eps`` fixed
        at ``eps_k`` and ``l0``, ``l1`` free, any feasible grasp accepted by the BMI.
    extrapolate : sequence of float
        After each accepted iteration, try the contacts moved on by these multiples of the
        step (projected on the surface; the best by the exact metric, kept if step 1 certifies
        it no worse; :func:`_extrapolate`). Empty (default): the plain alternation.

    warm_start : bool
        Start each BMI's Algorithm 4 at the incumbent grasp (step 0 minimizes
        ``trace(X) - 2 x_k^T x`` around it, :func:`cwslib.grasp.certificate_bmi.
        incumbent_point`) instead of the plain trace heuristic: one SDP per step 2 instead of
        two to three (not in the thesis).
    l0_refreshes : int
        At most this many times, when an iteration stalls, re-fix ``l0`` at the incumbent
        from a certificate with ``l0`` free (:func:`_refresh_l0`; the thesis' step 1 takes
        ``l0`` from the previous step 2); the run goes on after each. 0: ``l0`` fixed for
        the whole run.
    patience : int
        Stop after this many consecutive iterations without an accepted step (refreshing
        ``l0`` does not count as one): past that point the trust radius and the weight only
        shrink (measured on the second-order-cone sphere, where up to 45 SDPs per iteration
        were spent after the last accepted step).
    recertify : bool
        When step 1 (``l0`` fixed) certifies less than the incumbent's bound although the
        exact metric rose, certify the new grasp with ``l0`` free (bisection from the
        incumbent's bound) and accept it, with that ``l0`` from then on, if that bound is no
        smaller (the incumbent's bound may itself come from an ``l0``-free refresh, so the
        two step-1 bounds are not comparable). Off by default.

    Returns
    -------
    OptimizationResult
        Every iteration's contacts, SOS bound and exact metric
        (:func:`cwslib.grasp.sos_bound.exact_epsilon`).
    """
    t_start = time.perf_counter()
    Q = np.asarray(SPHERE_Q_W if Q_w is None else Q_w, dtype=float)
    Qh = whitening(Q)
    contacts = list(initial)
    if isinstance(l0, str) and l0 == "auto":
        l0 = "bisection"
    cert = grasp_epsilon_sos(contacts, Q, reference_point=geometry, l0=l0, solver=solver)
    if not np.isfinite(cert.eps):
        raise ValueError("the initial grasp has no SOS certificate (not in force closure?)")
    if step2 not in ("maximize", "feasibility"):
        raise ValueError(f"step2 must be 'maximize' or 'feasibility', got {step2!r}")
    bmi = BMISettings(bmi_tol, bmi_iterations, bmi_restarts, stall_iterations, solver,
                      certificate_solver_options(solver))
    out = OptimizationResult("bilinear_alternation", variant=step2)
    out.timings.add_certificate(cert)
    # l0 is fixed in step 1 of every iteration, refreshed when the alternation stalls
    ctx = _Problem(geometry, Q, Qh, cert.l0, bmi, accept_tol, step2, out.timings, warm_start,
                   recertify)
    st = _State(contacts, cert, trust_radius, objective_weight)
    out.history.append(initial_record(contacts, cert, Q, geometry, t_start))
    if patience < 1:
        raise ValueError(f"patience must be >= 1, got {patience}")
    refreshes = idle = 0
    for it in range(1, max_iterations + 1):
        if time_limit_s is not None and time.perf_counter() - t_start > time_limit_s:
            break
        t_it = time.perf_counter()
        best = out.history[-1]
        rec = _iteration(ctx, st, it, best, min_trust_radius, seed + it)
        if rec.accepted and extrapolate:
            _extrapolate(ctx, st, best, rec, extrapolate)
        stalled = not rec.accepted or rec.eps_sos - best.eps_sos < rtol * max(
            abs(best.eps_sos), 1e-12
        )
        if stalled and refreshes < l0_refreshes:
            refreshes += 1
            stalled = not _refresh_l0(ctx, st, rec, rtol)
        rec.time_s = time.perf_counter() - t_it
        out.history.append(rec)
        idle = 0 if rec.accepted else idle + 1
        if stalled or idle >= patience:
            break
        st.rho = min(trust_radius, 1.5 * st.rho)
        st.weight = min(objective_weight, 1.5 * st.weight)
    out.solve_time_s = time.perf_counter() - t_start
    return out


def _refresh_l0(ctx: _Problem, st: _State, rec: IterationRecord, rtol: float) -> bool:
    """Re-fix ``l0`` at the incumbent grasp from a certificate with ``l0`` free (``l0 - 1``
    SOS): bisection on ``eps`` from ``(1 - rtol)`` times the incumbent's bound up to the exact
    metric. Its ``l0`` is used in step 1 from the next iteration on (as the thesis' step 1
    uses the ``l0`` found by step 2) and its ``l2`` in the next step 2, whose floor is that
    certificate's level. ``rec`` (the incumbent's record) keeps the larger bound; True when
    a certificate was found (the run then goes on even if the bound did not rise; the
    ``patience`` rule of :func:`bilinear_alternation` ends a run that no longer accepts
    steps)."""
    try:
        cert = grasp_epsilon_sos(
            st.contacts, ctx.Q, reference_point=ctx.geometry, l0="bisection",
            bisection_from=rec.eps_sos * (1.0 - rtol), refine_rtol=0.5 * rtol,
            solver=ctx.bmi.solver,
        )
    except SolverError:
        return False
    ctx.stats.add_certificate(cert)
    rec.num_sdp += cert.num_sdp
    if not np.isfinite(cert.eps):
        return False
    rec.eps_sos = max(rec.eps_sos, cert.eps)
    rec.note = (rec.note + "; " if rec.note else "") + "l0 refreshed"
    ctx.l0, st.cert = cert.l0, cert
    st.rho = max(st.rho, 0.5)  # let the next step 2 move again (capped by trust_radius)
    return True
