"""The Lyapunov conditions of Sec. 6.2.2 as polynomials in the scaled state ``z`` (``x = D z``).

* flow, block sliding right / left (Eq. 6.27 / 6.28): ``dV = grad V . f_s(x)`` with
  ``f_s = [pd, -k zeta, -+mu g, u1/m1, u2/m2]`` and ``u = K y + b``;
* impact of pusher ``i`` (Eq. 6.29 / 6.30, block row of 6.30 from Eq. 6.20):
  ``grad V . g_i`` (infinitesimal, as written) or the finite jump ``V(T_i x) - V(x)`` with
  ``T_i`` the inelastic impact map of a single pusher (a variant);
* the mode domains (guards ``phi_i >= 0``, sensors ``zeta_i >= 0``, sliding direction,
  ``phi_i = 0`` and ``phi_i' <= 0`` on an impact), optionally their pairwise products and a
  bounded region (the ball ``|z - z*|^2 <= R^2`` or a :class:`~cwslib.lyapunov.region.Region`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from cwslib.lyapunov.model import (
    P0,
    P1,
    P2,
    V0,
    V1,
    V2,
    Z1,
    Z2,
    PusherBlock,
    impulse_direction,
    output_matrix,
)
from cwslib.lyapunov.polynomials import compose_linear, derivative, variables
from cwslib.lyapunov.region import Region
from cwslib.sos import Polynomial

__all__ = ["CONDITIONS", "Domain", "control_polynomials", "decrease", "domain",
           "impact_matrix", "physical_constraints", "quadratic_polynomial"]

#: The four dV conditions Algorithm 3 certifies (Eq. 6.27-6.30).
CONDITIONS = ("slide+", "slide-", "impact1", "impact2")


@dataclass
class Domain:
    """Inequalities ``h >= 0`` and equalities ``e = 0`` of a condition's domain."""

    ineq: list[Polynomial]
    eq: list[Polynomial]
    names: list[str]


def control_polynomials(K: NDArray | cp.Expression, b: NDArray | cp.Expression,
                        scale: NDArray) -> list[Polynomial]:
    """``u_i(z) = (K C D z)_i + b_i`` for numeric or decision ``K``, ``b``."""
    C = output_matrix()
    out = []
    for i in range(2):
        if isinstance(K, cp.Expression) or isinstance(b, cp.Expression):
            lin = cp.multiply(K[i, :] @ C, scale)
            coeffs = cp.hstack([cp.reshape(b[i], (1,), order="F"), lin])
        else:
            coeffs = np.concatenate([[b[i]], (K[i] @ C) * scale])
        out.append(Polynomial(8, [(0,) * 8] + [tuple(np.eye(8, dtype=int)[j])
                                               for j in range(8)], coeffs))
    return out


def quadratic_polynomial(S: NDArray | cp.Expression, scale: NDArray) -> Polynomial:
    """``z^T (D S D) z`` for a numeric or decision symmetric ``S`` (in ``x`` units)."""
    n = len(scale)
    mons, rows, cols = [], [], []
    for i in range(n):
        for j in range(i, n):
            e = [0] * n
            e[i] += 1
            e[j] += 1
            mons.append(tuple(e))
            rows.append(i)
            cols.append(j)
    Dz = np.outer(scale, scale)
    factor = np.where(np.array(rows) == np.array(cols), 1.0, 2.0) * Dz[rows, cols]
    if isinstance(S, cp.Expression):
        coeffs = cp.multiply(cp.hstack([S[r, c] for r, c in zip(rows, cols, strict=True)]),
                             factor)
    else:
        coeffs = np.asarray(S)[rows, cols] * factor
    return Polynomial(n, mons, coeffs)


