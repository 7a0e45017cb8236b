"""Independent checks of a certificate besides falsification: the containment
``{V <= rho} subset {x^T G_O x <= 1}`` (Eq. 6.12) by an eigenvalue test and by sampling, the
largest level of ``V`` inside the certified ball, and closed-loop simulations; issue 25's
honest checks: the region sealed by an SDP and by sampling its boundary, the modes proven empty
in the region by an SDP ("vacuous"), ``G_O``'s smallest eigenvalue and log det, and runs started
on the boundary layer of the certified set."""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from cwslib.lyapunov.conditions import physical_constraints
from cwslib.lyapunov.falsify import value
from cwslib.lyapunov.model import P0, P1, P2, V0, V1, V2, Z1, Z2, PusherBlock, guards
from cwslib.lyapunov.polynomials import quadratic_form, variables
from cwslib.lyapunov.program import Certificate
from cwslib.lyapunov.region import Region
from cwslib.lyapunov.simulate import Trajectory
from cwslib.sos import Polynomial, SOSProgram, solve_sdp

__all__ = ["containment_eig", "containment_sampled", "level_in_ball", "physical_level",
           "sublevel_radius", "RunCheck", "check_run", "initial_states", "seal_level",
           "seal_sampled", "physical_directions", "MODE_DOMAINS", "mode_upper_level",
           "G_stats", "started_outside_frac", "boundary_layer_states"]


def _x_form(cert: Certificate) -> tuple[NDArray, NDArray, float]:
    """``V(x) = x^T S x + s^T x + s0`` in the unscaled state."""
    S, s, s0 = quadratic_form(cert.V)
    Dinv = 1.0 / cert.scale
    return S * np.outer(Dinv, Dinv), s * Dinv, s0


def containment_eig(cert: Certificate) -> float:
    """``max_tau lambda_min(M_G + tau M_V)`` with ``M_G = diag(-G, 1)`` and
    ``M_V = [[S, s/2], [s^T/2, s0 - rho]]``: ``>= 0`` iff ``1 - x^T G x + tau (V - rho) >= 0``
    for all ``x`` for some ``tau >= 0`` (the S-lemma: iff the containment holds, ``V``
    quadratic with a point below ``rho``)."""
    S, s, s0 = _x_form(cert)
    n = len(s)
    MG = np.zeros((n + 1, n + 1))
    MG[:n, :n], MG[n, n] = -cert.G, 1.0
    MV = np.zeros((n + 1, n + 1))
    MV[:n, :n], MV[:n, n], MV[n, :n], MV[n, n] = S, s / 2, s / 2, s0 - cert.rho

    def neg(log_tau: float) -> float:
        return -np.linalg.eigvalsh(MG + np.exp(log_tau) * MV)[0]

    res = minimize_scalar(neg, bounds=(-20, 20), method="bounded",
                          options={"xatol": 1e-10})
    return float(-res.fun)


def containment_sampled(cert: Certificate, rng: np.random.Generator, n: int) -> float:
    """Largest ``x^T G x`` over ``n`` points on the boundary ``V = rho`` (rays from the
    minimizer of a quadratic ``V``); ``<= 1`` when the containment holds."""
    S, s, s0 = _x_form(cert)
    c = -0.5 * np.linalg.solve(S, s)
    r = cert.rho - (c @ S @ c + s @ c + s0)
    if r <= 0:
        return 0.0
    d = rng.standard_normal((n, len(s)))
    t = np.sqrt(r / np.einsum("ij,jk,ik->i", d, S, d))
    X = c + d * t[:, None]
    return float(np.max(np.einsum("ij,jk,ik->i", X, cert.G, X)))


def level_in_ball(cert: Certificate, radius: float) -> float:
    """``min V`` over the sphere ``|z - z*| = radius`` (exact for quadratic ``V``, the
    trust-region dual): every level below it has its sublevel set inside the ball."""
    S, s, s0 = quadratic_form(cert.V)
    zc = cert.center / cert.scale
    # V in w = z - zc: w^T S w + q^T w + c
    q = 2 * S @ zc + s
    c = zc @ S @ zc + s @ zc + s0
    lam, U = np.linalg.eigh(S)
    qt = U.T @ q

    def dual(nu: float) -> float:     # nu < lambda_min: min_w V - nu (|w|^2 - R^2)
        return float(c + nu * radius ** 2 - 0.25 * np.sum(qt ** 2 / (lam - nu)))

    hi = lam[0] - 1e-12
    res = minimize_scalar(lambda nu: -dual(nu), bounds=(hi - 1e6, hi), method="bounded",
                          options={"xatol": 1e-12})
    return float(dual(res.x))


