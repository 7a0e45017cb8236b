"""SOS lower bound of the grasp epsilon metric (thesis Sec. 5.3.4, Eq. 5.39-5.42).

Convention (the one of :func:`cwslib.grasp.quality.epsilon_metric`, i.e. of the thesis code's
``computeQ1LinFC``):

* linearized cones: the grasp wrench set is the convex hull of *all* edge wrenches
  ``v_ij = [e_ij; (p_i - r) x e_ij]`` with **unit-length** edges ``e_ij`` (Eq. 5.37, total
  contact force at most one), compared with ``epsilon_metric(..., edge_normalization=
  "unit_length")``;
* second-order cones: the set of Eq. (5.38), contact forces with unit normal component
  ``c_i^T f_i = 1`` and ``|f_i|^2 <= 1 + mu^2`` (a disc per contact), compared with
  :func:`cwslib.grasp.quality.soc_epsilon_bracket` (which uses the same discs);
* torques about the reference point ``r`` (the object's centre; the world origin by default),
  disturbance ellipsoid ``{w : w^T Q_w w <= eps^2}``.

The metric is at least ``eps`` iff every halfspace ``a^T w + b >= 0`` containing the wrench
set, with ``a^T Q_w^-1 a = 1``, has ``b >= eps`` (Eq. 5.39 / 5.40). Everything is written in
the *whitened* wrench frame ``w~ = Q_w^(1/2) w``, ``a~ = Q_w^(-1/2) a`` (so the normalization
is ``|a~|^2 = 1`` and the ellipsoid is a ball; ``eps`` is unchanged), which keeps the SDPs
well scaled for ``Q_w = diag(10, 10, 10, 1000, 1000, 1000)`` and centimetre-size objects. The
sufficient SOS conditions, in the indeterminates ``x = (a~, b)`` (7 of them), are

    l0 (b - eps) - l1 (|a~|^2 - 1) - sum_ij l2_ij (v~_ij^T a~ + b)      SOS   (Eq. 5.41a)
    l0 - 1 SOS,  l2_ij SOS                                                    (Eq. 5.41b-c)

for linearized cones and, with ``g_i = Q_w^(1/2) G(p_i - r) c_i`` and
``H_i = Q_w^(1/2) G(p_i - r)``,

    l0 (b - eps) - l1 (|a~|^2 - 1) - sum_i l2_i (a~^T g_i + b)
        - sum_i l3_i ((a~^T g_i + b)^2 - mu^2 a~^T H_i (I - c_i c_i^T) H_i^T a~)   SOS   (5.42a)
    l0 - 1 SOS,  l2_i, l3_i SOS                                                      (5.42b-c)

for second-order cones. The multipliers are quadratic (Gram basis ``[1; a~; b]``, 8 x 8 PSD
matrices), ``l1`` is a free quadratic; constant multipliers can only certify ``eps <= 0``.

``l0 eps`` is bilinear. :func:`grasp_epsilon_sos` therefore offers (``l0=``):

* ``"auto"`` (default): ``"one"`` for linearized, ``"bisection"`` for second-order cones;
* ``"one"``: ``l0 = 1``; Eq. (5.41a) is then linear in ``eps`` and one SDP maximizes it (on
  random sphere grasps this matched the exact metric to ~1e-7; on the symmetric grasp of 3
  contacts at 120 deg on the equator it is 2.6 % low);
* ``"bisection"``: bisection on ``eps`` from 0 with ``l0`` free (``l0 - 1`` SOS), one
  feasibility SDP per step (second-order cones, where ``l0 = 1`` makes Clarabel fail);
* ``"feasibility"``: the thesis code's start of Algorithm 1: a feasibility SDP at ``eps = 0``
  with ``l0 - l0_floor`` SOS fixes ``l0``, then one SDP maximizes ``eps`` with that ``l0``;
* a numeric :class:`~cwslib.sos.Polynomial`: ``l0`` given (step 1 of Algorithm 1);

and ``refine=True`` then bisects on ``eps`` with ``l0`` free (a feasibility SDP per step,
one compiled cvxpy problem with ``eps`` a Parameter; only steps solved to ``optimal`` are
accepted). Every returned ``eps`` has its own SDP certificate.

The polynomial pieces are built by :func:`linear_cone_terms`, :func:`soc_terms` and
:func:`add_certificate`, which also accept coefficient *expressions* (affine in decision
variables), so :mod:`cwslib.grasp.certificate_bmi` reuses them with the contact points and cone
axes as BMI variables.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import sqrtm

from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact
from cwslib.errors import EmptyContactSetError, SolverError
from cwslib.geometry import force_to_wrench
from cwslib.grasp.quality import (
    epsilon_metric,
    grasp_wrenches,
    reference_point_of,
    soc_epsilon_bracket,
)
from cwslib.margin import disturbance_metric
from cwslib.solvers import solve_accepting_inaccurate, solver_options
from cwslib.sos import Polynomial, SOSProgram, monomial_basis

__all__ = [
    "NVARS",
    "GraspSOSCertificate",
    "whitening",
    "linear_form",
    "quadratic_form",
    "linear_cone_terms",
    "soc_terms",
    "add_certificate",
    "grasp_epsilon_sos",
    "exact_epsilon",
    "certificate_solver_options",
]

NVARS = 7
"""Indeterminates of the certificate: the whitened halfspace normal ``a~`` (6) and ``b``."""

L0Mode = Literal["auto", "one", "feasibility", "bisection"]


def whitening(Q_w: ArrayLike | None) -> NDArray[np.float64]:
    """``Q_w^(1/2)`` (symmetric square root), the map ``w -> w~`` to the whitened frame.

    Raises ``ValueError`` when ``Q_w`` is not symmetric positive definite.
    """
    Q = np.eye(6) if Q_w is None else np.asarray(Q_w, dtype=float)
    disturbance_metric(np.zeros(3), Q)  # validates Q_w
    if np.allclose(Q, np.diag(np.diag(Q))):
        return np.diag(np.sqrt(np.diag(Q)))
    S = np.real(sqrtm(Q))
    return 0.5 * (S + S.T)


def linear_form(coeff_a: Any, coeff_b: Any = 1.0) -> Polynomial:
    """``coeff_a^T a~ + coeff_b`` * ``b`` as a polynomial in ``(a~, b)``.

    ``coeff_a`` (6,) and ``coeff_b`` may be numbers or cvxpy expressions (affine in decision
    variables); the result is then a decision polynomial.
    """
    mons = monomial_basis(NVARS, 1)  # 1, a_1..a_6, b
    if isinstance(coeff_a, cp.Expression) or isinstance(coeff_b, cp.Expression):
        ca = coeff_a if isinstance(coeff_a, cp.Expression) else cp.Constant(np.asarray(coeff_a))
        cb = coeff_b if isinstance(coeff_b, cp.Expression) else cp.Constant(float(coeff_b))
        coeffs = cp.hstack(
            [
                cp.Constant(np.zeros(1)),
                cp.reshape(ca, (6,), order="F"),
                cp.reshape(cb, (1,), order="F"),
            ]
        )
        return Polynomial(NVARS, mons, coeffs)
    return Polynomial(NVARS, mons, np.r_[0.0, np.asarray(coeff_a, float).reshape(6), coeff_b])


def quadratic_form(M: Any) -> Polynomial:
    """``x^T M x`` in ``x = (a~, b)`` (``M`` symmetric, 7 x 7 or 6 x 6 for ``a~`` only).

    ``M`` may be numeric or a cvxpy expression (affine in decision variables).
    """
    n = M.shape[0]
    if M.shape != (n, n) or n not in (6, NVARS):
        raise ValueError(f"M must be 6 x 6 or 7 x 7, got {M.shape}")
    mons = monomial_basis(NVARS, 2, 2)
    index = {m: k for k, m in enumerate(mons)}
    rows, cols = [], []
    for i in range(n):
        for j in range(n):
            e = [0] * NVARS
            e[i] += 1
            e[j] += 1
            rows.append(index[tuple(e)])
            cols.append(i + n * j)  # column-major vec
    S = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(mons), n * n))
    if isinstance(M, cp.Expression):
        return Polynomial(NVARS, mons, S @ cp.vec(M, order="F"))
    return Polynomial(NVARS, mons, S @ np.asarray(M, float).reshape(-1, order="F"))


def _square_linear(g: Any) -> Polynomial:
    """``(a~^T g + b)^2`` for numeric ``g`` (6,)."""
    q = np.zeros((NVARS, NVARS))
    gb = np.r_[np.asarray(g, float).reshape(6), 1.0]
    q[:, :] = np.outer(gb, gb)
    return Polynomial.quadratic(q)


def linear_cone_terms(wrenches_whitened: ArrayLike) -> list[Polynomial]:
    """The constraint polynomials ``v~_ij^T a~ + b`` (>= 0) of Eq. (5.39), numeric.

    Parameters
    ----------
    wrenches_whitened : array_like, shape (M, 6)
        Whitened edge wrenches ``Q_w^(1/2) v_ij``.
    """
    V = np.atleast_2d(np.asarray(wrenches_whitened, dtype=float))
    return [linear_form(v) for v in V]


def soc_terms(
    contact: Contact, reference_point: NDArray, Qh: NDArray
) -> tuple[Polynomial, Polynomial]:
    """``(a~^T g + b, (a~^T g + b)^2 - mu^2 a~^T H (I - c c^T) H^T a~)`` of Eq. (5.40).

    ``H = Q_w^(1/2) G(p - r)``, ``g = H c`` with ``c`` the contact's (inward) normal.
    """
    H = Qh @ force_to_wrench(contact.position - reference_point)
    c = contact.normal
    g = H @ c
    P = H @ (np.eye(3) - np.outer(c, c)) @ H.T
    return linear_form(g), _square_linear(g) - (contact.mu**2) * quadratic_form(P)


def _norm_poly() -> Polynomial:
    """``|a~|^2 - 1``."""
    q = np.zeros((NVARS, NVARS))
    q[:6, :6] = np.eye(6)
    return Polynomial.quadratic(q, c0=-1.0)


def _b_poly() -> Polynomial:
    e = np.zeros(NVARS)
    e[6] = 1.0
    return Polynomial.linear(e)


def add_certificate(
    prog: SOSProgram,
    eps: Any,
    l0: Polynomial | None,
    linear_terms: Sequence[Polynomial],
    quadratic_terms: Sequence[Polynomial] = (),
    *,
    l2: Sequence[Polynomial] | None = None,
    l3: Sequence[Polynomial] | None = None,
    l0_floor: float = 1.0,
    name: str = "",
    products: Sequence[Polynomial] = (),
) -> dict[str, Any]:
    """Add Eq. (5.41a-c) / (5.42a-c) to ``prog`` and return the multipliers.

    Parameters
    ----------
    prog : SOSProgram
        In :data:`NVARS` indeterminates.
    eps : float, cvxpy Variable or Parameter
        The certified level. With ``l0`` a *decision* polynomial ``eps`` must be a number or a
        Parameter (``l0 eps`` would be bilinear).
    l0 : Polynomial or None
        A numeric (fixed) ``l0``; ``None`` creates ``l0 = l0_floor + SOS`` (Eq. 5.41b).
    linear_terms : sequence of Polynomial
        ``v~^T a~ + b`` (linearized) or ``a~^T g_i + b`` (second-order) constraint polynomials;
        their coefficients may be affine decision expressions when ``l2`` is given numerically.
    quadratic_terms : sequence of Polynomial
        The second-order terms of Eq. (5.42a), one per second-order contact.
    l2, l3 : sequences of numeric Polynomial, optional
        Fixed multipliers (step 2 of Algorithm 1); new SOS multipliers when omitted.
    l0_floor : float
        ``l0 - l0_floor`` must be SOS when ``l0`` is created here.
    name : str
        Prefix of the Gram matrices' names.
    products : sequence of Polynomial
        Products ``l2_ij (v~_ij^T a~ + b)`` formed elsewhere (the joint search of Algorithm 2,
        :mod:`cwslib.grasp.certificate_bmi`, where multipliers and wrenches are both decision
        variables), subtracted from (5.41a) like the terms of ``linear_terms``.

    Returns
    -------
    dict
        ``"l0"``, ``"l1"`` (Polynomials), ``"l2"``, ``"l3"`` (lists), ``"main"`` (Gram).
    """
    bpoly = _b_poly()
    if l0 is None:
        l0p = prog.sos_polynomial(2, f"{name}l0") + l0_floor
        if isinstance(eps, cp.Variable):
            raise ValueError("eps must be a number or Parameter when l0 is a decision polynomial")
        main = l0p * bpoly - l0p * eps
    else:
        l0p = l0
        main = l0 * bpoly - l0 * eps if isinstance(eps, cp.Expression) else l0 * (bpoly - eps)
    l1 = prog.free_polynomial(2)
    main = main - l1 * _norm_poly()
    l2_out, l3_out = [], []
    for k, g in enumerate(linear_terms):
        m = l2[k] if l2 is not None else prog.sos_polynomial(2, f"{name}l2_{k}")
        l2_out.append(m)
        main = main - m * g
    for prod in products:
        main = main - prod
    for k, q in enumerate(quadratic_terms):
        m = l3[k] if l3 is not None else prog.sos_polynomial(2, f"{name}l3_{k}")
        l3_out.append(m)
        main = main - m * q
    # b^4 enters (5.41a) / (5.42a) only through -l3_i (a~^T g_i + b)^2, with coefficient
    # -sum_i l3_i[b, b] <= 0: any SOS decomposition has a zero b^2 row, so b^2 is left out of
    # the Gram basis (exact; 35 instead of 36 monomials, and a strictly feasible SDP).
    b2 = tuple(2 if k == NVARS - 1 else 0 for k in range(NVARS))
    gram = prog.add_sos(main, f"{name}main", exclude=(b2,))
    return {"l0": l0p, "l1": l1, "l2": l2_out, "l3": l3_out, "main": gram}


@dataclass
class GraspSOSCertificate:
    """Result of :func:`grasp_epsilon_sos`.

    Attributes
    ----------
    eps : float
        Certified lower bound of the epsilon metric (Eq. 5.41 / 5.42); ``-inf`` if no SDP
        certified anything.
    status : str
        Solver status of the SDP that produced ``eps``.
    l0, l1 : Polynomial
        Numeric multipliers of that certificate (whitened frame).
    l2, l3 : list of Polynomial
        Numeric SOS multipliers, one per constraint polynomial.
    num_sdp : int
    solve_time_s : float
        Solver wall time (canonicalization included).
    model : str
        ``"linearized"`` (Eq. 5.41) or ``"second_order"`` (Eq. 5.42).
    build_time_s : float
        The rest of the call's wall time: building the SOS programs in Python (and the exact
        bracket that caps a bisection).
    canonicalize_time_s : float
        ``solve_time_s`` minus the solver's own time: cvxpy canonicalization and unpacking.
    solver_time_s : float
        The solver's own time (Clarabel's ``solve_time``) over the ``num_sdp`` SDPs.
    """

    eps: float
    status: str
    l0: Polynomial = field(repr=False)
    l1: Polynomial = field(repr=False)
    l2: list[Polynomial] = field(repr=False, default_factory=list)
    l3: list[Polynomial] = field(repr=False, default_factory=list)
    num_sdp: int = 0
    solve_time_s: float = 0.0
    model: str = "linearized"
    build_time_s: float = 0.0
    canonicalize_time_s: float = 0.0
    solver_time_s: float = 0.0


def _numeric(polys: Sequence[Polynomial]) -> list[Polynomial]:
    return [p.value() for p in polys]


def _solved_certificate(
    eps: float,
    status: str,
    l0: Polynomial,
    multipliers: dict[str, Any],
    num_sdp: int,
    solve_time_s: float,
    model: str,
) -> GraspSOSCertificate:
    """The certificate with the solved values of the multipliers of :func:`add_certificate`."""
    return GraspSOSCertificate(
        eps=eps,
        status=status,
        l0=l0,
        l1=multipliers["l1"].value(),
        l2=_numeric(multipliers["l2"]),
        l3=_numeric(multipliers["l3"]),
        num_sdp=num_sdp,
        solve_time_s=solve_time_s,
        model=model,
    )


def _terms(
    contacts: Sequence[Contact], r: NDArray, Qh: NDArray
) -> tuple[list[Polynomial], list[Polynomial], str]:
    lin = [c for c in contacts if c.is_linearized]
    soc = [c for c in contacts if not c.is_linearized]
    if lin and soc:
        raise ValueError("mix of linearized and second-order contacts is not supported")
    if lin:
        V = grasp_wrenches(lin, r, "unit_length") @ Qh.T
        return linear_cone_terms(V), [], "linearized"
    L, Qd = [], []
    for c in soc:
        a, q = soc_terms(c, r, Qh)
        L.append(a)
        Qd.append(q)
    return L, Qd, "second_order"


def exact_epsilon(
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    reference_point: ArrayLike | ContactGeometry | None = None,
) -> tuple[float, float]:
    """The exact metric the SOS bound is compared with, as ``(lower, upper)``.

    Linearized cones: ``epsilon_metric`` with unit-length edges (``lower == upper``);
    second-order cones: :func:`soc_epsilon_bracket` (Eq. 5.38, unit normal component).
    """
    contacts = list(contacts)
    if all(c.is_linearized for c in contacts):
        e = epsilon_metric(contacts, Q_w, reference_point=reference_point).epsilon
        return e, e
    br = soc_epsilon_bracket(contacts, Q_w, reference_point=reference_point)
    return br.lower, br.upper


_SOLVER_CLOCK = [0.0]  # the solver's own time of the SDPs of the running grasp_epsilon_sos


def certificate_solver_options(solver: str) -> dict[str, Any]:
    """Solver options of the certificate SDPs and BMIs (Eq. 5.41 / 5.42).

    Their largest block is the 35 x 35 Gram matrix of (5.41a), a dense 630 x 630 block of
    the KKT matrix: Clarabel's ``faer`` factorization solves it about twice as fast as
    ``qdldl`` (0.82 s against 1.80 s on the sphere's start certificate, the same 19
    iterations; ``benchmarks/grasp.py``), the reverse of the sparse force-closure SDPs for
    which :data:`cwslib.solvers.CLARABEL_OPTIONS` picks ``qdldl``. Single-threaded
    (``max_threads=1``): faster still on these sizes (6 iterations of the sphere alternation,
    30 SDPs: 16.0 s against 23.7 s multi-threaded on 2 cores, eps within 3e-6) and the same
    arithmetic however many cores the machine has, so parallel cases do not compete for them.
    """
    if solver.upper() == "CLARABEL":
        return solver_options(solver, direct_solve_method="faer", max_threads=1)
    return solver_options(solver)


def _solve_timed(prob: cp.Problem, solver: str) -> tuple[str, float]:
    """Solve ``prob`` (status, wall time) with :func:`certificate_solver_options`, adding the
    solver's own time to ``_SOLVER_CLOCK``; failures are reported through the status."""
    out = solve_accepting_inaccurate(prob, solver, certificate_solver_options(solver))
    if not np.isnan(out.solver_time_s):
        _SOLVER_CLOCK[0] += out.solver_time_s
    return out.status, out.wall_time_s


