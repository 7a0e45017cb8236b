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
from cwslib.sos import Polynomial, SOSProgram, monomial_basis, solve_sdp

__all__ = ["Options", "Certificate", "StepResult", "solve_step", "STEPS", "SEARCHED"]

#: What each step searches (the rest is fixed at the current certificate).
SEARCHED: dict[str, set[str]] = {
    "multipliers": {"mults", "G"},          # Algorithm 3, line 1
    "feasibility": {"mults"},               # the rho bisection (no G_O)
    "step1": {"ctrl", "G", "rho"},
    "step2": {"V", "G", "rho"},
    "step3": {"ctrl", "mults"},
    "v_search": {"V", "mults"},             # a variant: V with L = 0 (decrease everywhere)
    "v_init": {"V", "G", "rho", "dmults"},  # a variant: V with L, sigma_0 fixed constants
}
STEPS = ("step1", "step2", "step3")


@dataclass(frozen=True)
class Options:
    """Switches of the formulation (the variants of the diagnostic table)."""

    degree: int = 2                  # degree of V
    domains: bool = True             # S-procedure multipliers for the mode domains
    products: bool = False           # pairwise products of the domain constraints
    strict: float = 0.0              # delta of a strict decrease -delta |z - z*|^2
    impact: str = "infinitesimal"    # or "jump" (V(x+) <= V(x-))
    region: float | None = None      # bound |z - z*| <= region on every condition
    epsilon: float = 1.0e-3          # V >= eps |z|^2 - c when V is searched
    conditions: tuple[str, ...] = CONDITIONS
    solver: str = "CLARABEL"
    free_domain_multipliers: bool = False   # search the domain multipliers in steps 1 and 2
    level_multiplier: float = 1.0           # L_c of the v_init variant (sigma_0 = 1)
    impact_level: bool = True               # the V >= rho multiplier on the impact conditions
    ball_level: float | None = None         # kappa: {V <= kappa rho} inside the region ball
    gain_trust: float | None = None         # |K - K_cur| <= t (|K_cur| + 1), same for b
    sublevel: float | None = None           # kappa: the region is {V <= kappa rho} (ROA form)
    inner_radius: float | None = None       # {|z - z*| <= r} inside {V <= kappa rho}
    upper_multiplier: float = 0.5           # the kappa rho - V multiplier of v_init
    sos_degree: int = 2                     # least degree of each condition's SOS polynomial
    init_region: float | None = None        # v_init with this ball and no sublevel
    ball_domains: bool = False              # the ball_level condition on physical states only
    ball_multiplier: float | None = None    # sigma_b of v_init (None: level_multiplier)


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


