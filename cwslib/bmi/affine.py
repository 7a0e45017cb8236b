"""Affine cvxpy expressions as sparse maps ``A x + a`` of the BMI's scalar variables.

A product operand ``u`` (Eq. A.16) is affine in the declared variables; its coefficients in
the global scalar numbering (every declared variable's entries in column-major order, one
block after the other) give the entries ``A_u[r, i] A_v[s, j]`` of ``u_r v_s`` on the
lifted products ``x_i x_j``.
"""

from __future__ import annotations

from collections.abc import Mapping

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

__all__ = [
    "affine_coefficients",
    "affine_from_canonicalization",
    "affine_from_evaluation",
    "rowwise_kron_terms",
]


def affine_from_canonicalization(
    expr: cp.Expression, local2global: Mapping[int, int], nglobal: int
) -> tuple[sp.csr_matrix, NDArray[np.float64]]:
    """``expr`` (flattened column-major) as ``A x + a`` via cvxpy's canonicalization backend.

    Parameters
    ----------
    expr : cvxpy.Expression
        Affine in its variables.
    local2global : mapping of int to int
        Variable id to the global index of its first entry.
    nglobal : int
        Number of global scalar variables (columns of ``A``).

    Returns
    -------
    (A (expr.size, nglobal) CSR, a (expr.size,))
    """
    from cvxpy.cvxcore.python import canonInterface
    from cvxpy.reductions.inverse_data import InverseData

    variables = expr.variables()
    _, offsets, nlocal, _ = InverseData.get_var_offsets(variables)
    m = expr.size
    tensor = canonInterface.get_problem_matrix(
        [expr.canonical_form[0]], nlocal, offsets, {-1: 1}, {-1: 0}, m, None
    )
    tensor = sp.coo_matrix(tensor)
    k = tensor.row.astype(np.int64)  # flat index col * m + row of the (m, nlocal + 1) matrix
    col, row, val = k // m, k % m, tensor.data
    const = col == nlocal
    a = np.zeros(m)
    np.add.at(a, row[const], val[const])
    # local column -> global index
    lmap = np.empty(nlocal, dtype=np.int64)
    for v in variables:
        lmap[offsets[v.id] : offsets[v.id] + v.size] = local2global[v.id] + np.arange(v.size)
    A = sp.csr_matrix(
        (val[~const], (row[~const], lmap[col[~const]])), shape=(m, nglobal), dtype=float
    )
    A.sum_duplicates()
    return A, a


def affine_from_evaluation(
    expr: cp.Expression, local2global: Mapping[int, int], nglobal: int
) -> tuple[sp.csr_matrix, NDArray[np.float64]]:
    """``expr`` as ``A x + a`` by evaluating it at 0 and at unit vectors (public API only).

    Same parameters and result as :func:`affine_from_canonicalization`; the variables'
    values are restored afterwards.
    """
    variables = expr.variables()
    saved = [v.value for v in variables]
    try:
        for v in variables:
            v.save_value(np.zeros(v.shape))
        a = np.ravel(np.asarray(expr.value, dtype=float), order="F").copy()
        rows, cols, vals = [], [], []
        for v in variables:
            for j in range(v.size):
                e = np.zeros(v.size)
                e[j] = 1.0
                v.save_value(e.reshape(v.shape, order="F"))
                d = np.ravel(np.asarray(expr.value, dtype=float), order="F") - a
                nz = np.flatnonzero(d)
                rows.extend(nz.tolist())
                cols.extend([local2global[v.id] + j] * len(nz))
                vals.extend(d[nz].tolist())
            v.save_value(np.zeros(v.shape))
    finally:
        for v, val in zip(variables, saved, strict=True):
            v.save_value(val)  # bypasses validation, restores None too
    A = sp.csr_matrix((vals, (rows, cols)), shape=(expr.size, nglobal), dtype=float)
    return A, a


def affine_coefficients(
    expr: cp.Expression, local2global: Mapping[int, int], nglobal: int
) -> tuple[sp.csr_matrix, NDArray[np.float64]]:
    """``expr`` as ``A x + a``: :func:`affine_from_canonicalization`, else by evaluation.

    The evaluation route (:func:`affine_from_evaluation`) is taken when cvxpy's internals
    changed and the canonicalization route raises. An expression without variables gives
    ``A = 0`` and its value.
    """
    if not local2global:
        return sp.csr_matrix((expr.size, nglobal)), np.ravel(
            np.asarray(expr.value, dtype=float), order="F"
        )
    try:
        return affine_from_canonicalization(expr, local2global, nglobal)
    except Exception:  # cvxpy internals changed: take the public route
        return affine_from_evaluation(expr, local2global, nglobal)


def rowwise_kron_terms(
    A: sp.csr_matrix, B: sp.csr_matrix
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Nonzeros of the row-wise Kronecker (Khatri-Rao) product of ``A`` and ``B``.

    Row ``r`` of ``u * v`` (entrywise, ``u = A x + a``, ``v = B x + b``) has the quadratic
    part ``sum_ij A[r, i] B[r, j] x_i x_j``.

    Returns
    -------
    (rows, i, j, values)
        Flat arrays, one entry per product ``A[r, i] B[r, j]`` of stored nonzeros.
    """
    rows, ii, jj, vals = [], [], [], []
    for r in range(A.shape[0]):
        ia, va = A.indices[A.indptr[r] : A.indptr[r + 1]], A.data[A.indptr[r] : A.indptr[r + 1]]
        ib, vb = B.indices[B.indptr[r] : B.indptr[r + 1]], B.data[B.indptr[r] : B.indptr[r + 1]]
        if len(ia) and len(ib):
            rows.append(np.full(len(ia) * len(ib), r))
            ii.append(np.repeat(ia, len(ib)))
            jj.append(np.tile(ib, len(ia)))
            vals.append(np.outer(va, vb).ravel())
    cat = (lambda xs: np.concatenate(xs)) if rows else (lambda xs: np.zeros(0))
    return cat(rows), cat(ii), cat(jj), cat(vals)