def physical_level(cert: Certificate, radius: float, params: PusherBlock) -> float:
    """A lower bound on ``V`` over the physical states (guards and sensors ``>= 0``) outside
    the ball ``|z - z*| >= radius``: the largest ``c`` with ``V - c - s (|z - z*|^2 - R^2) -
    sum_k t_k h_k`` SOS, ``s, t >= 0`` (one SDP, ``V`` fixed; ``-inf`` when it fails). Every
    physical state with ``V < c`` lies in the ball, so ``{V < c}`` seals the region."""
    zc = cert.center / cert.scale
    prog = SOSProgram(8)
    c, s = cp.Variable(), cp.Variable(nonneg=True)
    out = Polynomial.constant(8, -radius ** 2)
    for j in range(8):
        lin = Polynomial.linear(np.eye(8)[j], -zc[j])
        out = out + lin * lin
    expr = cert.V + Polynomial.constant(8, 1.0) * (-c) - out * s
    hs = physical_constraints(params, cert.scale)
    t = cp.Variable(len(hs), nonneg=True)
    for k, h in enumerate(hs):
        expr = expr - h * t[k]
    prog.add_sos(expr, name="level")
    status, _ = solve_sdp(cp.Problem(cp.Maximize(c), prog.constraints))
    return float(c.value) if status == "optimal" else float("-inf")


def sublevel_radius(cert: Certificate, level: float) -> float:
    """An upper bound on ``max |z - z*|`` over ``{V <= level}`` (quadratic ``V``, scaled
    state): the distance from ``z*`` to the minimizer plus the longest semi-axis; ``inf``
    when ``V`` is not strictly convex."""
    S, s, s0 = quadratic_form(cert.V)
    lam = np.linalg.eigvalsh(S)
    if lam[0] <= 0:
        return float("inf")
    m = -0.5 * np.linalg.solve(S, s)
    vmin = m @ S @ m + s @ m + s0
    zc = cert.center / cert.scale
    return float(np.linalg.norm(m - zc) + np.sqrt(max(level - vmin, 0.0) / lam[0]))


@dataclass
class RunCheck:
    """One simulated run: entered ``{V <= rho}``, stayed, ended in the ellipsoid."""

    entered: bool
    stayed: bool
    in_ellipsoid: bool
    V: NDArray[np.float64]

    @property
    def converged(self) -> bool:
        """All three."""
        return self.entered and self.stayed and self.in_ellipsoid


def check_run(cert: Certificate, traj: Trajectory, tol: float = 1e-6) -> RunCheck:
    """The run's ``V`` and the three conditions (``tol`` relative to ``rho``)."""
    V = value(cert, traj.x)
    below = V <= cert.rho * (1 + tol) + tol
    entered = bool(below.any())
    stayed = entered and bool(below[int(np.argmax(below)):].all())
    x = traj.x[-1]
    inside = bool(x @ cert.G @ x <= 1 + tol) if cert.G is not None else False
    return RunCheck(entered, stayed, inside, V)


def initial_states(rng: np.random.Generator, n: int, cert: Certificate, params: PusherBlock,
                   level: float, radius: float) -> NDArray[np.float64]:
    """``n`` physical states (gaps ``phi >= 0``, sensors at zero, the block anywhere the
    controller does not know) with ``rho <= V <= level`` inside the ball, by rejection;
    anywhere in the ball when ``level <= rho`` (no sublevel set above ``rho`` fits in it)."""
    zc = cert.center / cert.scale
    out = []
    for _ in range(200):
        Z = zc + rng.uniform(-1, 1, (20 * n, 8)) * radius / np.sqrt(8)
        X = Z * cert.scale
        X[:, 3:5] = 0.0
        phi = guards(X, params)
        V = value(cert, X)
        ok = (phi > 0).all(axis=1)
        if level > cert.rho:      # start in {rho <= V <= level} when the ball allows it
            ok &= (V <= level) & (V >= cert.rho)
        ok &= np.linalg.norm(X / cert.scale - zc, axis=1) <= radius
        out.extend(X[ok])
        if len(out) >= n:
            break
    return np.array(out[:n])


# ----- issue 25: the region sealed, empty modes, G_O's shape, the runs' starts -------------

def _physical(params: PusherBlock, scale: NDArray) -> list:
    """``phi_1, phi_2, zeta_1, zeta_2 >= 0`` and their pairwise products (in ``z``)."""
    return physical_constraints(params, scale)


