"""One SOS program of Algorithm 3 (Eq. 6.31-6.34) with any of its blocks fixed or searched.

The blocks are the Lyapunov function ``V``, the controller ``u = K y + b``, the level ``rho``,
the S-procedure multipliers and the outer ellipsoid ``G_O``. Each condition ``c`` of
:data:`~cwslib.lyapunov.conditions.CONDITIONS` becomes

    -dV_c - L_c (V - rho) - sum_h sigma_{c,h} h - sum_e tau_{c,e} e - delta |z - z*|^2  SOS,

the containment (Eq. 6.12) ``1 - x^T G_O x - sigma_0 (rho - V)`` SOS, and, when ``V`` is
searched, ``V - eps |z|^2 + c`` SOS (Eq. 6.11 read as radial unboundedness, ``c`` free).
Region-sealing switches: ``sublevel`` (the ROA form, each condition also carries
``- U_c (kappa rho - V)``: it must hold on ``{rho <= V <= kappa rho}`` only), ``ball_level``
with ``ball_domains`` (``{V <= kappa rho}`` on the physical states inside the region ball) and
``inner_radius`` (a ball around ``z*`` inside ``{V <= kappa rho}``). Every
product has one numeric factor, so each step of the alternation is an SDP (cvxpy + Clarabel,
SCS as a second opinion), built on :class:`cwslib.sos.SOSProgram`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from cwslib.lyapunov.conditions import (
    CONDITIONS,
    control_polynomials,
    decrease,
    domain,
    physical_constraints,
    quadratic_polynomial,
)
from cwslib.lyapunov.model import PusherBlock
from cwslib.lyapunov.region import REGION_SHAPES, Region, make_region
from cwslib.settings import Check, nonnegative, one_of, positive, require
from cwslib.solvers import solve_accepting_inaccurate, solver_options
from cwslib.sos import Polynomial, SOSProgram, monomial_basis, solve_sdp

__all__ = ["Options", "Certificate", "StepResult", "solve_step", "STEPS", "SEARCHED",
           "IMPACTS", "SOLVERS", "OBJECTIVES", "SCS_OPTIONS", "region_of"]

#: What the steps that search ``G_O`` maximize: ``trace G_O`` (Eq. 6.31) or ``log det G_O``.
OBJECTIVES = ("trace", "logdet")

#: The impact conditions: the infinitesimal form as written (Eq. 6.29-6.30) or the jump.
IMPACTS = ("infinitesimal", "jump")
#: The SDP solvers of the variants (SCS: a second opinion).
SOLVERS = ("CLARABEL", "SCS")
#: SCS as a second opinion decides what Clarabel's solver errors leave open (issue 25:
#: tight tolerances, a large iteration budget); Clarabel keeps the workspace's defaults.
SCS_OPTIONS = {"eps_abs": 1.0e-7, "eps_rel": 1.0e-7, "max_iters": 100_000}

#: What each step searches (the rest is fixed at the current certificate).
SEARCHED: dict[str, set[str]] = {
    "multipliers": {"mults", "G"},          # Algorithm 3, line 1
    "feasibility": {"mults"},               # the rho bisection (no G_O)
    "step1": {"ctrl", "G", "rho"},
    "step2": {"V", "G", "rho"},
    "step3": {"ctrl", "mults"},
    "v_search": {"V", "mults"},             # a variant: V with L = 0 (decrease everywhere)
    "v_init": {"V", "G", "rho", "dmults"},  # a variant: V with L, sigma_0 fixed constants
    "v_feasible": {"V", "dmults"},          # issue 25: is there any V at this rho (no G_O)?
}
STEPS = ("step1", "step2", "step3")


@dataclass(frozen=True)
class Options:
    """Switches of the formulation (the variants of the diagnostic table), with their range
    checks (:func:`cwslib.settings.require`).

    Attributes
    ----------
    degree : int
        Degree of ``V`` (2 or 4).
    domains, products : bool
        S-procedure multipliers for the mode domains; their pairwise products too.
    strict : float
        ``delta`` of a strict decrease ``-delta |z - z*|^2`` (>= 0).
    impact : str
        ``"infinitesimal"`` (Eq. 6.29-6.30 as written) or ``"jump"`` (``V(x+) <= V(x-)``).
    region : float or None
        Bound ``|z - z*| <= region`` on every condition.
    epsilon : float
        ``V >= eps |z|^2 - c`` when ``V`` is searched (Eq. 6.11 read as radial unboundedness).
    conditions : tuple of str
        A non-empty subset of :data:`~cwslib.lyapunov.conditions.CONDITIONS` (diagnostics).
    solver : str
        Of every SDP (``CLARABEL``; ``SCS`` as a second opinion).
    free_domain_multipliers : bool
        Search the domain multipliers in steps 1 and 2.
    level_multiplier : float
        ``L_c`` of the ``v_init`` SDP (``sigma_0 = 1``).
    impact_level : bool
        The ``V >= rho`` multiplier on the impact conditions.
    ball_level : float or None
        ``kappa``: ``{V <= kappa rho}`` inside the region ball (needs a region, > 1).
    gain_trust : float or None
        ``|K - K_cur| <= t (|K_cur| + 1)`` per step, the same for ``b``.
    sublevel : float or None
        ``kappa``: the region is ``{V <= kappa rho}`` (the ROA form, > 1).
    inner_radius : float or None
        The scaled ball ``|z - z*| <= r`` inside ``{V <= kappa rho}`` (needs a kappa).
    upper_multiplier : float
        The ``kappa rho - V`` multiplier fixed in ``v_init``.
    sos_degree : int
        Least degree of each condition's SOS polynomial.
    init_region : float or None
        Sublevel formulations: ``v_init`` on this ball instead (needs a sublevel).
    ball_domains : bool
        The ``ball_level`` condition on physical states only (guards, sensors >= 0).
    ball_multiplier : float or None
        ``sigma_b`` fixed in ``v_init`` (None: ``level_multiplier``).
    region_shape : str
        ``"ball"`` (``|z - z*| <= region``) or ``"impact_invariant"`` (positions, the
        sensor coordinates ``w`` and the kinetic energy, :mod:`cwslib.lyapunov.region`).
    w_scale : float or None
        ``D_w`` of the impact-invariant region (N; None: the ``zeta`` scale).
    objective : str
        ``"trace"`` (Eq. 6.31) or ``"logdet"`` of ``G_O``.
    gap_tol : float or None
        Clarabel's relative and absolute duality-gap tolerance (None: its default 1e-8),
        with the feasibility tolerance relaxed to 1e-7 (default 1e-8) alongside.
        A degenerate SDP (no strictly feasible point) reaches primal and dual residuals of
        1e-8 while its gap stalls near 1e-4; only the objective's optimality depends on the
        gap, and every certificate is checked independently of its SDP anyway.
    G_bound : float or None
        ``D G_O D <= G_bound I`` (scaled units): bounds ``G_O`` when ``{V <= rho}`` may
        flatten (then ``trace G_O`` is unbounded and the solvers stall).
    seal_free : bool
        The seal ``{V <= kappa rho} (n physical) inside the region`` in the linear form
        ``V - kappa rho + t r - sum s_k h_k`` SOS with ``t, s_k >= 0`` searched in every step
        (``t = 1 / sigma_b``: the fixed ``sigma_b`` of ``ball_multiplier`` is one choice of
        it), so the seal is linear in ``V`` and ``rho`` and never fixes a multiplier.
    """

    degree: int = 2
    domains: bool = True
    products: bool = False
    strict: float = 0.0
    impact: str = "infinitesimal"
    region: float | None = None
    epsilon: float = 1.0e-3
    conditions: tuple[str, ...] = CONDITIONS
    solver: str = "CLARABEL"
    free_domain_multipliers: bool = False
    level_multiplier: float = 1.0
    impact_level: bool = True
    ball_level: float | None = None
    gain_trust: float | None = None
    sublevel: float | None = None
    inner_radius: float | None = None
    upper_multiplier: float = 0.5
    sos_degree: int = 2
    init_region: float | None = None
    ball_domains: bool = False
    ball_multiplier: float | None = None
    region_shape: str = "ball"
    w_scale: float | None = None
    objective: str = "trace"
    seal_free: bool = False
    G_bound: float | None = None
    gap_tol: float | None = None

    def __post_init__(self) -> None:
        def pos_or_none(name: str) -> Check:
            value = getattr(self, name)
            return (name, value is None or value > 0, f"must be > 0 or null, got {value}")

        require(one_of(self, "degree", (2, 4)), one_of(self, "impact", IMPACTS),
                one_of(self, "solver", SOLVERS), nonnegative(self, "strict"),
                one_of(self, "region_shape", REGION_SHAPES),
                one_of(self, "objective", OBJECTIVES),
                positive(self, "level_multiplier", "upper_multiplier", "epsilon"),
                [pos_or_none(n) for n in ("region", "gain_trust", "ball_multiplier",
                                          "w_scale", "G_bound", "gap_tol")],
                [("ball_level", self.ball_level is None or (self.ball_level > 1
                                                            and self.region is not None),
                  "must be > 1 and needs a region"),
                 ("sublevel", self.sublevel is None or self.sublevel > 1, "must be > 1 or null"),
                 ("inner_radius", self.inner_radius is None or (
                     self.inner_radius > 0
                     and (self.sublevel is not None or self.ball_level is not None)),
                  "must be > 0 and needs a sublevel or a ball_level"),
                 ("init_region", self.init_region is None or (self.init_region > 0
                                                              and self.sublevel is not None),
                  "must be > 0 and needs a sublevel"),
                 ("conditions", lambda: len(self.conditions) > 0
                  and set(self.conditions) <= set(CONDITIONS),
                  f"a non-empty subset of {', '.join(CONDITIONS)}")])


@dataclass
class Certificate:
    """The blocks of Algorithm 3 (numeric). ``V`` is in the scaled state ``z``."""

    V: Polynomial
    K: NDArray[np.float64]
    b: NDArray[np.float64]
    rho: float
    scale: NDArray[np.float64]
    center: NDArray[np.float64]
    G: NDArray[np.float64] | None = None
    mults: dict[str, Polynomial] = field(default_factory=dict)

    def copy(self, **changes) -> Certificate:
        """A shallow copy with ``changes``."""
        return replace(self, mults=dict(self.mults), **changes)


@dataclass
class StepResult:
    """Status, wall time and (on success) the updated certificate of one SDP."""

    step: str
    solver: str
    status: str
    time_s: float
    certificate: Certificate | None
    trace_G: float = float("nan")


def _ok(status: str) -> bool:
    return status == "optimal"


def _multiplier(prog: SOSProgram, degree: int, name: str, free: bool = False) -> Polynomial:
    if free:
        return prog.free_polynomial(max(degree, 0))
    return prog.sos_polynomial(max(degree - degree % 2, 0), name=f"mult:{name}")


def _shifted(V: Polynomial, one: Polynomial, offset: float | cp.Expression,
             searched: bool) -> Polynomial:
    """``V + offset``: through the constant polynomial when ``offset`` is a decision."""
    return V + one * offset if searched else V + offset


def _ball(radius: float, zc: NDArray[np.float64]) -> Polynomial:
    """``r^2 - |z - z*|^2``."""
    ball = Polynomial.constant(8, radius ** 2)
    for j in range(8):
        lin = Polynomial.linear(np.eye(8)[j], -zc[j])
        ball = ball - lin * lin
    return ball


@dataclass
class _Build:
    """The SDP of one step under construction: its blocks (decisions or the certificate's
    values), the program and the multipliers it searches."""

    step: str
    searched: set[str]
    cert: Certificate
    opts: Options
    prog: SOSProgram
    V: Polynomial
    K: NDArray[np.float64] | cp.Variable
    b: NDArray[np.float64] | cp.Variable
    rho: float | cp.Variable
    one: Polynomial
    zc: NDArray[np.float64]
    region: Region | None = None
    new_mults: dict[str, Polynomial] = field(default_factory=dict)

    @property
    def domain_search(self) -> bool:
        """The domain multipliers are searched (``v_init``, or freed in steps 1 and 2)."""
        return "dmults" in self.searched or (self.opts.free_domain_multipliers
                                             and self.step in ("step1", "step2"))

    def mult(self, name: str, degree: int, free: bool = False) -> Polynomial:
        """The multiplier ``name``: a new decision when searched, else the certificate's."""
        level = name.endswith((":L", ":U")) or name in ("contain", "ball")
        if "mults" in self.searched or (self.domain_search and not level):
            p = _multiplier(self.prog, degree, name, free)
            self.new_mults[name] = p
            return p
        return self.cert.mults[name]

    def V_minus_rho(self) -> Polynomial:
        """``V - rho``."""
        return _shifted(self.V, self.one, -self.rho, "rho" in self.searched)

    def level_minus_V(self, kappa: float) -> Polynomial:
        """``kappa rho - V``."""
        return (-1.0) * _shifted(self.V, self.one, -kappa * self.rho, "rho" in self.searched)


