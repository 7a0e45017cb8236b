"""SOS lower bound of the contact wrench set margin (thesis Sec. 5.1, Eq. 5.17-5.20).

The margin is at least ``eps`` iff every halfspace ``{a^T w + b >= 0}`` containing the CWS
(with ``a^T S a = 1``) also contains the wrench with slack ``eps`` (Eq. 5.18). A sufficient
condition is the existence of multiplier polynomials ``l_i(a, b)`` making

    l0 (a^T w + b - eps) - l1 (a^T S a - 1) - sum l2_ij (a^T v_ij) - l3 b
        - sum l4_j (a^T vbar_j + b)                                   (Eq. 5.19a)

SOS, with ``l0 - 1`` and ``l2, l3, l4`` SOS (Eq. 5.19b-c) and ``l1`` free. For second-order
cones the ray terms become ``l2_i (a^T G c_i) + l3_i ((a^T G c_i)^2 - mu^2 a^T G (I - c c^T)
G^T a)`` (Eq. 5.20a). Multipliers are quadratic in ``(a, b)`` (monomials of degree <= 1 in the
Gram basis); constant multipliers only certify ``eps = 0``.

``l0 * eps`` is bilinear, so the bound is found in two steps. (1) ``l0 = 1``: the condition
is linear in ``eps``, which one SDP maximizes; for linearized cones this is already within
about 1e-8 of the exact margin on most sets (see ``results/cws/tables/margins.csv``).
(2) Optionally (``refine=True``, needed for second-order cones) bisection on ``eps`` with ``l0``
free: every step is a feasibility SDP, all sharing one compiled cvxpy problem through a
``Parameter``; only steps Clarabel solves to ``optimal`` are accepted, so the bound stays
conservative.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.errors import EmptyContactSetError, SolverError
from cwslib.geometry import force_to_wrench
from cwslib.margin import disturbance_metric, margin_from_hrep
from cwslib.sos import Polynomial, SOSProgram, solve_sdp
from cwslib.wrench_set import contact_wrench_set, normalizing_transform, wrench_vertices

__all__ = ["SOSMarginCertificate", "sos_cws_margin_lower_bound"]


@dataclass
class SOSMarginCertificate:
    """Result of :func:`sos_cws_margin_lower_bound`.

    Attributes
    ----------
    eps : float
        Certified lower bound on the CWS margin (world units, like :func:`cws_margin`).
    status : str
        Solver status of the last successful SDP.
    multipliers : dict of str to ndarray
        Gram matrices of the SOS multipliers and of the main polynomial (normalized frame).
    l1 : ndarray
        Coefficients of the free multiplier ``l1``.
    num_sdp : int
        SDPs solved.
    solve_time_s : float
        Total solver wall time.
    """

    eps: float
    status: str
    multipliers: dict[str, NDArray[np.float64]] = field(repr=False)
    l1: NDArray[np.float64] = field(repr=False)
    num_sdp: int = 0
    solve_time_s: float = 0.0


def _build(
    contacts: Sequence[Contact], wrench: NDArray, S: NDArray, free_l0: bool = True
) -> tuple[SOSProgram, cp.Parameter | cp.Variable, Polynomial, float]:
    """Build the SOS program of Eq. (5.19)/(5.20) in the normalized wrench frame."""
    K = normalizing_transform(contacts)
    w = K @ wrench
    Sn = K @ S @ K.T
    sigma = float(np.sqrt(np.trace(Sn) / 6.0))
    Sn = Sn / sigma**2
    bounded = [c for c in contacts if c.is_bounded]
    if any(not c.is_linearized for c in bounded):
        raise NotImplementedError(
            "the SOS certificate supports bounded contacts only with linearized cones (Eq. 5.19)"
        )
    nv = 7 if bounded else 6  # indeterminates (a_1..a_6[, b])
    prog = SOSProgram(nv)

    def lin(a: NDArray, cb: float = 0.0) -> Polynomial:
        return Polynomial.linear(np.concatenate([a, [cb]]) if bounded else a)

    a_dot_w = lin(w, 1.0)  # a^T w + b
    Sfull = np.zeros((nv, nv))
    Sfull[:6, :6] = Sn
    norm_poly = Polynomial.quadratic(Sfull, c0=-1.0)  # a^T S a - 1

    if free_l0:  # eps a Parameter (bisection), l0 - 1 SOS
        eps = cp.Parameter(name="eps")
        l0 = prog.sos_polynomial(2, "l0") + 1.0
        main = l0 * a_dot_w - l0 * eps
    else:  # l0 = 1: the condition is linear in eps, which becomes a variable
        eps = cp.Variable(name="eps")
        main = a_dot_w - Polynomial.constant(nv, 1.0) * eps
    l1 = prog.free_polynomial(2)
    main = main - l1 * norm_poly
    for k, c in enumerate(contacts):
        if c.is_bounded:
            continue
        Gk = K @ force_to_wrench(c.position)
        if c.is_linearized:
            for j, e in enumerate(c.edges):
                ray = Gk @ e
                main = main - prog.sos_polynomial(2, f"l2_{k}_{j}") * lin(ray / np.linalg.norm(ray))
        else:
            Gk = Gk * (1.0 / np.linalg.norm(Gk @ c.normal))
            gc = Gk @ c.normal
            main = main - prog.sos_polynomial(2, f"l2_{k}") * lin(gc)
            P = Gk @ (np.eye(3) - np.outer(c.normal, c.normal)) @ Gk.T
            quad = np.zeros((nv, nv))
            quad[:6, :6] = np.outer(gc, gc) - c.mu**2 * P
            main = main - prog.sos_polynomial(2, f"l3_{k}") * Polynomial.quadratic(quad)
    if bounded:
        b_only = Polynomial.linear(np.eye(nv)[6])
        main = main - prog.sos_polynomial(2, "l3_b") * b_only
        verts = wrench_vertices(contacts) @ K.T
        verts = verts[np.linalg.norm(verts, axis=1) > 1e-12]
        for j, v in enumerate(verts):
            main = main - prog.sos_polynomial(2, f"l4_{j}") * lin(v, 1.0)
    prog.add_sos(main, "main")
    return prog, eps, l1, sigma



def sos_cws_margin_lower_bound(
    contacts: Sequence[Contact],
    wrench: ArrayLike,
    disturbance_point: ArrayLike,
    Q_w: ArrayLike | None = None,
    *,
    solver: str = "CLARABEL",
    refine: bool = False,
    refine_rtol: float = 1e-3,
    max_refine: int = 12,
) -> SOSMarginCertificate:
    """SOS certificate that the CWS margin is at least ``eps``, Eq. (5.19) / (5.20).

    Parameters
    ----------
    contacts : sequence of Contact
        Linearized cones (Eq. 5.19, bounded polytopes allowed) or second-order cones
        (Eq. 5.20, unbounded only).
    wrench, disturbance_point, Q_w
        As in :func:`cwslib.cws_margin`.
    solver : str
        cvxpy solver name (``"CLARABEL"`` by default, ``"SCS"`` as second opinion).
    refine : bool
        After the ``l0 = 1`` SDP, bisect on ``eps`` with ``l0`` free (Eq. 5.19b) to tighten
        the bound; each step is one more SDP. Needed for second-order cones, where ``l0 = 1``
        is loose.
    refine_rtol, max_refine
        Relative tolerance and step limit of that bisection.

    Returns
    -------
    SOSMarginCertificate
        ``.eps`` is the certified bound (negative when the wrench is outside the CWS). It
        holds up to the SDP solver's tolerance (Clarabel: about 1e-8 relative).

    Raises
    ------
    SolverError
        When the SDP is not solved to optimality.
    """
    contacts = list(contacts)
    if not contacts:
        raise EmptyContactSetError("the contact set is empty")
    w = np.asarray(wrench, dtype=float).reshape(6)
    S = disturbance_metric(disturbance_point, Q_w)

    prog, eps_var, l1, sigma = _build(contacts, w, S, free_l0=False)
    problem = cp.Problem(cp.Maximize(eps_var), prog.constraints)
    status, t_solve = solve_sdp(problem, solver)
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverError("sos_cws_margin_lower_bound", status, "maximizing eps with l0 = 1")
    eps = float(eps_var.value)
    grams = {k: np.asarray(v.value) for k, v in prog.grams.items()}
    l1_coeffs = np.asarray(l1.coeffs.value).reshape(-1)
    n_sdp = 1

    if refine:
        # Search bracket: [l0 = 1 bound, an upper bound on the true margin]. The upper end
        # (circumscribed 8-edge linearization) only steers the bisection; every accepted eps
        # has its own SDP certificate.
        outer = [c if c.is_linearized else c.linearized(8, circumscribed=True) for c in contacts]
        hi = float(margin_from_hrep(contact_wrench_set(outer), w, S)) * sigma
        prog2, eps_par, l1b, _ = _build(contacts, w, S, free_l0=True)
        feas = cp.Problem(cp.Minimize(0), prog2.constraints)
        lo = eps
        while hi - lo > refine_rtol * max(abs(hi), 1e-9) and n_sdp <= max_refine:
            eps_par.value = 0.5 * (lo + hi)
            st, dt = solve_sdp(feas, solver)
            t_solve += dt
            n_sdp += 1
            if st == cp.OPTIMAL:
                lo, status = float(eps_par.value), st
                grams = {k: np.asarray(v.value) for k, v in prog2.grams.items()}
                l1_coeffs = np.asarray(l1b.coeffs.value).reshape(-1)
            else:
                hi = float(eps_par.value)
        eps = lo
    return SOSMarginCertificate(
        eps=eps / sigma,
        status=status,
        multipliers=grams,
        l1=l1_coeffs,
        num_sdp=n_sdp,
        solve_time_s=t_solve,
    )
