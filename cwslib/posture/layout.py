"""Monomial bookkeeping of the support-region SOS certificate, Eq. (5.48)-(5.50).

:class:`SupportCertificateLayout` fixes the indeterminates ``x = (a_1, ..., a_6[, b])``, the reduced
Gram bases of the multipliers and of the main polynomial, and the sparse maps from Gram
matrices and multiplier coefficients to the coefficients of Eq. (5.48). The SDP
(:mod:`cwslib.posture.certificate`) and the casadi form (:mod:`cwslib.posture.gram`) share it.
"""

from __future__ import annotations

from typing import Any

from cwslib.sos import Monomial, gram_map, monomial_basis, shift_map

__all__ = ["SupportCertificateLayout"]

_IDX_FZ, _IDX_TX, _IDX_TY = 2, 3, 4  # a_3, a_4, a_5 of Eq. (5.46) (0-based wrench indices)


class SupportCertificateLayout:
    """Monomial bookkeeping of the certificate Eq. (5.48)-(5.50), shared by SDP and NLP.

    Indeterminates ``x = (a_1, ..., a_6[, b])``. Write ``u = (a_4, a_5)`` (the torque
    directions of the CoM disc, Eq. 5.45) and ``y`` for the other indeterminates. The SOS
    multipliers ``l2, l3, l4`` are quadratic forms in ``[1, u]`` (3 x 3 Gram matrices), the
    main polynomial of Eq. (5.48) uses the Gram basis ``[1, u, u^2]`` (6 x 6) and the free
    ``l1`` has the monomials of degree <= 2 in ``u`` plus ``y_k``.

    This is what remains of the full quadratic bases ``[1; x]`` (multipliers) and degree <= 2
    (main) once the forced zeros are removed: every quartic term of Eq. (5.48) comes from
    ``l1 (|u|^2 - 1)``; an SOS polynomial's ``y_k^2`` and ``y_k^2 |u|^2`` coefficients must
    both be >= 0 while ``l1`` gives them opposite signs, so they vanish and so do all Gram
    rows of monomials containing ``y`` (which would also make ``M >= delta I`` infeasible).
    The ``y``-linear part of Eq. (5.48) then has to cancel on the circle ``|u| = 1``
    through ``l1``'s ``y_k`` terms: a force / yaw-moment balance with multipliers depending
    on the disturbance direction ``u``. The reduced bases gave the same bounds as the full
    ones (to the solver's tolerance) on flat, non-coplanar and bounded-hand stances. Rows
    are the monomials occurring in some term: ``u^alpha`` (degree <= 4) and ``y_k u^beta``
    (degree <= 2 in ``u``).

    ``degree = d`` generalizes this: multipliers of degree ``2 d`` in ``u`` (Gram basis
    ``u^{<=d}``), main Gram basis ``u^{<=d+1}``, ``l1`` with ``u^{<=2d}`` and
    ``y_k u^{<=2d-2}``. ``d = 1`` (quadratic multipliers, the thesis's choice) is exact to
    the solver's tolerance without bounded contacts; with a bounded hand it was up to 4 %
    below the exact margin, and ``d = 2`` closes most of that gap.

    Parameters
    ----------
    bounded : bool
        Whether bounded contacts exist (Eq. 5.46, with ``b``) or not (Eq. 5.47).
    degree : int
        Half degree ``d`` of the multipliers in ``u``.
    """

    def __init__(self, bounded: bool, degree: int = 1) -> None:
        if degree < 1:
            raise ValueError(f"degree must be >= 1, got {degree}")
        self.bounded = bool(bounded)
        self.degree = int(degree)
        self.nvars = nv = 7 if bounded else 6
        unit = [tuple(int(i == k) for i in range(nv)) for k in range(nv)]
        zero = (0,) * nv
        a4, a5 = unit[_IDX_TX], unit[_IDX_TY]

        def add(x: Monomial, y: Monomial) -> Monomial:
            return tuple(i + j for i, j in zip(x, y, strict=True))

        def u_monomials(deg: int) -> tuple[Monomial, ...]:
            return tuple(
                tuple(i if k == _IDX_TX else j if k == _IDX_TY else 0 for k in range(nv))
                for t in range(deg + 1)
                for i, j in ((t - s, s) for s in range(t + 1))
            )

        y = [unit[k] for k in range(nv) if k not in (_IDX_TX, _IDX_TY)]
        d = self.degree
        self.mult_basis: tuple[Monomial, ...] = u_monomials(d)
        self.mult_monomials = mm = u_monomials(2 * d)
        self.main_basis: tuple[Monomial, ...] = u_monomials(d + 1)
        self.l1_monomials: tuple[Monomial, ...] = u_monomials(2 * d) + tuple(
            add(yk, m) for yk in y for m in u_monomials(2 * d - 2)
        )
        support = {add(x, y) for x in self.main_basis for y in self.main_basis}
        support |= {add(m, u) for m in mm for u in unit}
        support |= {add(m, e) for m in self.l1_monomials for e in (zero, add(a4, a4), add(a5, a5))}
        self.monomials = tuple(m for m in monomial_basis(nv, 2 * d + 2) if m in support)
        index = {m: i for i, m in enumerate(self.monomials)}
        self.index = index
        #: Gram of a multiplier -> its coefficients (on :attr:`mult_monomials`).
        self.G_mult = gram_map(self.mult_basis, {m: i for i, m in enumerate(mm)})
        #: Gram of the main polynomial -> coefficients.
        self.G_main = gram_map(self.main_basis, index)
        #: ``X[k] @ c``: coefficients of ``x_k * l`` for a multiplier ``l`` with coefficients c.
        self.X = [shift_map(mm, unit[k], index) for k in range(nv)]
        #: ``X[k] @ G_mult``: a multiplier Gram times ``x_k``.
        self.XG = [(X @ self.G_mult).tocsr() for X in self.X]
        l1m = self.l1_monomials
        #: ``P @ c``: coefficients of ``l1 * (a_4^2 + a_5^2 - 1)``.
        self.P_norm = (
            shift_map(l1m, add(a4, a4), index)
            + shift_map(l1m, add(a5, a5), index)
            - shift_map(l1m, zero, index)
        ).tocsr()
        self.i_const = index[zero]
        self.i_fz, self.i_tx, self.i_ty = (index[unit[k]] for k in (_IDX_FZ, _IDX_TX, _IDX_TY))
        self.i_b = index[unit[6]] if bounded else None

    @property
    def num_monomials(self) -> int:
        """Number of coefficient-matching equalities."""
        return len(self.monomials)

    @property
    def mult_size(self) -> int:
        """Side of a multiplier Gram matrix."""
        return len(self.mult_basis)

    @property
    def main_size(self) -> int:
        """Side of the main Gram matrix."""
        return len(self.main_basis)

    def target(self, rx: Any, ry: Any, eps: Any) -> list[tuple[int, Any]]:
        """Nonzero coefficients of ``a_3 + a_4 r_y - a_5 r_x [+ b] - eps`` as (row, value)."""
        out = [(self.i_fz, 1.0), (self.i_tx, ry), (self.i_ty, -rx), (self.i_const, -eps)]
        if self.bounded:
            out.append((self.i_b, 1.0))
        return out
