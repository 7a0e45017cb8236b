"""Sampled falsification of a certificate, independent of the SOS program: the model's own
vector field (:func:`cwslib.lyapunov.model.flow`, contact forces from the complementarity
conditions, vectorized) and impact map, at states drawn inside each mode's domain with
``V >= rho`` (inside the certified region when there is one)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cwslib.lyapunov.conditions import control_polynomials, decrease
from cwslib.lyapunov.model import (
    P0,
    P1,
    P2,
    V0,
    V1,
    V2,
    Z1,
    Z2,
    Controller,
    PusherBlock,
    flow,
    guard_rates,
    impulse_direction,
)
from cwslib.lyapunov.polynomials import evaluate, gradient, quadratic_form
from cwslib.lyapunov.program import Certificate
from cwslib.lyapunov.region import Region

__all__ = ["FALSIFY_MODES", "Falsification", "falsify", "sample_states", "batch_contact_flow",
           "value", "superposition_residual"]

FALSIFY_MODES = ("free-slide+", "free-slide-", "free-stick", "contact", "impact1", "impact2")
IMPULSE_FRACTIONS = (0.1, 0.25, 0.5, 0.75, 1.0)


@dataclass
class Falsification:
    """Per mode: samples drawn, largest ``dV`` (for impacts ``V(x+) - V(x-)``), the
    counterexamples (states with ``dV > tol``)."""

    mode: str
    samples: int
    max_dV: float
    counterexamples: NDArray[np.float64]
    count: int = 0


def value(cert: Certificate, X: NDArray) -> NDArray[np.float64]:
    """``V`` at unscaled states ``X`` (N, 8) (a quadratic ``V`` through its matrices)."""
    Z = np.asarray(X) / cert.scale
    if cert.V.degree <= 2:
        S, s, s0 = quadratic_form(cert.V)
        return np.einsum("ij,ij->i", Z @ S, Z) + Z @ s + s0
    return evaluate(cert.V, Z)


def _dV(cert: Certificate, X: NDArray, Xdot: NDArray) -> NDArray[np.float64]:
    Z = X / cert.scale
    if cert.V.degree <= 2:
        S, s, _ = quadratic_form(cert.V)
        grad_z = 2.0 * Z @ S + s
    else:
        grad_z = gradient(cert.V, Z)
    return np.einsum("ij,ij->i", grad_z / cert.scale, Xdot)


def sample_states(rng: np.random.Generator, n: int, cert: Certificate, params: PusherBlock,
                  radius: float, kind: str, level: float | None = None,
                  region: Region | None = None) -> NDArray[np.float64]:
    """``n`` states (N, 8) of mode ``kind`` in the ball ``|z - z*| <= radius`` (scaled
    state), physical (``phi >= 0``, ``zeta >= 0``) with ``V >= rho``: directions from the
    centre ``z*`` (where every guard and velocity pattern is homogeneous) carry the mode's
    pattern, the radius is drawn with density ``t^7`` on the part of the ray with
    ``V >= rho`` (uniform in the ball there). Fewer when the
    acceptance is below 5 % (a budget of ``20 n`` draws), none when the first round finds
    none: the mode's domain barely meets ``{V >= rho}`` in the ball. With ``level`` each
    ray also stops where ``V`` reaches ``level`` (samples in ``{rho <= V <= level}``). With a
    ``region`` (:class:`~cwslib.lyapunov.region.Region`) each ray ends on its boundary instead
    of the ball's."""
    D, xc = cert.scale, cert.center
    out, have, rate, drawn = [], 0, 1.0, 0
    for it in range(5000):
        if have >= n or (it >= 1 and have == 0) or drawn > 20 * n + 100_000:
            break          # done, an empty mode domain, or the draw budget spent
        m = int(min(1.3 * (n - have) / rate, 100_000)) + 100    # small arrays: no page churn
        drawn += m
        X = rng.standard_normal((m, 8)) * D          # unscaled direction
        X[:, [Z1, Z2]] = np.abs(X[:, [Z1, Z2]])
        # guards through the centre: phi_1 = (p0 - p1), phi_2 = (p2 - p0) along a direction
        X[:, P1] = X[:, P0] - np.abs(X[:, P0] - X[:, P1])
        X[:, P2] = X[:, P0] + np.abs(X[:, P2] - X[:, P0])
        if kind == "free-slide+":
            X[:, V0] = np.abs(X[:, V0])
        elif kind == "free-slide-":
            X[:, V0] = -np.abs(X[:, V0])
        elif kind == "free-stick":
            X[:, V0] = 0.0
        elif kind == "contact":
            which = rng.integers(0, 3, m)        # 0: pusher 1, 1: pusher 2, 2: both
            X[rng.random(m) < 0.5, V0] = 0.0
            c1, c2 = which != 1, which != 0
            X[c1, P1], X[c1, V1] = X[c1, P0], X[c1, V0]
            X[c2, P2], X[c2, V2] = X[c2, P0], X[c2, V0]
        elif kind == "impact1":
            X[:, P1] = X[:, P0]
            X[:, V1] = X[:, V0] + np.abs(X[:, V1] - X[:, V0])
        elif kind == "impact2":
            X[:, P2] = X[:, P0]
            X[:, V2] = X[:, V0] - np.abs(X[:, V2] - X[:, V0])
        Zd = X / D
        Zd /= np.linalg.norm(Zd, axis=1, keepdims=True)
        dirs = Zd * D
        # V(xc + t dir) = a t^2 + b t + c along each ray (exact for quadratic V)
        v1, v2, v0 = value(cert, xc + dirs), value(cert, xc + 2 * dirs), value(cert, xc[None])
        a = 0.5 * (v2 - 2 * v1 + v0)
        b = v1 - v0 - a
        c = v0 - cert.rho
        disc = b * b - 4 * a * c
        with np.errstate(invalid="ignore", divide="ignore"):
            root = np.where(a > 0, (-b + np.sqrt(np.maximum(disc, 0))) / (2 * a), 0.0)
        R = np.full(m, float(radius)) if region is None else region.extent(dirs)
        if level is not None:       # the far root of V = level caps each ray
            d2 = b * b - 4 * a * (v0 - level)
            with np.errstate(invalid="ignore", divide="ignore"):
                hi = np.where((a > 0) & (d2 >= 0), (-b + np.sqrt(np.maximum(d2, 0))) / (2 * a),
                              R)
            R = np.clip(np.nan_to_num(hi, nan=0.0), 0.0, R)
        t_lo = np.where(c >= 0, 0.0, np.clip(np.where(np.isnan(root), R, root), 0, R))
        t = (t_lo ** 8 + rng.random(m) * (R ** 8 - t_lo ** 8)) ** (1 / 8)
        Y = xc + t[:, None] * dirs
        VY = value(cert, Y)
        keep = (t_lo < R) & (VY >= cert.rho)
        if level is not None:
            keep &= VY <= level
        if kind.startswith("free"):
            keep &= (Y[:, P0] - Y[:, P1] - params.l > 0) & (Y[:, P2] - Y[:, P0] - params.l > 0)
        out.append(Y[keep])
        have += int(keep.sum())
        rate = max(float(keep.mean()), 0.01)
    return np.concatenate(out)[:n]


