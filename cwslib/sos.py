"""Polynomials in indeterminates, monomial bases and Gram-matrix SOS constraints on cvxpy.

A small, vectorized toolbox (thesis appendix A.2, Eq. A.12-A.14): a :class:`Polynomial` holds
a tuple of monomials (exponent tuples) and a coefficient vector that is either a numpy array
or a cvxpy affine expression. Products are only formed between a decision polynomial and a
numeric one, so every coefficient stays affine in the decision variables; each product is a
single sparse matrix times a coefficient vector (no per-monomial cvxpy expressions).

:class:`SOSProgram` creates SOS and free polynomials and turns ``p is SOS`` into
``p = m(x)^T M m(x)``, ``M >= 0`` (Eq. A.12) with one vectorized equality per polynomial.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.solvers import solve_sdp

__all__ = [
    "Monomial",
    "monomial_basis",
    "gram_map",
    "shift_map",
    "Polynomial",
    "SOSProgram",
    "solve_sdp",
]

Monomial = tuple[int, ...]


@lru_cache(maxsize=128)
def monomial_basis(nvars: int, degree: int, min_degree: int = 0) -> tuple[Monomial, ...]:
    """All monomials of ``nvars`` variables with total degree in ``[min_degree, degree]``.

    Graded order, the vector ``v(x)`` of Eq. (A.13): 1, x_1, ..., x_n, x_1^2, x_1 x_2, ...
    """
    out: list[Monomial] = []
    for d in range(min_degree, degree + 1):
        for combo in itertools.combinations_with_replacement(range(nvars), d):
            e = [0] * nvars
            for i in combo:
                e[i] += 1
            out.append(tuple(e))
    return tuple(out)


def _add_monomials(a: Monomial, b: Monomial) -> Monomial:
    return tuple(x + y for x, y in zip(a, b, strict=True))


def _sort_key(m: Monomial) -> tuple:
    return (sum(m), tuple(-e for e in m))


def _embedding(src: Sequence[Monomial], dst_index: dict[Monomial, int]) -> sp.csr_matrix:
    rows = [dst_index[m] for m in src]
    shape = (len(dst_index), len(src))
    return sp.csr_matrix((np.ones(len(src)), (rows, range(len(src)))), shape=shape)


class Polynomial:
    """A polynomial ``sum_k c_k x^{alpha_k}`` in ``nvars`` indeterminates.

    Parameters
    ----------
    nvars : int
    monomials : sequence of tuple of int
        Distinct exponent tuples.
    coeffs : ndarray or cvxpy Expression, shape (len(monomials),)
    """

    __array_priority__ = 100  # so numpy scalars defer to Polynomial.__rmul__

    def __init__(
        self, nvars: int, monomials: Sequence[Monomial], coeffs: NDArray | cp.Expression
    ) -> None:
        self.nvars = nvars
        self.monomials = tuple(tuple(int(e) for e in m) for m in monomials)
        if any(len(m) != nvars for m in self.monomials):
            raise ValueError("every monomial needs one exponent per indeterminate")
        self.coeffs = coeffs if isinstance(coeffs, cp.Expression) else np.asarray(coeffs, float)
        if self.coeffs.shape != (len(self.monomials),):
            raise ValueError(f"coeffs shape {self.coeffs.shape} != ({len(self.monomials)},)")

    # ----- constructors -------------------------------------------------------------
    @classmethod
    def constant(cls, nvars: int, c: float) -> Polynomial:
        """The constant polynomial ``c``."""
        return cls(nvars, [(0,) * nvars], np.array([float(c)]))

    @classmethod
    def linear(cls, c: ArrayLike, c0: float = 0.0) -> Polynomial:
        """``c^T x + c0``."""
        c = np.asarray(c, dtype=float).reshape(-1)
        n = len(c)
        return cls(n, monomial_basis(n, 1), np.concatenate([[c0], c]))

    @classmethod
    def quadratic(cls, Q: ArrayLike, c: ArrayLike | None = None, c0: float = 0.0) -> Polynomial:
        """``x^T Q x + c^T x + c0``."""
        Q = np.asarray(Q, dtype=float)
        n = Q.shape[0]
        c = np.zeros(n) if c is None else np.asarray(c, dtype=float)
        mons = monomial_basis(n, 2)
        coeffs = np.zeros(len(mons))
        coeffs[0] = c0
        coeffs[1 : n + 1] = c
        for k, m in enumerate(mons[n + 1 :], start=n + 1):
            idx = [i for i, e in enumerate(m) for _ in range(e)]
            i, j = idx
            coeffs[k] = Q[i, i] if i == j else Q[i, j] + Q[j, i]
        return cls(n, mons, coeffs)

    # ----- properties ---------------------------------------------------------------
    @property
    def is_numeric(self) -> bool:
        """True when the coefficients are numbers, not cvxpy expressions."""
        return not isinstance(self.coeffs, cp.Expression)

    @property
    def degree(self) -> int:
        """Largest total degree among the monomials."""
        return max(sum(m) for m in self.monomials)

    def value(self) -> Polynomial:
        """A numeric copy with the decision variables' current values."""
        if self.is_numeric:
            return self
        return Polynomial(self.nvars, self.monomials, np.asarray(self.coeffs.value).reshape(-1))

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Evaluate a numeric polynomial at points ``x`` (shape (nvars,) or (N, nvars))."""
        if not self.is_numeric:
            raise TypeError("evaluate polynomial.value() after solving")
        X = np.atleast_2d(np.asarray(x, dtype=float))
        E = np.array(self.monomials)
        vals = np.prod(X[:, None, :] ** E[None, :, :], axis=2) @ self.coeffs
        return vals if np.ndim(x) > 1 else vals[0]

    # ----- arithmetic ---------------------------------------------------------------
    def _check(self, other: Polynomial) -> None:
        if other.nvars != self.nvars:
            raise ValueError(f"polynomials in {self.nvars} and {other.nvars} indeterminates")

    def __add__(self, other: Polynomial | float) -> Polynomial:
        if not isinstance(other, Polynomial):
            other = Polynomial.constant(self.nvars, float(other))
        self._check(other)
        mons = sorted(set(self.monomials) | set(other.monomials), key=_sort_key)
        index = {m: i for i, m in enumerate(mons)}
        E1 = _embedding(self.monomials, index)
        E2 = _embedding(other.monomials, index)
        return Polynomial(self.nvars, mons, E1 @ self.coeffs + E2 @ other.coeffs)

    __radd__ = __add__

    def __neg__(self) -> Polynomial:
        return Polynomial(self.nvars, self.monomials, -self.coeffs)

    def __sub__(self, other: Polynomial | float) -> Polynomial:
        return self + (-other)

    def __rsub__(self, other: float) -> Polynomial:
        return (-self) + other

    def __mul__(self, other: Polynomial | float | cp.Expression) -> Polynomial:
        if not isinstance(other, Polynomial):
            # a number, or a cvxpy scalar (Parameter) times the coefficients
            return Polynomial(self.nvars, self.monomials, self.coeffs * other)
        self._check(other)
        if not (self.is_numeric or other.is_numeric):
            raise TypeError("the product of two decision polynomials is not affine")
        dec, num = (other, self) if self.is_numeric else (self, other)
        pairs = [
            (_add_monomials(md, mn), i, cn)
            for i, md in enumerate(dec.monomials)
            for mn, cn in zip(num.monomials, num.coeffs, strict=True)
            if cn != 0.0
        ]
        mons = sorted({m for m, _, _ in pairs}, key=_sort_key)
        if not mons:
            return Polynomial.constant(self.nvars, 0.0)
        index = {m: i for i, m in enumerate(mons)}
        rows = [index[m] for m, _, _ in pairs]
        cols = [i for _, i, _ in pairs]
        vals = [c for _, _, c in pairs]
        M = sp.csr_matrix((vals, (rows, cols)), shape=(len(mons), len(dec.monomials)))
        return Polynomial(self.nvars, mons, M @ dec.coeffs)

    __rmul__ = __mul__

    def __repr__(self) -> str:
        kind = "numeric" if self.is_numeric else "decision"
        return f"Polynomial(nvars={self.nvars}, terms={len(self.monomials)}, {kind})"


def gram_map(basis: Sequence[Monomial], index: Mapping[Monomial, int]) -> sp.csr_matrix:
    """Sparse map from ``vec(M)`` (column-major) to the coefficients of ``m^T M m``.

    The Gram form of an SOS polynomial (Eq. A.12): entry ``(i, j)`` of ``M`` adds to the
    coefficient of the monomial ``m_i m_j``.

    Parameters
    ----------
    basis : sequence of Monomial
        The Gram basis ``m``.
    index : mapping of Monomial to int
        Row of each monomial that ``m_i m_j`` can be (every product must be a key).

    Returns
    -------
    scipy.sparse.csr_matrix, shape (len(index), len(basis) ** 2)
    """
    n = len(basis)
    rows = [index[_add_monomials(basis[i], basis[j])] for j in range(n) for i in range(n)]
    return sp.csr_matrix((np.ones(n * n), (rows, range(n * n))), shape=(len(index), n * n))


def shift_map(src: Sequence[Monomial], e: Monomial, index: Mapping[Monomial, int]
              ) -> sp.csr_matrix:
    """Sparse map from coefficients on ``src`` to those of ``x^e`` times that polynomial.

    Parameters
    ----------
    src : sequence of Monomial
        Monomials of the polynomial's coefficient vector.
    e : Monomial
        Exponent of the monomial factor ``x^e``.
    index : mapping of Monomial to int
        Row of each shifted monomial (every ``m + e`` must be a key).

    Returns
    -------
    scipy.sparse.csr_matrix, shape (len(index), len(src))
    """
    rows = [index[_add_monomials(m, e)] for m in src]
    return sp.csr_matrix((np.ones(len(src)), (rows, range(len(src)))),
                         shape=(len(index), len(src)))


class SOSProgram:
    """Collects SOS constraints on polynomials in ``nvars`` indeterminates for cvxpy.

    Examples
    --------
    >>> prog = SOSProgram(1)
    >>> x = Polynomial.linear([1.0])
    >>> c = cp.Variable()
    >>> prog.add_sos(x * x - 2.0 * x + c * Polynomial.constant(1, 1.0))  # doctest: +SKIP
    """

    def __init__(self, nvars: int) -> None:
        self.nvars = nvars
        self.constraints: list[cp.Constraint] = []
        self.grams: dict[str, cp.Variable] = {}

    def _name(self, name: str | None) -> str:
        name = name or f"gram{len(self.grams)}"
        if name in self.grams:
            raise ValueError(f"duplicate Gram matrix name {name!r}")
        return name

    def sos_polynomial(self, degree: int, name: str | None = None) -> Polynomial:
        """A new SOS polynomial of even ``degree``: ``m^T M m`` with ``M >= 0`` (Eq. A.12)."""
        if degree % 2:
            raise ValueError("an SOS polynomial has even degree")
        basis = monomial_basis(self.nvars, degree // 2)
        mons = monomial_basis(self.nvars, degree)
        index = {m: i for i, m in enumerate(mons)}
        M = cp.Variable((len(basis), len(basis)), PSD=True)
        self.grams[self._name(name)] = M
        return Polynomial(self.nvars, mons, gram_map(basis, index) @ cp.vec(M, order="F"))

    def free_polynomial(self, degree: int) -> Polynomial:
        """A new polynomial of ``degree`` with free coefficients."""
        mons = monomial_basis(self.nvars, degree)
        return Polynomial(self.nvars, mons, cp.Variable(len(mons)))

    def add_sos(
        self, p: Polynomial, name: str | None = None, exclude: Iterable[Monomial] = ()
    ) -> cp.Variable:
        """Constrain ``p`` to be SOS: ``p = m^T M m``, ``M >= 0`` with ``m`` the monomials of
        degree up to ``deg(p) / 2``, less ``exclude`` (a facial reduction: leave out a
        monomial ``m_k`` only when ``m_k^2`` cannot appear in ``p`` with a positive
        coefficient, so ``M_kk = 0`` at every SOS decomposition). Returns the Gram matrix."""
        if p.nvars != self.nvars:
            raise ValueError(f"polynomial in {p.nvars} indeterminates, program has {self.nvars}")
        half = (p.degree + 1) // 2
        drop = set(exclude)
        basis = tuple(m for m in monomial_basis(self.nvars, half) if m not in drop)
        mons = monomial_basis(self.nvars, 2 * half)
        index = {m: i for i, m in enumerate(mons)}
        missing = [m for m in p.monomials if m not in index]
        if missing:
            raise ValueError(f"monomials {missing[:3]} cannot appear in an SOS polynomial")
        M = cp.Variable((len(basis), len(basis)), PSD=True)
        self.grams[self._name(name)] = M
        E = _embedding(p.monomials, index)
        self.constraints.append(E @ p.coeffs == gram_map(basis, index) @ cp.vec(M, order="F"))
        return M

    def add_constraints(self, constraints: Iterable[cp.Constraint]) -> None:
        """Append extra cvxpy constraints (e.g. bounds on decision variables)."""
        self.constraints.extend(constraints)