def _fixed_level_multipliers(cert: Certificate, opts: Options) -> Certificate:
    """``v_init``: the level multipliers ``L_c`` (and ``U_c``), ``sigma_b`` and ``sigma_0``
    fixed to constants."""
    cert = cert.copy()
    for c in opts.conditions:
        cert.mults[f"{c}:L"] = Polynomial.constant(8, opts.level_multiplier)
        if opts.sublevel is not None:
            cert.mults[f"{c}:U"] = Polynomial.constant(8, opts.upper_multiplier)
    cert.mults.pop("contain", None)
    cert.mults["ball"] = Polynomial.constant(8, opts.ball_multiplier or opts.level_multiplier)
    cert.mults["contain"] = Polynomial.constant(8, 1.0)
    return cert


def region_of(opts: Options, cert: Certificate, params: PusherBlock) -> Region | None:
    """The region of the options (None without ``region``) around the certificate's centre,
    in its scaling."""
    return make_region(opts.region_shape, opts.region, cert.scale, cert.center, params,
                       opts.w_scale)


def _build(step: str, cert: Certificate, opts: Options, params: PusherBlock) -> _Build:
    """The blocks of ``step``: decisions for the searched ones (:data:`SEARCHED`)."""
    searched = SEARCHED[step]
    basis = monomial_basis(8, opts.degree, 1)
    V = Polynomial(8, basis, cp.Variable(len(basis))) if "V" in searched else cert.V
    if "ctrl" in searched:
        K, b = cp.Variable((2, 6)), cp.Variable(2)
    else:
        K, b = cert.K, cert.b
    rho = cp.Variable() if "rho" in searched else cert.rho
    return _Build(step, searched, cert, opts, SOSProgram(8), V, K, b, rho,
                  Polynomial.constant(8, 1.0), cert.center / cert.scale,
                  region_of(opts, cert, params))