def decrease(name: str, V: Polynomial, u: list[Polynomial], params: PusherBlock,
             scale: NDArray, impact: str = "infinitesimal") -> Polynomial:
    """The polynomial that must be ``<= 0`` on the domain of condition ``name``."""
    D = np.asarray(scale, dtype=float)
    grads = [derivative(V, j) for j in range(8)]
    if name in ("slide+", "slide-"):
        s = 1.0 if name == "slide+" else -1.0
        x = variables(D)
        f = [x[V0], x[V1], x[V2], -params.k * x[Z1], -params.k * x[Z2],
             Polynomial.constant(8, -s * params.friction_acc),
             u[0] * (1.0 / params.m1), u[1] * (1.0 / params.m2)]
        out = Polynomial.constant(8, 0.0)
        for j in range(8):
            out = out + grads[j] * (f[j] * (1.0 / D[j]))
        return out
    i = int(name[-1])
    if impact == "infinitesimal":
        g = impulse_direction(i, params)
        out = Polynomial.constant(8, 0.0)
        for j in np.flatnonzero(g):
            out = out + grads[j] * float(g[j] / D[j])
        return out
    if impact == "jump":
        Tz = np.diag(1.0 / D) @ impact_matrix(i, params) @ np.diag(D)
        return compose_linear(V, Tz) - V
    raise ValueError(f"impact form {impact!r}: 'infinitesimal' or 'jump'")


def impact_matrix(i: int, params: PusherBlock) -> NDArray[np.float64]:
    """``T_i`` with ``x+ = T_i x``: the inelastic impact of pusher ``i`` alone, impulse
    ``Lambda = -phi_i' / (d phi_i' / d Lambda)``."""
    g = impulse_direction(i, params)
    r = np.zeros(8)
    if i == 1:
        r[V0], r[V1] = 1.0, -1.0
    else:
        r[V2], r[V0] = 1.0, -1.0
    return np.eye(8) - np.outer(g, r) / (r @ g)


def domain(name: str, params: PusherBlock, scale: NDArray, products: bool = False,
           region: float | Region | None = None, center: NDArray | None = None,
           use_domains: bool = True) -> Domain:
    """The domain of condition ``name`` (see the module docstring) in ``z``; ``region`` a
    radius (the ball ``|z - z*| <= region``) or a :class:`~cwslib.lyapunov.region.Region`."""
    D = np.asarray(scale, dtype=float)
    x = variables(D)
    ineq, eq, names = [], [], []
    if use_domains:
        ineq += [x[P0] - x[P1] - params.l, x[P2] - x[P0] - params.l, x[Z1], x[Z2]]
        names += ["phi1", "phi2", "zeta1", "zeta2"]
        if name in ("slide+", "slide-"):
            s = 1.0 if name == "slide+" else -1.0
            ineq.append(x[V0] * s)
            names.append("sliding")
        elif name in ("impact1", "impact2"):
            i = int(name[-1])
            rate = x[V0] - x[V1] if i == 1 else x[V2] - x[V0]
            ineq.append(-rate)
            names.append(f"approach{i}")
            eq.append(x[P0] - x[P1] - params.l if i == 1 else x[P2] - x[P0] - params.l)
        if products:
            base = list(ineq)
            for a in range(len(base)):
                for c in range(a + 1, len(base)):
                    ineq.append(base[a] * base[c])
                    names.append(f"{names[a]}*{names[c]}")
    if isinstance(region, Region):
        ineq.append(region.polynomial(D))
        names.append("region")
    elif region is not None:
        zc = np.zeros(8) if center is None else np.asarray(center, float) / D
        ball = Polynomial.constant(8, region ** 2)
        for j in range(8):
            lin = Polynomial.linear(np.eye(8)[j], -zc[j])
            ball = ball - lin * lin
        ineq.append(ball)
        names.append("region")
    return Domain(ineq, eq, names)


def physical_constraints(params: PusherBlock, scale: NDArray) -> list[Polynomial]:
    """``phi_1, phi_2, zeta_1, zeta_2 >= 0`` (in ``z``) and their pairwise products: the
    states the hybrid system can reach."""
    x = variables(np.asarray(scale, dtype=float))
    base = [x[P0] - x[P1] - params.l, x[P2] - x[P0] - params.l, x[Z1], x[Z2]]
    return base + [base[a] * base[c] for a in range(4) for c in range(a + 1, 4)]
