"""The robust bound ``s >= |k_G|_1`` over the CoM region, Eq. (4.17)-(4.19) and (4.35).

``k_G = k_O - m r x rd`` (Eq. 4.13) and ``|k_G|_1 = max_w w . k_G`` over the 8 sign vectors
``w`` of Eq. (4.15), so the bound holds for every CoM ``r`` of the region when
``w . k_O - m w . (r x rd) <= s`` for every ``w`` and every such ``r``. Each family is one
cvxpy constraint over all knots.
"""

from __future__ import annotations

from itertools import product

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from cwslib.geometry import skew

__all__ = ["SIGNS", "cam_polytope_constraints", "cam_ellipsoid_constraints"]

#: The 8 sign vectors omega_i of Eq. (4.15); ``SIGNS[7 - i] == -SIGNS[i]``.
SIGNS = np.array(list(product((1.0, -1.0), repeat=3)))

#: Axis pairs ``(a, b)`` of the components ``(rd x w)_j = w_b rd_a - w_a rd_b``, j = x, y, z.
_PAIRS = ((1, 2), (2, 0), (0, 1))


def per_knot_matrix(coef: NDArray[np.float64]) -> sp.csr_matrix:
    """Block-diagonal sparse matrix of per-knot rows: ``coef[k]`` (R, 3) acts on the k-th
    row of an (N, 3) variable, i.e. on ``vec(x, order="C")``; shape (N R, 3 N)."""
    N, R, _ = coef.shape
    rows = np.broadcast_to(np.arange(N * R).reshape(N, R, 1), coef.shape)
    cols = np.broadcast_to(3 * np.arange(N)[:, None, None] + np.arange(3), coef.shape)
    return sp.csr_matrix((coef.ravel(), (rows.ravel(), cols.ravel())), shape=(N * R, 3 * N))


def _rows(M: sp.csr_matrix, x: cp.Expression, N: int) -> cp.Expression:
    """``M vec(x)`` reshaped to N rows (one per knot)."""
    return cp.reshape(M @ cp.vec(x, order="C"), (N, M.shape[0] // N), order="C")


def cam_polytope_constraints(kO: cp.Variable, rd: cp.Variable, s: cp.Variable,
                             centers: NDArray, half: NDArray, mass: float
                             ) -> list[cp.Constraint]:
    """Eq. (4.19) for the box ``|r - centers[k]| <= half`` (Eq. 4.11), in closed form.

    Eq. (4.19) writes one row per sign ``w`` and box vertex ``v``:
    ``w . kO - m (w x v) . rd <= s`` (64 per knot). The vertex term is linear in ``v``, so its
    maximum over the 8 vertices ``c +- half`` is ``-m (w x c) . rd + m sum_j half_j
    |(rd x w)_j|``, and ``|(rd x w)_j| = |rd_a - w_a w_b rd_b|`` takes 6 values per knot,
    ``|rd_a -+ rd_b|``. With 6 auxiliary variables ``t >= |rd_a -+ rd_b|`` the 64 rows become
    8 rows plus 12: the feasible set in ``(kO, rd, s)`` is exactly that of Eq. (4.19) (any
    ``t`` above the absolute values only loosens a row, ``t`` at them gives the maximum).
    """
    N = len(centers)
    D = np.zeros((3, 6))  # u = rd @ D: column 2j is rd_a - rd_b, column 2j + 1 is rd_a + rd_b
    for j, (a, b) in enumerate(_PAIRS):
        D[[a, b], 2 * j] = (1.0, -1.0)
        D[[a, b], 2 * j + 1] = (1.0, 1.0)
    sigma = np.stack([SIGNS[:, a] * SIGNS[:, b] for a, b in _PAIRS], axis=1)  # (8, 3)
    T = np.zeros((8, 6))  # row i: m half_j on |rd_a - sigma_ij rd_b|
    for j in range(3):
        T[np.arange(8), 2 * j + (sigma[:, j] < 0)] = mass * half[j]
    t = cp.Variable((N, 6), name="cam_abs")
    u = rd @ D
    centre = per_knot_matrix(-mass * np.cross(SIGNS[None, :, :], centers[:, None, :]))
    worst = kO @ SIGNS.T + _rows(centre, rd, N) + t @ T.T  # (N, 8): max over the vertices
    return [t >= u, t >= -u, worst <= s[:, None]]


def cam_ellipsoid_constraints(kO: cp.Variable, rd: cp.Variable, s: cp.Variable,
                              centers: NDArray, semi: NDArray, mass: float
                              ) -> list[cp.Constraint]:
    """Eq. (4.35) for the ellipsoid with semi-axes ``semi`` about ``centers[k]`` (Eq. 4.12):
    ``s - w . kO - m (c x w) . rd >= m |diag(semi) skew(w) rd|``, 8 cones of size 4 per knot.
    """
    N = len(centers)
    lin = per_knot_matrix(mass * np.cross(centers[:, None, :], SIGNS[None, :, :]))
    axis = s[:, None] - kO @ SIGNS.T - _rows(lin, rd, N)  # (N, 8)
    B = np.concatenate([mass * np.diag(semi) @ skew(w) for w in SIGNS])  # (24, 3)
    X = cp.reshape(per_knot_matrix(np.broadcast_to(B, (N, 24, 3))) @ cp.vec(rd, order="C"),
                   (8 * N, 3), order="C")  # row 8 k + i: B_i rd_k
    return [cp.SOC(cp.vec(axis, order="C"), X, axis=1)]