def _add_conditions(s: _Build, params: PusherBlock) -> None:
    """Each condition's ``-dV - L_c (V - rho) - U_c (kappa rho - V) - sum sigma h - sum tau e
    - delta |z - z*|^2`` SOS (Eq. 6.31-6.34)."""
    opts, D = s.opts, s.cert.scale
    u = control_polynomials(s.K, s.b, D)
    V_minus_rho = s.V_minus_rho()
    # kappa rho - V >= 0: the sublevel set the conditions cover (the ROA formulation)
    cap = s.level_minus_V(opts.sublevel) if opts.sublevel is not None else None
    for c in opts.conditions:
        dV = decrease(c, s.V, u, params, D, opts.impact)
        dom = domain(c, params, D, opts.products, s.region, s.cert.center, opts.domains)
        top = max(dV.degree, opts.degree, opts.sos_degree)
        top += top % 2
        expr = -dV
        level = opts.impact_level or not c.startswith("impact")
        if s.step != "v_search" and level:
            expr = expr - s.mult(f"{c}:L", top - opts.degree) * V_minus_rho
        if cap is not None:
            expr = expr - s.mult(f"{c}:U", top - opts.degree) * cap
        for h, hname in zip(dom.ineq, dom.names, strict=True):
            expr = expr - s.mult(f"{c}:{hname}", top - h.degree) * h
        for k, e in enumerate(dom.eq):
            expr = expr - s.mult(f"{c}:eq{k}", top - e.degree, free=True) * e
        if opts.strict > 0 and not c.startswith("impact"):
            for j in range(8):
                lin = Polynomial.linear(np.eye(8)[j], -s.zc[j])
                expr = expr - (lin * lin) * opts.strict
        s.prog.add_sos(expr, name=f"cond:{c}")