def seal_level(cert: Certificate, region: Region, params: PusherBlock,
               physical: bool = True) -> tuple[float, str]:
    """The sealed level by an SDP: the largest ``c`` with ``V - c + t r(z) - sum_k s_k h_k``
    SOS, ``t, s_k >= 0`` (``r >= 0`` the region, :meth:`Region.polynomial`; ``h_k`` the
    physical constraints when ``physical``). It proves ``V >= c`` on every (physical) state
    outside the region, so ``{V < c}`` (restricted to the physical states, which are
    invariant: gaps and sensors stay >= 0) lies inside the region: the certificate's
    sublevel sets below ``c`` are sealed. Returns ``(c, status)``; ``c = -inf`` unless
    optimal."""
    prog = SOSProgram(8)
    c = cp.Variable()
    deg = max(cert.V.degree, 2)
    t = prog.sos_polynomial(deg - 2, name="t") if deg > 2 else None
    r = region.polynomial(cert.scale)
    expr = cert.V + Polynomial.constant(8, 1.0) * (-c)
    if t is None:
        tc = cp.Variable(nonneg=True)
        expr = expr + r * tc
    else:
        expr = expr + t * r
    if physical:
        hs = _physical(params, cert.scale)
        s = cp.Variable(len(hs), nonneg=True)
        for k, h in enumerate(hs):
            expr = expr - h * s[k]
    prog.add_sos(expr, name="seal")
    status, _ = solve_sdp(cp.Problem(cp.Maximize(c), prog.constraints))
    return (float(c.value) if status == "optimal" else float("-inf")), status


def physical_directions(rng: np.random.Generator, n: int, scale: NDArray,
                        free_sensors: bool = True) -> NDArray[np.float64]:
    """``n`` directions (unscaled) from the grasp ``x*`` into the physical cone (``phi``,
    ``zeta`` >= 0; at ``x*`` both guards are closed and the sensors at zero, so the physical
    states near it form a cone): Gaussian in ``z``, folded. ``free_sensors=False``: sensors
    at zero."""
    X = rng.standard_normal((n, 8)) * np.asarray(scale, float)
    X[:, [Z1, Z2]] = np.abs(X[:, [Z1, Z2]]) if free_sensors else 0.0
    X[:, P1] = X[:, P0] - np.abs(X[:, P0] - X[:, P1])
    X[:, P2] = X[:, P0] + np.abs(X[:, P2] - X[:, P0])
    return X


def seal_sampled(cert: Certificate, region: Region, params: PusherBlock,
                 rng: np.random.Generator, n: int, chunk: int = 200_000) -> float:
    """The lowest ``V`` over ``n`` physical points on the region's boundary (rays from the
    grasp, :func:`physical_directions`): an upper bound on the sealed level, to agree with
    :func:`seal_level` (``seal_level <= seal_sampled``); the region is sealed at ``rho`` by
    sampling when it exceeds ``rho``."""
    low = float("inf")
    for k in range(0, n, chunk):
        d = physical_directions(rng, min(chunk, n - k), cert.scale)
        X = region.center + d * region.extent(d)[:, None]
        low = min(low, float(value(cert, X).min()))
    return low


#: Falsification modes -> their domains (inequalities ``>= 0``, equalities ``= 0``) in terms
#: of the guards ``phi_i``, the guard rates ``phi_i'`` and ``pd0``; "contact" is the union of
#: its two branches (pusher 1 or 2 in sustained contact).
MODE_DOMAINS: dict[str, list[tuple[list[str], list[str]]]] = {
    "free-slide+": [(["phi1", "phi2", "pd0"], [])],
    "free-slide-": [(["phi1", "phi2", "-pd0"], [])],
    "free-stick": [(["phi1", "phi2"], ["pd0"])],
    "contact": [(["phi2"], ["phi1", "rate1"]), (["phi1"], ["phi2", "rate2"])],
    "impact1": [(["phi2", "-rate1"], ["phi1"]), ],
    "impact2": [(["phi1", "-rate2"], ["phi2"]), ],
}


def _affine(name: str, params: PusherBlock, scale: NDArray):
    x = variables(np.asarray(scale, float))
    sign = -1.0 if name.startswith("-") else 1.0
    base = name.lstrip("-")
    table = {"phi1": x[P0] - x[P1] - params.l, "phi2": x[P2] - x[P0] - params.l,
             "pd0": x[V0], "rate1": x[V0] - x[V1], "rate2": x[V2] - x[V0],
             "zeta1": x[Z1], "zeta2": x[Z2]}
    return table[base] * sign


