"""SOS certificate of the contact wrench set margin, Eq. (5.19) with ``l0 = 1``.

In a normalized wrench frame (:class:`NormalizedFrame`: moments about the disturbance point,
forces divided by ``m g``) the margin of the contact wrench ``w`` is at least ``eps m g`` when

    a^T w + b - eps - l1 (a^T S a - 1) - sum_r l2_r (a^T v_r) - l3 b
        - sum_j l4_j (a^T vbar_j + b)                        is SOS          (Eq. 5.19a)

with ``l2, l3, l4`` SOS (Eq. 5.19c) and ``l1`` free, all quadratic; ``v_r`` are the wrench rays
of the unbounded contacts (Eq. 5.11), ``vbar_j`` the nonzero vertices of the Minkowski sum of
the bounded contacts' polytopes (Eq. 5.12) and ``S = T Q_w^-1 T^T`` (Eq. 5.18). ``l0 = 1``
makes the condition linear in ``eps`` (the library's :func:`cwslib.sos_cws_margin_lower_bound`
does the same first step). Indeterminates ``x = (a_1..a_6, b)`` (``b`` only with bounded
contacts).

Exact reductions of the Gram bases (facial reduction, no loss of bound; the force parts of the
unbounded rays lie in an open half-space, as for feet on the ground):

* the main polynomial has no ``b^4`` term, so ``b^2`` leaves its Gram basis; then its ``b^3``
  coefficient ``-(l3_bb + sum_j l4_j,bb)`` must vanish, so ``l3`` and ``l4`` lose ``b``;
* its ``b^2`` coefficient is ``l1_bb`` (the Gram entry ``M_b,b >= 0``) while its
  ``b^2 a_k^2`` coefficients are ``-l1_bb S_kk`` (the entries ``M_ba_k,ba_k >= 0``): all vanish,
  so the main Gram basis has no ``b`` at all; then the ``b^2 a`` coefficients
  ``-sum_r l2_r,bb v_r`` vanish, so ``l2`` loses ``b`` too;
* the ``b``-part of the identity then reads ``l3 + sum_j l4_j = 1 + m - m a^T S a`` with
  ``l1 = l1(a) + m b``: only the constant ``m`` of ``l1``'s ``b`` terms can be nonzero.

So every multiplier is a quadratic in ``[1, a]`` (7 x 7 Gram), the main Gram basis is the
monomials of degree <= 2 in ``a`` (28 x 28) and ``l1`` has the monomials of degree <= 2 in
``a`` plus ``b``; the coefficient rows that contain ``b`` stay as linear equalities.

:class:`CertificateLayout` holds the monomials and the sparse coefficient maps,
:func:`certificate_sdp` solves the certificate at fixed data (cvxpy + Clarabel, phase 2 of
Sec. 5.5.2) and :class:`CasadiCertificate` writes the same identity as casadi equalities with
every Gram ``M = N N^T`` (Eq. 5.21) for the trajectory NLP.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.geometry import skew
from cwslib.sos import Monomial, gram_map, monomial_basis, shift_map

__all__ = [
    "NormalizedFrame",
    "CertificateLayout",
    "KnotWrenchData",
    "GramCertificate",
    "minkowski_vertex_index",
    "minkowski_vertices",
]


@dataclass(frozen=True)
class NormalizedFrame:
    """Wrench coordinates of one knot: moments about ``origin``, forces over ``force``,
    moments over ``force * length``.

    With ``origin`` the disturbance point ``p_w`` the disturbance transform ``T(p_w, I)`` is
    the identity there, and the certificate's ``eps`` is the margin over ``force`` (``m g``).
    """

    origin: NDArray[np.float64]
    force: float
    length: float = 1.0

    def wrench(self, w: ArrayLike) -> NDArray[np.float64]:
        """A world wrench ``[f; tau about 0]`` in this frame."""
        w = np.asarray(w, dtype=float).reshape(6)
        tau = w[3:] - np.cross(self.origin, w[:3])
        return np.concatenate([w[:3], tau / self.length]) / self.force

    def metric(self, Q_w: ArrayLike | None = None) -> NDArray[np.float64]:
        """``S`` of Eq. (5.18) in this frame, scaled by ``force^2`` (so ``eps`` is in units of
        ``force``): ``D Q_w^-1 D`` with ``D = diag(I, I / length)``."""
        Q = np.eye(6) if Q_w is None else np.asarray(Q_w, dtype=float)
        D = np.diag([1.0] * 3 + [1.0 / self.length] * 3)
        return D @ np.linalg.inv(Q) @ D

    def rays(self, position: ArrayLike, edges: ArrayLike) -> NDArray[np.float64]:
        """Wrench rays ``[e; (p - o) / L x e]`` of a contact point's unit edges (rows)."""
        E = np.asarray(edges, dtype=float).reshape(-1, 3)
        p = (np.asarray(position, dtype=float).reshape(3) - self.origin) / self.length
        return np.hstack([E, E @ skew(p).T])