def _add_containment(s: _Build) -> NDArray[np.float64] | cp.Variable | None:
    """``1 - x^T G_O x - sigma_0 (rho - V)`` SOS (Eq. 6.12); returns ``G_O`` (None when the
    step has no containment)."""
    if "G" not in s.searched and not (s.step == "step3" and s.cert.G is not None):
        return None
    G = cp.Variable((8, 8), PSD=True) if "G" in s.searched else s.cert.G
    sigma = s.mult("contain", 0)
    rho_minus_V = (-1.0) * s.V_minus_rho()
    s.prog.add_sos(s.one - quadratic_polynomial(G, s.cert.scale) - sigma * rho_minus_V,
                   name="contain")
    return G


def _add_seals(s: _Build, params: PusherBlock) -> None:
    """The region seals: ``{V <= kappa rho}`` inside the region ball (``ball_level``, on the
    physical states with ``ball_domains``) and the ball ``|z - z*| <= r`` inside
    ``{V <= kappa rho}`` (``inner_radius``)."""
    opts = s.opts
    if s.step == "feasibility":
        return
    if opts.region is not None and opts.ball_level is not None and opts.seal_free:
        # V - kappa rho + t r - sum_k s_k h_k SOS, t, s >= 0: V >= kappa rho outside the region
        t = cp.Variable(nonneg=True)
        expr = (-1.0) * s.level_minus_V(opts.ball_level) + s.region.polynomial(s.cert.scale) * t
        if opts.ball_domains:
            phys = physical_constraints(params, s.cert.scale)
            tk = cp.Variable(len(phys), nonneg=True)
            for k, h in enumerate(phys):
                expr = expr - h * tk[k]
        s.prog.add_sos(expr, name="ball")
    elif opts.region is not None and opts.ball_level is not None:
        # R^2 - |z - z*|^2 - sigma_b (kappa rho - V) SOS: {V <= kappa rho} inside the ball
        expr = s.region.polynomial(s.cert.scale) \
            - s.mult("ball", 0) * s.level_minus_V(opts.ball_level)
        if opts.ball_domains:      # only physical states (guards, sensors >= 0) must be inside
            phys = physical_constraints(params, s.cert.scale)
            t = cp.Variable(len(phys), nonneg=True)
            for k, h in enumerate(phys):
                expr = expr - h * t[k]
        s.prog.add_sos(expr, name="ball")
    kappa = opts.sublevel or opts.ball_level
    if kappa is not None and opts.inner_radius is not None:
        # kappa rho - V - s (r^2 - |z - z*|^2) SOS, s >= 0: the ball inside {V <= kappa rho}
        cap = s.level_minus_V(kappa)
        ball = _ball(opts.inner_radius, s.zc)
        s_in = cp.Variable(nonneg=True)
        s.prog.add_sos(cap - ball * s_in, name="inner")