def grasp_epsilon_sos(
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    **kwargs: Any,
) -> GraspSOSCertificate:
    """SOS lower bound of the grasp epsilon metric, Eq. (5.41) or (5.42).

    Keyword arguments as :func:`_epsilon_sos` (``reference_point``, ``l0``, ``l0_floor``,
    ``refine``, ``refine_rtol``, ``max_refine``, ``solver``, ``bisection_from``); the returned
    certificate also splits its time into build / canonicalize / solver
    (:class:`GraspSOSCertificate`).
    """
    t0 = time.perf_counter()
    _SOLVER_CLOCK[0] = 0.0
    cert = _epsilon_sos(contacts, Q_w, **kwargs)
    cert.solver_time_s = _SOLVER_CLOCK[0]
    cert.canonicalize_time_s = max(cert.solve_time_s - cert.solver_time_s, 0.0)
    cert.build_time_s = max(time.perf_counter() - t0 - cert.solve_time_s, 0.0)
    return cert


def _epsilon_sos(
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None = None,
    *,
    reference_point: ArrayLike | ContactGeometry | None = None,
    l0: L0Mode | Polynomial = "auto",
    l0_floor: float = 1e-4,
    refine: bool = False,
    refine_rtol: float = 2e-3,
    max_refine: int = 12,
    solver: str = "CLARABEL",
    bisection_from: float = 0.0,
) -> GraspSOSCertificate:
    """SOS lower bound of the grasp epsilon metric, Eq. (5.41) or (5.42).

    Parameters
    ----------
    contacts : sequence of Contact
        All linearized (Eq. 5.41, unit-length edges) or all second-order (Eq. 5.42).
    Q_w : array_like, shape (6, 6), optional
        Disturbance metric (identity by default).
    reference_point : array_like or ContactGeometry, optional
        Torque reference point (world origin by default).
    l0 : {"auto", "one", "feasibility", "bisection"} or Polynomial
        How ``l0`` is fixed for the ``eps``-maximizing SDP (see the module docstring);
        ``"bisection"`` skips that SDP and bisects from ``eps = 0`` with ``l0`` free;
        ``"auto"`` is ``"one"`` for linearized and ``"bisection"`` for second-order cones
        (where ``l0 = 1`` is loose and numerically fragile for Clarabel).
    l0_floor : float
        ``l0 - l0_floor`` SOS in the ``"feasibility"`` solve (the thesis code used 1e-4).
    refine : bool
        Then bisect on ``eps`` with ``l0`` free (``l0 - 1`` SOS); one SDP per step.
    refine_rtol, max_refine : float, int
        Relative tolerance and step limit of that bisection.
    solver : str
        cvxpy SDP solver.
    bisection_from : float
        Lowest level of ``l0="bisection"`` (tested first; ``-inf`` bound when it fails).

    Returns
    -------
    GraspSOSCertificate

    Raises
    ------
    SolverError
        When the ``eps``-maximizing SDP is not solved.
    """
    contacts = list(contacts)
    if not contacts:
        raise EmptyContactSetError("the contact set is empty")
    r = reference_point_of(reference_point)
    Qh = whitening(Q_w)
    lin, quad, model = _terms(contacts, r, Qh)
    n_sdp, t_total = 0, 0.0

    if isinstance(l0, str) and l0 == "auto":
        l0 = "one" if model == "linearized" else "bisection"
    if isinstance(l0, str) and l0 == "bisection":
        return _bisection(
            contacts, Q_w, r, lin, quad, model, float(bisection_from), None, refine_rtol,
            max_refine, solver,
        )
    if isinstance(l0, str):
        if l0 == "one":
            l0_fixed = Polynomial.constant(NVARS, 1.0)
        elif l0 == "feasibility":
            prog0 = SOSProgram(NVARS)
            m0 = add_certificate(prog0, 0.0, None, lin, quad, l0_floor=l0_floor)
            prob0 = cp.Problem(cp.Minimize(0), prog0.constraints)
            st, dt = _solve_timed(prob0, solver)
            n_sdp, t_total = 1, dt
            if st not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
                raise SolverError("grasp_epsilon_sos", st, "feasibility solve for l0 at eps = 0")
            l0_fixed = m0["l0"].value()
        else:
            raise ValueError(f"unknown l0 mode {l0!r}")
    else:
        l0_fixed = l0

    prog = SOSProgram(NVARS)
    eps = cp.Variable(name="eps")
    m = add_certificate(prog, eps, l0_fixed, lin, quad)
    prob = cp.Problem(cp.Maximize(eps), [*prog.constraints, eps <= 1e3])
    st, dt = _solve_timed(prob, solver)
    n_sdp += 1
    t_total += dt
    if st not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverError("grasp_epsilon_sos", st, "maximizing eps with l0 fixed")
    cert = _solved_certificate(float(eps.value), st, l0_fixed, m, n_sdp, t_total, model)
    if not refine:
        return cert

    return _bisection(
        contacts, Q_w, r, lin, quad, model, cert.eps, cert, refine_rtol, max_refine, solver
    )