def _add(a: Monomial, b: Monomial) -> Monomial:
    return tuple(x + y for x, y in zip(a, b, strict=True))


class CertificateLayout:
    """Monomials and sparse coefficient maps of Eq. (5.19) with ``l0 = 1`` (reduced bases).

    Parameters
    ----------
    bounded : bool
        Whether some contact is bounded (indeterminate ``b``, multipliers ``l3``, ``l4``).
    reduced : bool
        The exact reduced bases above (default); ``False`` keeps the full quadratic bases
        ``[1, a, b]`` and degree <= 2 in ``(a, b)`` (Eq. 5.19 as written, for checks).

    Attributes
    ----------
    nvars : int
        6 or 7 indeterminates.
    ray_basis, bnd_basis, main_basis : tuple of Monomial
        Gram bases of ``l2`` and of ``l3``/``l4`` (both ``[1, a]``) and of the main
        polynomial (degree <= 2 in ``a``).
    l1_monomials : tuple of Monomial
        The free multiplier's monomials (degree <= 2 in ``a``, and ``b``).
    monomials : tuple of Monomial
        Rows of the coefficient-matching equalities.
    """

    def __init__(self, bounded: bool, reduced: bool = True) -> None:
        self.bounded = bool(bounded)
        self.reduced = bool(reduced)
        self.nvars = nv = 7 if bounded else 6
        unit = [tuple(int(i == k) for i in range(nv)) for k in range(nv)]
        self._unit = unit
        zero = (0,) * nv
        lin_a = [zero] + unit[:6]
        self.ray_basis: tuple[Monomial, ...] = tuple(lin_a)
        self.bnd_basis: tuple[Monomial, ...] = tuple(lin_a)
        in_a = [m for m in monomial_basis(nv, 2) if nv == 6 or m[6] == 0]
        self.main_basis: tuple[Monomial, ...] = tuple(in_a)
        self.l1_monomials: tuple[Monomial, ...] = tuple(in_a + unit[6:7])
        if not reduced:
            self.ray_basis = self.bnd_basis = tuple(lin_a + unit[6:])
            self.main_basis = self.l1_monomials = monomial_basis(nv, 2)
        ray_mons = self._products(self.ray_basis)
        bnd_mons = self._products(self.bnd_basis)
        support = set(self._products(self.main_basis))
        for mons in (ray_mons, bnd_mons):
            support |= {_add(m, u) for m in mons for u in unit}
        quad = [_add(unit[i], unit[j]) for i in range(6) for j in range(i, 6)]
        support |= {_add(m, e) for m in self.l1_monomials for e in [zero, *quad]}
        self.monomials = tuple(m for m in monomial_basis(nv, 4) if m in support)
        self.index = index = {m: i for i, m in enumerate(self.monomials)}
        self.G_main = gram_map(self.main_basis, index)
        self.XG_ray = self._shifted_grams(self.ray_basis, ray_mons)
        self.XG_bnd = self._shifted_grams(self.bnd_basis, bnd_mons) if bounded else []
        self._l1_shift = {e: shift_map(self.l1_monomials, e, index) for e in [zero, *quad]}
        self._quad = quad
        self.i_const = index[zero]
        self.i_a = [index[unit[k]] for k in range(6)]
        self.i_b = index[unit[6]] if bounded else None

    @staticmethod
    def _products(basis: Sequence[Monomial]) -> tuple[Monomial, ...]:
        return tuple(sorted({_add(x, y) for x in basis for y in basis}))

    def _shifted_grams(self, basis: Sequence[Monomial], mons: Sequence[Monomial]) -> list:
        """``XG[k] @ vec(L)``: coefficients of ``x_k * (m^T L m)``, one map per ``x_k``."""
        G = gram_map(basis, {m: i for i, m in enumerate(mons)})
        return [(shift_map(mons, u, self.index) @ G).tocsr() for u in self._unit]

    @property
    def num_monomials(self) -> int:
        """Number of coefficient-matching equalities."""
        return len(self.monomials)

    def l1_map(self, S: NDArray[np.float64]) -> sp.csr_matrix:
        """``P @ c``: coefficients of ``l1 (a^T S a - 1)`` for ``l1`` with coefficients ``c``."""
        P = -self._l1_shift[(0,) * self.nvars]
        k = 0
        for i in range(6):
            for j in range(i, 6):
                s = S[i, i] if i == j else S[i, j] + S[j, i]
                if s != 0.0:
                    P = P + s * self._l1_shift[self._quad[k]]
                k += 1
        return P.tocsr()

    def target(self, w: ArrayLike) -> NDArray[np.float64]:
        """Coefficients of ``a^T w [+ b]`` (the ``- eps`` term is at :attr:`i_const`)."""
        t = np.zeros(self.num_monomials)
        t[self.i_a] = np.asarray(w, dtype=float).reshape(6)
        if self.bounded:
            t[self.i_b] = 1.0
        return t


