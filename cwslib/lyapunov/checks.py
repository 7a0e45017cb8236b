"""Independent checks of a certificate besides falsification: the containment
``{V <= rho} subset {x^T G_O x <= 1}`` (Eq. 6.12) by an eigenvalue test and by sampling, the
largest level of ``V`` inside the certified ball, and closed-loop simulations."""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from cwslib.lyapunov.conditions import physical_constraints
from cwslib.lyapunov.falsify import value
from cwslib.lyapunov.model import PusherBlock, guards
from cwslib.lyapunov.polynomials import quadratic_form
from cwslib.lyapunov.program import Certificate
from cwslib.lyapunov.simulate import Trajectory

__all__ = ["containment_eig", "containment_sampled", "level_in_ball", "physical_level",
           "sublevel_radius",
           "RunCheck",
           "check_run", "initial_states"]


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
    from cwslib.sos import Polynomial, SOSProgram, solve_sdp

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
