"""Algorithm 2 of the thesis: binary search on the SOS epsilon bound (Sec. 5.3.5, Fig. 5-18-5-20).

Bisection on ``eps``: for a trial ``eps`` a BMI feasibility problem
(:func:`cwslib.grasp.certificate_bmi.build_certificate_bmi`) searches ``p_i, c_i`` (facets
included, Eq. 5.34-5.36), ``l0`` (``l0 - 1`` SOS), ``l1`` and, in the thesis' ``"joint"``
variant, the edge multipliers ``l2_ij`` (``l2 = s l2_ref + m^T Q m``, the products of their
coefficients with the edge wrenches lifted: one 16 x 16 block per edge with a diagonal ``Q``,
44 x 44 with a full one); converged means the lower end moves up, otherwise the upper end moves
down. The ``"reduced"`` variant holds ``l2_ij`` at the incumbent grasp's certificate
(re-computed by one SDP after every accepted step): the products left in the BMI are those of
the contact kinematics, as in step 2 of Algorithm 1 (:mod:`cwslib.grasp.alternation`). The
lower end starts at the incumbent's certified bound (a certificate is at hand) rather than 0;
the upper end at ``upper_factor`` times the incumbent's exact metric.

Eq. (5.34)-(5.36) do not prescribe the facets, but their admissible regions are disjoint, so
a BMI warm-started at the incumbent keeps every contact on its facet. With
``facet_candidates > 0`` a level whose BMI fails is retried from grasps with one contact moved
to an adjacent facet (:mod:`cwslib.grasp.facet_search`, the explicit facet search; not in the
thesis).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import CONVERGED
from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact
from cwslib.grasp.certificate_bmi import build_certificate_bmi, incumbent_point
from cwslib.grasp.examples import POLYHEDRON_Q_W
from cwslib.grasp.facet_search import adjacent_facets, facet_moves
from cwslib.grasp.records import IterationRecord, OptimizationResult, SDPTimings
from cwslib.grasp.sos_bound import (
    GraspSOSCertificate,
    certificate_solver_options,
    exact_epsilon,
    whitening,
)
from cwslib.grasp.steps import (
    BMISettings,
    certify,
    initial_record,
    read_contacts,
    unchanged_record,
)
from cwslib.polyhedron import ConvexPolyhedron

__all__ = ["binary_search"]


@dataclass(frozen=True)
class _Search:
    """What stays fixed during a run: the object, the metric, the trust region, the settings."""

    geometry: ContactGeometry
    Q: NDArray[np.float64]
    Qh: NDArray[np.float64]
    trust_radius: float | None
    bmi: BMISettings
    multipliers: str
    stats: SDPTimings
    warm_start: bool = False
    facet_candidates: int = 0
    neighbours: list[list[int]] | None = None


@dataclass
class _Level:
    """Outcome of the BMI at one trial level ``mid``."""

    record: IterationRecord
    cert: GraspSOSCertificate | None  # the re-certified grasp when accepted


def _test_level(
    ctx: _Search,
    contacts: list[Contact],
    cert: GraspSOSCertificate,
    best: IterationRecord,
    mid: float,
    step: int,
    seed: int,
) -> _Level:
    """The feasibility BMI at ``eps = mid``; accepted if its grasp re-certifies no worse."""
    geometry, Q = ctx.geometry, ctx.Q
    t_build = time.perf_counter()
    prob, cvs, _ = build_certificate_bmi(
        geometry,
        contacts,
        ctx.Qh,
        cert,
        eps=mid,
        free_l0=True,
        trust_radius=ctx.trust_radius,
        multipliers=ctx.multipliers,
    )
    prob.compile()
    initial = None
    if ctx.warm_start:
        pt = incumbent_point(geometry, contacts, ctx.Qh, multipliers=ctx.multipliers)
        initial = {k: v for k, v in pt.items() if k in prob.variables}
    build_s = time.perf_counter() - t_build
    res = ctx.bmi.solve(prob, seed, initial)
    ctx.stats.add_bmi(res, build_s)
    n_sdp = res.num_sdp
    if res.status != CONVERGED:
        note = f"BMI {res.status}"
        return _Level(unchanged_record(step, best, mid, res.status, n_sdp, note), None)
    new_contacts = read_contacts(geometry, cvs, contacts)
    new_cert = certify(new_contacts, Q, geometry, "one", ctx.bmi.solver)
    ctx.stats.add_certificate(new_cert)
    n_sdp += new_cert.num_sdp
    elo, ehi = exact_epsilon(new_contacts, Q, geometry)
    if new_cert.eps >= best.eps_sos and elo >= best.eps_exact:
        note = ""
        if new_cert.eps < mid:
            note = f"BMI converged at {mid:.6g}, re-certified {new_cert.eps:.6g}"
        rec = IterationRecord(
            step, new_contacts, new_cert.eps, elo, ehi, True, mid, res.status, n_sdp, 0.0, note
        )
        return _Level(rec, new_cert)
    note = f"converged but not better (sos {new_cert.eps:.6g}, exact {elo:.6g})"
    return _Level(unchanged_record(step, best, mid, res.status, n_sdp, note), None)


def _facet_search(
    ctx: _Search, contacts: list[Contact], best: IterationRecord, mid: float, step: int, seed: int
) -> _Level | None:
    """Re-solve the level from grasps with one contact moved to an adjacent facet.

    The ``ctx.facet_candidates`` single-contact moves of best exact metric above the
    incumbent's (:func:`cwslib.grasp.facet_search.facet_moves`) are certified (one SDP each);
    a move certified at ``mid`` or above passes the level as it is, otherwise the level's BMI
    is solved warm-started at the moved grasp. A move certified above the incumbent but below
    ``mid`` is kept when its BMI fails. None when no move improves on the incumbent.
    """
    moves = [m for m in facet_moves(ctx.geometry, contacts, ctx.Q, neighbours=ctx.neighbours)
             if m.eps_exact > best.eps_exact][: ctx.facet_candidates]
    kept: _Level | None = None
    for m in moves:
        cert = certify(m.contacts, ctx.Q, ctx.geometry, "one", ctx.bmi.solver)
        ctx.stats.add_certificate(cert)
        note = f"facet move: contact {m.contact} facet {m.source} -> {m.target}"
        if cert.eps >= best.eps_sos and cert.eps >= mid:
            rec = IterationRecord(step, m.contacts, cert.eps, m.eps_exact, m.eps_exact, True,
                                  mid, "facet_move", cert.num_sdp, 0.0, note)
            return _Level(rec, cert)
        level = _test_level(ctx, m.contacts, cert, best, mid, step, seed)
        level.record.num_sdp += cert.num_sdp
        if level.cert is not None:
            level.record.note = (note + "; " + level.record.note).rstrip("; ")
            return level
        if kept is None and cert.eps >= best.eps_sos:
            rec = IterationRecord(step, m.contacts, cert.eps, m.eps_exact, m.eps_exact, True,
                                  mid, "facet_move", cert.num_sdp, 0.0,
                                  note + f" (certified {cert.eps:.6g} < level, BMI "
                                  f"{level.record.bmi_status})")
            kept = _Level(rec, cert)
    return kept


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
    variant: str = "joint",
    multipliers: str = "scaled_diagonal",
    warm_start: bool = False,
    regrow_upper: bool = False,
    facet_candidates: int = 0,
) -> OptimizationResult:
    """Algorithm 2: bisection on ``eps`` with a BMI feasibility problem per step.

    Parameters
    ----------
    geometry : ContactGeometry
        The diamond polyhedron in the thesis' example
        (:func:`~cwslib.grasp.examples.diamond_polyhedron`).
    initial : sequence of Contact
        A force-closure grasp (its certificate supplies the fixed SOS multipliers).
    Q_w : array_like, optional
        Disturbance metric (:data:`~cwslib.grasp.examples.POLYHEDRON_Q_W` by default).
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
        Settings of :meth:`cwslib.bmi.BMIProblem.solve` (``seed + step`` per step). A
        non-converged BMI lowers the upper end; since that proves nothing, the upper end is
        reset to ``upper_factor`` times the lower end whenever a certified level passes it.
    time_limit_s : float, optional
        Stop starting new steps after this wall time.
    variant : {"joint", "reduced"}
        ``"joint"``: the thesis' Algorithm 2, the multipliers ``l2_ij`` searched together with
        the contacts (``multipliers``); ``"reduced"``: ``l2_ij`` held at the incumbent's
        certificate (only ``l0``, ``l1`` and the contacts searched).
    multipliers : {"scaled", "scaled_diagonal", "full"}
        The family of ``l2_ij`` of the joint search
        (:data:`cwslib.grasp.certificate_bmi.MULTIPLIER_MODES`).
    warm_start : bool
        Start each BMI's Algorithm 4 at the incumbent grasp and certificate
        (:func:`cwslib.grasp.certificate_bmi.incumbent_point`) instead of the plain trace
        heuristic (not in the thesis).
    regrow_upper : bool
        After every accepted level, re-open the upper end to at least ``upper_factor`` times
        the new lower end (a failed BMI proves nothing, and the new grasp changes what is
        reachable): with a small ``upper_factor`` and ``warm_start`` the search becomes a
        certified ascent in steps of at most ``upper_factor`` (not in the thesis).
    facet_candidates : int
        Polyhedra: when the level's BMI fails at the incumbent, try up to this many grasps
        with one contact moved to an adjacent facet (:func:`_facet_search`,
        :mod:`cwslib.grasp.facet_search`; the sequential SDP warm-started at the incumbent
        never leaves the incumbent's facets). 0 (default) turns the facet search off.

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
    if variant not in ("joint", "reduced"):
        raise ValueError(f"variant must be 'joint' or 'reduced', got {variant!r}")
    bmi = BMISettings(bmi_tol, bmi_iterations, bmi_restarts, stall_iterations, solver,
                      certificate_solver_options(solver))
    out = OptimizationResult("binary_search", variant=variant)
    mode = multipliers if variant == "joint" else "fixed"
    if facet_candidates < 0:
        raise ValueError(f"facet_candidates must be >= 0, got {facet_candidates}")
    search_facets = facet_candidates > 0 and isinstance(geometry, ConvexPolyhedron)
    ctx = _Search(geometry, Q, Qh, trust_radius, bmi, mode, out.timings, warm_start,
                  facet_candidates if search_facets else 0,
                  adjacent_facets(geometry) if search_facets else None)
    cert = certify(contacts, Q, geometry, "one", solver)
    out.timings.add_certificate(cert)
    rec = initial_record(contacts, cert, Q, geometry, t_start)
    out.history.append(rec)
    lo = cert.eps
    hi = upper if upper is not None else upper_factor * max(rec.eps_exact, lo)
    for step in range(1, max_steps + 1):
        if hi - lo < rtol * hi:
            break
        if time_limit_s is not None and time.perf_counter() - t_start > time_limit_s:
            break
        t_it = time.perf_counter()
        mid = 0.5 * (lo + hi)
        level = _test_level(ctx, contacts, cert, out.history[-1], mid, step, seed + step)
        out.levels_tried += 1
        out.levels_converged += level.record.bmi_status == CONVERGED
        if level.cert is None and ctx.facet_candidates:
            moved = _facet_search(ctx, contacts, out.history[-1], mid, step, seed + step)
            if moved is not None:
                moved.record.num_sdp += level.record.num_sdp
                out.facet_moves += 1
                level = moved
        if level.cert is not None:
            lo = max(lo, level.cert.eps)  # the re-certified bound (l0 = 1), not mid
            if lo >= hi or regrow_upper:  # a BMI failure above is no proof: search higher
                hi = max(hi if lo < hi else 0.0, upper_factor * lo)
            contacts, cert = level.record.contacts, level.cert
        else:
            hi = mid
        level.record.time_s = time.perf_counter() - t_it
        out.history.append(level.record)
    out.bracket = (lo, hi)
    out.solve_time_s = time.perf_counter() - t_start
    return out