def solve_step(step: str, cert: Certificate, params: PusherBlock, opts: Options,
               solver: str | None = None) -> StepResult:
    """Build and solve one SDP of Algorithm 3 (see :data:`SEARCHED`)."""
    searched = SEARCHED[step]
    solver = solver or opts.solver
    prog = SOSProgram(8)
    D, zc = cert.scale, cert.center / cert.scale
    n_v = len(monomial_basis(8, opts.degree, 1))
    if "V" in searched:
        cV = cp.Variable(n_v)
        V = Polynomial(8, monomial_basis(8, opts.degree, 1), cV)
    else:
        V = cert.V
    if "ctrl" in searched:
        K, b = cp.Variable((2, 6)), cp.Variable(2)
    else:
        K, b = cert.K, cert.b
    rho = cp.Variable() if "rho" in searched else cert.rho
    u = control_polynomials(K, b, D)
    one = Polynomial.constant(8, 1.0)
    V_minus_rho = V + one * (-rho) if "rho" in searched else V + (-rho)
    new_mults: dict[str, Polynomial] = {}
    # kappa rho - V >= 0: the sublevel set the conditions cover (the ROA formulation)
    cap = None
    if opts.sublevel is not None:
        cap = (-1.0) * (V + one * (-opts.sublevel * rho)) if "rho" in searched \
            else (-1.0) * (V + (-opts.sublevel * rho))

    domain_search = "dmults" in searched or (opts.free_domain_multipliers
                                             and step in ("step1", "step2"))

    def mult(name: str, degree: int, free: bool = False) -> Polynomial:
        level = name.endswith((":L", ":U")) or name in ("contain", "ball")
        if "mults" in searched or (domain_search and not level):
            p = _multiplier(prog, degree, name, free)
            new_mults[name] = p
            return p
        return cert.mults[name]

    if step == "v_init":
        cert = cert.copy()
        for c in opts.conditions:
            cert.mults[f"{c}:L"] = Polynomial.constant(8, opts.level_multiplier)
            if opts.sublevel is not None:
                cert.mults[f"{c}:U"] = Polynomial.constant(8, opts.upper_multiplier)
        cert.mults.pop("contain", None)
        cert.mults["ball"] = Polynomial.constant(8, opts.ball_multiplier or opts.level_multiplier)
        cert.mults["contain"] = Polynomial.constant(8, 1.0)
    for c in opts.conditions:
        dV = decrease(c, V, u, params, D, opts.impact)
        dom = domain(c, params, D, opts.products, opts.region, cert.center, opts.domains)
        top = max(dV.degree, opts.degree, opts.sos_degree)
        top += top % 2
        expr = -dV
        level = opts.impact_level or not c.startswith("impact")
        if step != "v_search" and level:
            expr = expr - mult(f"{c}:L", top - opts.degree) * V_minus_rho
        if cap is not None:
            expr = expr - mult(f"{c}:U", top - opts.degree) * cap
        for h, hname in zip(dom.ineq, dom.names, strict=True):
            expr = expr - mult(f"{c}:{hname}", top - h.degree) * h
        for k, e in enumerate(dom.eq):
            expr = expr - mult(f"{c}:eq{k}", top - e.degree, free=True) * e
        if opts.strict > 0 and not c.startswith("impact"):
            for j in range(8):
                lin = Polynomial.linear(np.eye(8)[j], -zc[j])
                expr = expr - (lin * lin) * opts.strict
        prog.add_sos(expr, name=f"cond:{c}")
    G = None
    if "G" in searched or (step == "step3" and cert.G is not None):
        G = cp.Variable((8, 8), PSD=True) if "G" in searched else cert.G
        sigma = mult("contain", 0)
        rho_minus_V = (-1.0) * V_minus_rho
        prog.add_sos(one - quadratic_polynomial(G, D) - sigma * rho_minus_V, name="contain")
    if opts.region is not None and opts.ball_level is not None and step != "feasibility":
        # R^2 - |z - z*|^2 - sigma_b (kappa rho - V) SOS: {V <= kappa rho} inside the ball
        ball = Polynomial.constant(8, opts.region ** 2)
        for j in range(8):
            lin = Polynomial.linear(np.eye(8)[j], -zc[j])
            ball = ball - lin * lin
        kappa_rho_minus_V = (-1.0) * (V + one * (-opts.ball_level * rho)) \
            if "rho" in searched else (-1.0) * (V + (-opts.ball_level * rho))
        expr = ball - mult("ball", 0) * kappa_rho_minus_V
        if opts.ball_domains:      # only physical states (guards, sensors >= 0) must be inside
            phys = physical_constraints(params, D)
            t = cp.Variable(len(phys), nonneg=True)
            for k, h in enumerate(phys):
                expr = expr - h * t[k]
        prog.add_sos(expr, name="ball")
    kappa = opts.sublevel or opts.ball_level
    if kappa is not None and opts.inner_radius is not None and step != "feasibility":
        # kappa rho - V - s (r^2 - |z - z*|^2) SOS, s >= 0: the ball inside {V <= kappa rho}
        cap = (-1.0) * (V + one * (-kappa * rho)) if "rho" in searched \
            else (-1.0) * (V + (-kappa * rho))
        ball = Polynomial.constant(8, opts.inner_radius ** 2)
        for j in range(8):
            lin = Polynomial.linear(np.eye(8)[j], -zc[j])
            ball = ball - lin * lin
        s_in = cp.Variable(nonneg=True)
        prog.add_sos(cap - ball * s_in, name="inner")
    if "V" in searched:
        c0 = cp.Variable()
        pos = V + one * c0
        for j in range(8):
            zj = Polynomial.linear(np.eye(8)[j])
            pos = pos - (zj * zj) * opts.epsilon
        prog.add_sos(pos, name="positive")
    objective = cp.Maximize(cp.trace(G)) if isinstance(G, cp.Variable) else cp.Minimize(0)
    cons = list(prog.constraints)
    if isinstance(rho, cp.Variable):
        cons.append(rho >= 0)
    if "ctrl" in searched and opts.gain_trust is not None:
        t = opts.gain_trust
        cons += [cp.abs(K - cert.K) <= t * (np.abs(cert.K) + 1.0),
                 cp.abs(b - cert.b) <= t * (np.abs(cert.b) + 1.0)]
    problem = cp.Problem(objective, cons)
    t0 = time.perf_counter()
    status, _ = solve_sdp(problem, solver)
    elapsed = time.perf_counter() - t0
    if not _ok(status):
        return StepResult(step, solver, status, elapsed, None)
    out = cert.copy()
    if "V" in searched:
        out.V = V.value()
    if "ctrl" in searched:
        out.K, out.b = np.asarray(K.value), np.asarray(b.value).reshape(2)
    if isinstance(rho, cp.Variable):
        out.rho = float(rho.value)
    if isinstance(G, cp.Variable):
        out.G = np.asarray(G.value)
    for name, p in new_mults.items():
        out.mults[name] = p.value()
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