def batch_contact_flow(X: NDArray, U: NDArray, params: PusherBlock) -> NDArray[np.float64]:
    """``x'`` at states on the contact manifold, the forces of the consistent mode found by
    enumerating the complementarity cases for every state at once."""
    N = len(X)
    m, m1, m2 = params.m, params.m1, params.m2
    fmax = params.mu * m * params.g
    phi1 = X[:, P0] - X[:, P1] - params.l
    phi2 = X[:, P2] - X[:, P0] - params.l
    rate = guard_rates(X)
    cand = np.stack([(np.abs(phi1) < 1e-9) & (np.abs(rate[:, 0]) < 1e-9),
                     (np.abs(phi2) < 1e-9) & (np.abs(rate[:, 1]) < 1e-9)], 1)
    lam = np.full((N, 3), np.nan)
    for friction in (0, 1, -1):
        for active in ((True, True), (True, False), (False, True), (False, False)):
            A = np.zeros((6, 6))
            A[0, [0, 3, 4, 5]] = [m, -1.0, -1.0, 1.0]
            A[1, [1, 4]] = [m1, 1.0]
            A[2, [2, 5]] = [m2, -1.0]
            A[3, [0, 1] if active[0] else [4]] = [1.0, -1.0] if active[0] else [1.0]
            A[4, [0, 2] if active[1] else [5]] = [1.0, -1.0] if active[1] else [1.0]
            A[5, 0 if friction == 0 else 3] = 1.0
            rhs = np.zeros((N, 6))
            rhs[:, 1], rhs[:, 2] = U[:, 0], U[:, 1]
            rhs[:, 5] = 0.0 if friction == 0 else -friction * fmax
            sol = np.linalg.solve(A, rhs.T).T
            acc, f = sol[:, :3], sol[:, 3:]
            rel = np.stack([acc[:, 0] - acc[:, 1], acc[:, 2] - acc[:, 0]], 1)
            ok = np.isnan(lam[:, 0])
            for i in range(2):
                if active[i]:
                    ok &= cand[:, i] & (f[:, 1 + i] >= -1e-9)
                else:
                    ok &= ~cand[:, i] | (rel[:, i] >= -1e-9)
            if friction == 0:
                ok &= (np.abs(X[:, V0]) < 1e-12) & (np.abs(f[:, 0]) <= fmax * (1 + 1e-12))
            else:
                moving = np.abs(X[:, V0]) >= 1e-12
                ok &= np.where(moving, np.sign(X[:, V0]) == friction,
                               friction * acc[:, 0] > 0)
            lam[ok] = f[ok]
    if np.isnan(lam).any():
        raise RuntimeError(f"{int(np.isnan(lam[:, 0]).sum())} states without a contact mode")
    return flow(X, U, lam, params)