def _add_positive(s: _Build) -> None:
    """``V - eps |z|^2 + c`` SOS, ``c`` free, when ``V`` is searched (Eq. 6.11)."""
    if "V" not in s.searched:
        return
    c0 = cp.Variable()
    pos = s.V + s.one * c0
    for j in range(8):
        zj = Polynomial.linear(np.eye(8)[j])
        pos = pos - (zj * zj) * s.opts.epsilon
    s.prog.add_sos(pos, name="positive")


def _problem(s: _Build, G: NDArray[np.float64] | cp.Variable | None) -> cp.Problem:
    """Maximize ``trace G_O`` or ``log det G_O`` (when searched) subject to the SOS
    constraints, ``rho >= 0`` and the gain trust region."""
    if not isinstance(G, cp.Variable):
        objective = cp.Minimize(0)
    elif s.opts.objective == "logdet":
        objective = cp.Maximize(cp.log_det(G))
    else:
        objective = cp.Maximize(cp.trace(G))
    cons = list(s.prog.constraints)
    if isinstance(G, cp.Variable) and s.opts.G_bound is not None:
        D = np.diag(s.cert.scale)
        cons.append(s.opts.G_bound * np.eye(8) - D @ G @ D >> 0)
    if isinstance(s.rho, cp.Variable):
        cons.append(s.rho >= 0)
    if "ctrl" in s.searched and s.opts.gain_trust is not None:
        t, cert = s.opts.gain_trust, s.cert
        cons += [cp.abs(s.K - cert.K) <= t * (np.abs(cert.K) + 1.0),
                 cp.abs(s.b - cert.b) <= t * (np.abs(cert.b) + 1.0)]
    return cp.Problem(objective, cons)


