"""Polynomial operations the chapter-6 certificate needs on top of :mod:`cwslib.sos`:
derivatives, composition with a linear map, change of the state scaling, and fast chunked
evaluation of values and gradients at many states (the sampled falsification)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.sos import Monomial, Polynomial

__all__ = ["variables", "derivative", "compose_linear", "rescale", "evaluate", "gradient",
           "from_monomials", "quadratic_form"]


def variables(scale: ArrayLike) -> list[Polynomial]:
    """``x_j = D_j z_j`` as polynomials in the scaled indeterminates ``z``."""
    D = np.asarray(scale, dtype=float)
    n = len(D)
    return [Polynomial.linear(np.eye(n)[j] * D[j]) for j in range(n)]


def derivative(p: Polynomial, j: int) -> Polynomial:
    """``dp / dz_j``; numeric or decision coefficients (a sparse linear map on them)."""
    rows, cols, vals, mons = [], [], [], []
    index: dict[Monomial, int] = {}
    for k, m in enumerate(p.monomials):
        if m[j] == 0:
            continue
        d = list(m)
        d[j] -= 1
        d = tuple(d)
        if d not in index:
            index[d] = len(mons)
            mons.append(d)
        rows.append(index[d])
        cols.append(k)
        vals.append(float(m[j]))
    if not mons:
        return Polynomial.constant(p.nvars, 0.0)
    M = sp.csr_matrix((vals, (rows, cols)), shape=(len(mons), len(p.monomials)))
    return Polynomial(p.nvars, mons, M @ p.coeffs)


def from_monomials(nvars: int, monomials: Sequence[Monomial], coeffs) -> Polynomial:
    """A polynomial from its monomials and coefficients (numpy or cvxpy)."""
    return Polynomial(nvars, monomials, coeffs)


def compose_linear(p: Polynomial, T: ArrayLike) -> Polynomial:
    """``p(T z)`` for a square matrix ``T`` (the impact map of a quadratic or quartic V)."""
    T = np.asarray(T, dtype=float)
    n = p.nvars
    rows = [Polynomial.linear(T[j]) for j in range(n)]
    images = []
    for m in p.monomials:
        q = Polynomial.constant(n, 1.0)
        for j, e in enumerate(m):
            for _ in range(e):
                q = q * rows[j]
        images.append(q)
    mons = sorted({mm for q in images for mm in q.monomials}, key=lambda m: (sum(m), m))
    index = {m: i for i, m in enumerate(mons)}
    r, c, v = [], [], []
    for k, q in enumerate(images):
        for mm, cc in zip(q.monomials, q.coeffs, strict=True):
            if cc != 0.0:
                r.append(index[mm])
                c.append(k)
                v.append(cc)
    M = sp.csr_matrix((v, (r, c)), shape=(len(mons), len(p.monomials)))
    return Polynomial(n, mons, M @ p.coeffs)


def rescale(p: Polynomial, scale: ArrayLike) -> Polynomial:
    """The numeric ``p(z)`` written in ``x = D z``: coefficient of ``x^e`` is
    ``c_e prod_j D_j^{-e_j}``."""
    D = np.asarray(scale, dtype=float)
    E = np.array(p.monomials, dtype=float)
    return Polynomial(p.nvars, p.monomials, p.coeffs * np.prod(D[None, :] ** (-E), axis=1))


def _monomial_values(X: NDArray[np.float64], monomials: Sequence[Monomial]) -> NDArray:
    out = np.ones((X.shape[0], len(monomials)))
    for k, m in enumerate(monomials):
        for j, e in enumerate(m):
            if e:
                out[:, k] *= X[:, j] if e == 1 else X[:, j] ** e
    return out


def evaluate(p: Polynomial, X: ArrayLike, chunk: int = 100_000) -> NDArray[np.float64]:
    """Values of a numeric polynomial at the rows of ``X`` (N, nvars), in chunks."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    c = np.asarray(p.coeffs, dtype=float)
    return np.concatenate([_monomial_values(X[i:i + chunk], p.monomials) @ c
                           for i in range(0, len(X), chunk)]) if len(X) else np.zeros(0)


def gradient(p: Polynomial, X: ArrayLike, chunk: int = 100_000) -> NDArray[np.float64]:
    """Gradients (N, nvars) of a numeric polynomial at the rows of ``X``."""
    return np.stack([evaluate(derivative(p, j), X, chunk) for j in range(p.nvars)], axis=1)


def quadratic_form(p: Polynomial) -> tuple[NDArray, NDArray, float]:
    """``(S, s, s0)`` with ``p = x^T S x + s^T x + s0`` for a numeric polynomial of degree
    <= 2."""
    n = p.nvars
    S, s, s0 = np.zeros((n, n)), np.zeros(n), 0.0
    for m, c in zip(p.monomials, np.asarray(p.coeffs, dtype=float), strict=True):
        idx = [j for j, e in enumerate(m) for _ in range(e)]
        if len(idx) == 0:
            s0 += c
        elif len(idx) == 1:
            s[idx[0]] += c
        elif len(idx) == 2:
            i, j = idx
            if i == j:
                S[i, i] += c
            else:
                S[i, j] += c / 2
                S[j, i] += c / 2
        elif c != 0.0:
            raise ValueError("polynomial of degree > 2")
    return S, s, s0