def mode_upper_level(cert: Certificate, region: Region, params: PusherBlock, mode: str
                     ) -> tuple[float, str]:
    """An upper bound on ``V`` over the states of falsification ``mode`` inside the region
    (sensors >= 0), by an SDP per branch of :data:`MODE_DOMAINS`: the smallest ``c`` with
    ``c - V - t r - sum sigma_k h_k - sum tau_e e`` SOS (``t, sigma >= 0`` constants on the
    inequalities and their pairwise products, ``tau`` free affine on the equalities). When
    it is below ``rho`` the mode holds no state with ``V >= rho`` in the region: it is
    vacuous there (proven, not sampled). Returns ``(c, status)`` (``+inf`` unless every
    branch is optimal)."""
    if cert.V.degree > 2:
        return float("inf"), "not run: quadratic V only"
    worst, status = -float("inf"), "optimal"
    for ineq_names, eq_names in MODE_DOMAINS[mode]:
        prog = SOSProgram(8)
        c = cp.Variable()
        hs = [_affine(n, params, cert.scale) for n in ineq_names + ["zeta1", "zeta2"]]
        hs = hs + [hs[a] * hs[b] for a in range(len(hs)) for b in range(a + 1, len(hs))]
        expr = Polynomial.constant(8, 1.0) * c + (-1.0) * cert.V
        expr = expr - region.polynomial(cert.scale) * cp.Variable(nonneg=True)
        sig = cp.Variable(len(hs), nonneg=True)
        for k, h in enumerate(hs):
            expr = expr - h * sig[k]
        for e in eq_names:
            expr = expr - _affine(e, params, cert.scale) * prog.free_polynomial(1)
        prog.add_sos(expr, name="upper")
        st, _ = solve_sdp(cp.Problem(cp.Minimize(c), prog.constraints))
        if st != "optimal":
            return float("inf"), st
        worst = max(worst, float(c.value))
    return worst, status


def G_stats(G: NDArray) -> tuple[float, float]:
    """``(lambda_min(G_O), log det G_O)``; eigenvalues below ``1e-16 lambda_max`` (a
    singular ``G_O``, the solver's round-off) count as ``1e-16 lambda_max`` in the log det,
    so it stays finite (a singular ``G_O`` reads about ``-36.8`` per such eigenvalue)."""
    lam = np.linalg.eigvalsh(0.5 * (G + G.T))
    floor = 1e-16 * max(float(lam[-1]), 1e-300)
    return float(lam[0]), float(np.sum(np.log(np.maximum(lam, floor))))


def started_outside_frac(checks: list[RunCheck], rho: float) -> float:
    """The fraction of runs whose first state has ``V >= rho`` (outside ``{V < rho}``)."""
    if not checks:
        return 0.0
    return float(np.mean([c.V[0] >= rho for c in checks]))


def boundary_layer_states(rng: np.random.Generator, n: int, cert: Certificate,
                          params: PusherBlock, region: Region, level: float,
                          layer: float = 0.1) -> NDArray[np.float64]:
    """``n`` physical start states (gaps open, sensors at zero) on the boundary layer of the
    certified set: along rays from the grasp, the outer fraction ``layer`` of the segment
    that stays inside the region and, when the region is sealed (``level > rho``), below
    ``V = level``. A start may have ``V < rho`` (when the ray's end lies below it); the
    fraction that does not is :func:`started_outside_frac`."""
    out: list[NDArray] = []
    while sum(len(o) for o in out) < n:
        d = physical_directions(rng, 4 * n, cert.scale, free_sensors=False)
        T = region.extent(d)
        if level > cert.rho:          # stop where V reaches the sealed level
            v0 = value(cert, region.center[None])[0]
            v1, v2 = value(cert, region.center + d), value(cert, region.center + 2 * d)
            a = 0.5 * (v2 - 2 * v1 + v0)
            b = v1 - v0 - a
            disc = b * b - 4 * a * (v0 - level)
            with np.errstate(invalid="ignore", divide="ignore"):
                root = np.where(a > 0, (-b + np.sqrt(np.maximum(disc, 0.0))) / (2 * a), np.inf)
            T = np.minimum(T, np.nan_to_num(root, nan=np.inf))
        t = T * (1.0 - layer * rng.random(len(d)))
        X = region.center + d * t[:, None]
        ok = (guards(X, params) > 0).all(axis=1)
        out.append(X[ok])
    return np.concatenate(out)[:n]


#: A mode is vacuous when its SDP upper bound on ``V`` is at most ``rho (1 + VACUOUS_RTOL)``:
#: the relative accuracy of the interior-point solution (Clarabel's gap and feasibility
#: tolerances are 1e-8; a bound within 1e-6 of ``rho`` leaves no state with ``V > rho``
#: beyond the SDP's own error). Reported with the margin (``sdp_max_V``).
VACUOUS_RTOL = 1.0e-6
__all__ += ["VACUOUS_RTOL"]