def _bisection(
    contacts: Sequence[Contact],
    Q_w: ArrayLike | None,
    r: NDArray,
    lin: Sequence[Polynomial],
    quad: Sequence[Polynomial],
    model: str,
    lo: float,
    cert: GraspSOSCertificate | None,
    rtol: float,
    max_steps: int,
    solver: str,
) -> GraspSOSCertificate:
    """Bisection on ``eps`` with ``l0`` free (``l0 - 1`` SOS), from ``lo`` (certified by
    ``cert``, or tested first when ``cert`` is None) to the exact metric's upper end."""
    prog2 = SOSProgram(NVARS)
    eps_par = cp.Parameter(name="eps")
    m2 = add_certificate(prog2, eps_par, None, lin, quad, l0_floor=1.0)
    feas = cp.Problem(cp.Minimize(0), prog2.constraints)
    n_sdp, t_total = (0, 0.0) if cert is None else (cert.num_sdp, cert.solve_time_s)

    def take(level: float, st: str) -> GraspSOSCertificate:
        return _solved_certificate(level, st, m2["l0"].value(), m2, n_sdp, t_total, model)

    if cert is None:
        eps_par.value = lo
        st, dt = _solve_timed(feas, solver)
        n_sdp, t_total = 1, dt
        if st != cp.OPTIMAL:
            return GraspSOSCertificate(
                -np.inf,
                st,
                Polynomial.constant(NVARS, 1.0),
                Polynomial.constant(NVARS, 0.0),
                num_sdp=n_sdp,
                solve_time_s=t_total,
                model=model,
            )
        cert = take(lo, st)
    _, hi = exact_epsilon(contacts, Q_w, r)
    hi = max(hi, lo) * (1.0 + 1e-6) + 1e-12
    steps = 0
    while hi - lo > rtol * max(abs(hi), 1e-9) and steps < max_steps:
        eps_par.value = 0.5 * (lo + hi)
        st, dt = _solve_timed(feas, solver)
        n_sdp += 1
        t_total += dt
        steps += 1
        if st == cp.OPTIMAL:
            lo = float(eps_par.value)
            cert = take(lo, st)
        else:
            hi = float(eps_par.value)
    cert.num_sdp, cert.solve_time_s = n_sdp, t_total
    return cert
