"""The product graph of a BMI and its lifted PSD blocks ``M_k`` (thesis Eq. A.17-A.21).

The vertices of the product graph are the scalar variables, its edges the products
``x_i x_j`` that appear in the BMI. Each connected component ``I_k`` gets one block
``M_k = [[X_k, x_k], [x_k^T, 1]] >= 0`` (Eq. A.21) instead of one block for all variables;
``x_k`` is tied to the declared variables and ``X_k`` to the lifted product entries by
linear equalities.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.csgraph import connected_components

__all__ = [
    "DeclaredVariable",
    "LiftedProduct",
    "LiftedComponent",
    "scalar_label",
    "product_components",
    "lift_components",
    "tie_products",
]


@dataclass(frozen=True)
class DeclaredVariable:
    """A decision variable of the BMI and the global index of its first scalar entry."""

    var: cp.Variable
    name: str
    offset: int  # first global scalar index; entries are numbered in column-major order


@dataclass(frozen=True)
class LiftedProduct:
    """Lifted variables standing for products ``x_i x_j`` (one per distinct unordered pair)."""

    lifted: cp.Variable
    pairs: NDArray[np.int64]  # (P, 2) global indices, pairs[:, 0] <= pairs[:, 1]


@dataclass(frozen=True)
class LiftedComponent:
    """One connected component ``I_k`` of the product graph and its PSD block (Eq. A.21).

    Attributes
    ----------
    index : int
        Position ``k`` of the component.
    indices : ndarray of int
        Global scalar indices of the component's variables, sorted.
    labels : tuple of str
        Their names, e.g. ``("p[0]", "p[1]", "c[2]")``.
    matrix : cvxpy.Variable
        ``M_k = [[X_k, x_k], [x_k^T, 1]]``, shape ``(n_k + 1, n_k + 1)``.
    direction : cvxpy.Parameter
        ``w_k`` of the linearized objective ``trace(X_k) - 2 w_k^T x_k``, shape ``(n_k,)``.
    """

    index: int
    indices: NDArray[np.int64]
    labels: tuple[str, ...]
    matrix: cp.Variable
    direction: cp.Parameter

    @property
    def size(self) -> int:
        """Number ``n_k`` of scalar variables in the component."""
        return len(self.indices)

    @property
    def block_size(self) -> int:
        """Side ``n_k + 1`` of the PSD block ``M_k``."""
        return len(self.indices) + 1

    def split(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(X_k, x_k)`` from the current value of ``M_k``."""
        m = np.asarray(self.matrix.value, dtype=float)
        n = self.size
        X = 0.5 * (m[:n, :n] + m[:n, :n].T)
        return X, m[:n, n].copy()


def scalar_label(declared: Sequence[DeclaredVariable], g: int) -> str:
    """Name of the global scalar ``g``: ``"x"`` for a scalar, ``"p[1]"`` / ``"R[0,2]"``."""
    for d in reversed(declared):
        if g >= d.offset:
            j = g - d.offset
            if d.var.ndim == 0:
                return d.name
            idx = np.unravel_index(j, d.var.shape, order="F")
            return f"{d.name}[{','.join(str(int(i)) for i in idx)}]"
    raise IndexError(g)


def product_components(products: Sequence[LiftedProduct], nscalar: int) -> list[NDArray[np.int64]]:
    """Scalar indices of each connected component ``I_k`` of the product graph (Eq. A.21).

    Only variables in some product belong to a component; components are ordered by their
    smallest index and their indices sorted.
    """
    if products:
        pairs = np.vstack([p.pairs for p in products])
    else:
        pairs = np.zeros((0, 2), dtype=np.int64)
    adj = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(nscalar, nscalar))
    _, labels = connected_components(adj, directed=False)
    involved = np.unique(pairs)
    comp_labels = list(dict.fromkeys(labels[involved].tolist()))  # by first index
    return [involved[labels[involved] == lab] for lab in comp_labels]


def _positions(
    groups: Sequence[NDArray[np.int64]], nscalar: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Component of every scalar (-1 if none) and its position in that component."""
    comp_of = np.full(nscalar, -1, dtype=np.int64)
    pos = np.full(nscalar, -1, dtype=np.int64)
    for k, idx in enumerate(groups):
        comp_of[idx] = k
        pos[idx] = np.arange(len(idx))
    return comp_of, pos


def lift_components(
    groups: Sequence[NDArray[np.int64]],
    declared: Sequence[DeclaredVariable],
    label: Callable[[int], str],
) -> tuple[list[LiftedComponent], list[cp.Constraint], list[cp.Expression]]:
    """The blocks ``M_k >= 0``, ``M_k[n, n] = 1``, ``x_k`` = the declared entries (Eq. A.21).

    Parameters
    ----------
    groups : sequence of ndarray
        :func:`product_components`.
    declared : sequence of DeclaredVariable
    label : callable
        Name of a global scalar index (:func:`scalar_label`).

    Returns
    -------
    (components, constraints, objective terms)
        The terms are ``trace(X_k) - 2 w_k^T x_k`` with the Parameters ``w_k`` (zero).
    """
    cons: list[cp.Constraint] = []
    obj_terms: list[cp.Expression] = []
    components: list[LiftedComponent] = []
    for k, idx in enumerate(groups):
        n = len(idx)
        pos = np.arange(n)
        M = cp.Variable((n + 1, n + 1), symmetric=True, name=f"M_{k}")
        w = cp.Parameter(n, name=f"w_{k}", value=np.zeros(n))
        cons += [M >> 0, M[n, n] == 1]
        for d in declared:
            mask = (idx >= d.offset) & (idx < d.offset + d.var.size)
            sel = idx[mask]
            if len(sel):
                flat = cp.reshape(d.var, (d.var.size,), order="F")
                cons.append(M[pos[mask], n] == flat[sel - d.offset])
        obj_terms.append(cp.trace(M[:n, :n]) - 2 * (w @ M[:n, n]))
        components.append(LiftedComponent(k, idx, tuple(label(i) for i in idx), M, w))
    return components, cons, obj_terms


def tie_products(
    products: Sequence[LiftedProduct], components: Sequence[LiftedComponent], nscalar: int
) -> list[cp.Constraint]:
    """``lifted = X_k[i, j]``: each lifted product equals its entry of its block ``M_k``.

    A product's pairs may span several components; one equality per component touched.
    """
    comp_of, pos = _positions([c.indices for c in components], nscalar)
    cons: list[cp.Constraint] = []
    for p in products:
        owner = comp_of[p.pairs[:, 0]]
        for k in np.unique(owner):
            sel = np.flatnonzero(owner == k)
            M = components[k].matrix
            cons.append(p.lifted[sel] == M[pos[p.pairs[sel, 0]], pos[p.pairs[sel, 1]]])
    return cons