def falsify(cert: Certificate, params: PusherBlock, n: int, rng: np.random.Generator,
            radius: float, tol: float = 1e-8, modes: tuple[str, ...] = FALSIFY_MODES,
            fractions: tuple[float, ...] = IMPULSE_FRACTIONS,
            max_keep: int = 1000, level: float | None = None,
            region: Region | None = None) -> list[Falsification]:
    """Draw ``n`` states per mode (in ``region`` when given, else the ball of ``radius``)
    and evaluate the true ``dV`` (or the jump of ``V`` over ``fractions`` of the inelastic
    impulse; 1 is the physical inelastic impact)."""
    ctrl = Controller(cert.K, cert.b)
    out = []
    for mode in modes:
        X = sample_states(rng, n, cert, params, radius, mode, level, region)
        U = ctrl(X)
        if mode.startswith("free"):
            lam = np.zeros((len(X), 3))
            if mode != "free-stick":
                lam[:, 0] = -np.sign(X[:, V0]) * params.mu * params.m * params.g
            d = _dV(cert, X, flow(X, U, lam, params))
        elif mode == "contact":
            d = _dV(cert, X, batch_contact_flow(X, U, params))
        else:
            i = int(mode[-1])
            g = impulse_direction(i, params)
            rate = guard_rates(X)[:, i - 1]
            full = -rate / (g[V0] - g[V1] if i == 1 else g[V2] - g[V0])
            V_before = value(cert, X)
            d = np.full(len(X), -np.inf)
            for s in fractions:
                d = np.maximum(d, value(cert, X + (s * full)[:, None] * g) - V_before)
        bad = d > tol
        top = float(d.max()) if len(d) else float("nan")
        out.append(Falsification(mode, len(X), top, X[bad][:max_keep], int(bad.sum())))
    return out


def superposition_residual(cert: Certificate, params: PusherBlock, rng: np.random.Generator,
                           n: int = 10_000) -> float:
    """Largest ``|dV_U - (dV_F + lambda_1 dV_I1 + lambda_2 dV_I2)|`` over random states and
    forces ``lambda_1, lambda_2 >= 0`` (Eq. 6.18-6.21 with Eq. 6.8's sign), relative to the
    size of the terms: ``dV_U`` from the model's vector field with the contact forces,
    ``dV_F``, ``dV_Ii`` the SOS program's polynomials of Eq. (6.27)-(6.30) (sliding right or
    left by the sign of ``pd0``)."""
    X = cert.center + rng.normal(size=(n, 8)) * cert.scale
    lam = np.abs(rng.normal(size=(n, 3))) * params.mu * params.m * params.g
    s = np.where(X[:, V0] >= 0, 1.0, -1.0)
    lam[:, 0] = -s * params.mu * params.m * params.g
    U = Controller(cert.K, cert.b)(X)
    full = _dV(cert, X, flow(X, U, lam, params))
    u = control_polynomials(cert.K, cert.b, cert.scale)
    Z = X / cert.scale
    slide = {c: evaluate(decrease(c, cert.V, u, params, cert.scale), Z)
             for c in ("slide+", "slide-")}
    free = np.where(s > 0, slide["slide+"], slide["slide-"])
    parts = [evaluate(decrease(f"impact{i}", cert.V, u, params, cert.scale), Z) for i in (1, 2)]
    total = free + lam[:, 1] * parts[0] + lam[:, 2] * parts[1]
    size = np.abs(free) + np.abs(lam[:, 1] * parts[0]) + np.abs(lam[:, 2] * parts[1]) + 1.0
    return float(np.max(np.abs(full - total) / size))