@dataclass
class KnotWrenchData:
    """Numeric data of the certificate at one knot, in its :class:`NormalizedFrame`.

    Attributes
    ----------
    wrench : ndarray, shape (6,)
        Normalized contact wrench.
    rays : ndarray, shape (R, 6)
        Rays of the unbounded contacts.
    hand_rays : list of ndarray, shape (E_h, 6)
        Per bounded contact, the rays of its edges times ``max_force / force``.
    S : ndarray, shape (6, 6)
        Normalized metric of Eq. (5.18).
    """

    wrench: NDArray[np.float64]
    rays: NDArray[np.float64]
    hand_rays: list[NDArray[np.float64]]
    S: NDArray[np.float64]

    @property
    def vertices(self) -> NDArray[np.float64]:
        """Nonzero Minkowski-sum vertices of the bounded polytopes (Eq. 5.12), in the order of
        :func:`minkowski_vertex_index`."""
        return minkowski_vertices(self.hand_rays)


def minkowski_vertex_index(edge_counts: Sequence[int]) -> list[tuple[int, ...]]:
    """Vertex ``j`` picks ``idx[h]`` from bounded contact ``h`` (0 = its zero vertex, ``k``
    its edge ``k - 1``); the all-zero combination is left out."""
    grids = np.meshgrid(*[np.arange(n + 1) for n in edge_counts], indexing="ij")
    idx = np.stack([g.reshape(-1) for g in grids], axis=1) if grids else np.zeros((1, 0), int)
    return [tuple(int(v) for v in row) for row in idx[1:]]


def minkowski_vertices(hand_rays: Sequence[NDArray]) -> NDArray[np.float64]:
    """Sums of one vertex (zero or a scaled edge) per bounded contact, shape (V, 6)."""
    if not hand_rays:
        return np.zeros((0, 6))
    out = []
    for combo in minkowski_vertex_index([len(h) for h in hand_rays]):
        v = np.zeros(6)
        for h, k in enumerate(combo):
            if k:
                v = v + hand_rays[h][k - 1]
        out.append(v)
    return np.array(out)


@dataclass
class GramCertificate:
    """A solution of the certificate: ``eps`` (over ``m g``), ``l1`` and the Gram matrices.

    ``grams`` keys: ``"l2_<r>"`` per ray, ``"l3"``, ``"l4_<j>"`` per vertex, ``"main"``.
    """

    eps: float
    l1: NDArray[np.float64]
    grams: dict[str, NDArray[np.float64]] = field(repr=False)
    status: str = ""
    solve_time_s: float = 0.0