def _solved(s: _Build, G: NDArray[np.float64] | cp.Variable | None) -> Certificate:
    """The certificate with the searched blocks at their solved values."""
    out = s.cert.copy()
    if "V" in s.searched:
        out.V = s.V.value()
    if "ctrl" in s.searched:
        out.K, out.b = np.asarray(s.K.value), np.asarray(s.b.value).reshape(2)
    if isinstance(s.rho, cp.Variable):
        out.rho = float(s.rho.value)
    if isinstance(G, cp.Variable):
        out.G = np.asarray(G.value)
    for name, p in s.new_mults.items():
        out.mults[name] = p.value()
    return out


def solve_step(step: str, cert: Certificate, params: PusherBlock, opts: Options,
               solver: str | None = None) -> StepResult:
    """Build and solve one SDP of Algorithm 3 (see :data:`SEARCHED`): the conditions
    (Eq. 6.31-6.34), the containment (Eq. 6.12), the region seals and ``V``'s positivity."""
    solver = solver or opts.solver
    if step in ("v_init", "v_feasible"):
        cert = _fixed_level_multipliers(cert, opts)
    s = _build(step, cert, opts, params)
    _add_conditions(s, params)
    G = _add_containment(s)
    _add_seals(s, params)
    _add_positive(s)
    problem = _problem(s, G)
    t0 = time.perf_counter()
    if solver == "SCS":
        status = solve_accepting_inaccurate(problem, solver, SCS_OPTIONS).status
    elif opts.gap_tol is not None:
        status = solve_accepting_inaccurate(problem, solver, solver_options(
            solver, tol_gap_rel=opts.gap_tol, tol_gap_abs=opts.gap_tol, tol_feas=1e-7)).status
    else:
        status, _ = solve_sdp(problem, solver)
    elapsed = time.perf_counter() - t0
    if not _ok(status):
        return StepResult(step, solver, status, elapsed, None)
    out = _solved(s, G)
    trace = float(np.trace(out.G)) if out.G is not None else float("nan")
    return StepResult(step, solver, status, elapsed, out, trace)


def bisect_rho(cert: Certificate, params: PusherBlock, opts: Options, lo: float, hi: float,
               iterations: int) -> tuple[float | None, list[StepResult]]:
    """The smallest level ``rho`` in ``[lo, hi]`` for which the multipliers exist (the
    conditions are monotone in ``rho``: a larger level leaves fewer states to certify)."""
    log = []
    res = solve_step("feasibility", cert.copy(rho=hi), params, opts)
    log.append(res)
    if not _ok(res.status):
        return None, log
    best = hi
    for _ in range(iterations):
        mid = 0.5 * (lo + best)
        res = solve_step("feasibility", cert.copy(rho=mid), params, opts)
        log.append(res)
        if _ok(res.status):
            best = mid
        else:
            lo = mid
    return best, log


__all__ += ["bisect_rho"]
