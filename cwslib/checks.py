"""Independent re-computations used to cross-check the double-description results.

Nothing here uses cdd or the H-representation: contact forces are decision variables of
scipy (HiGHS) linear programs, the way a reader would check a number by hand.

- :func:`wrench_in_cws_lp`: is a wrench a non-negative combination of the contact rays
  (plus a point of the bounded polytopes)? Eq. (3.8) directly.
- :func:`support_region_lp`: the static support region (Eq. 5.43) by iterative projection
  (Bretl and Lall 2008): support points in chosen directions, refined until every edge of the
  inner polygon is supported.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog

from cwslib.contacts import Contact
from cwslib.errors import CWSError, UnboundedRegionError
from cwslib.geometry import GRAVITY, force_to_wrench
from cwslib.polygon import order_ccw

__all__ = ["wrench_in_cws_lp", "support_region_lp"]


def _generator_columns(contacts: Sequence[Contact]) -> tuple[NDArray, list[tuple[int, int]]]:
    """Wrench generators as columns, and the column range of every bounded contact."""
    cols, groups, start = [], [], 0
    for c in contacts:
        gen = force_to_wrench(c.position) @ c.edges.T * (c.max_force or 1.0)
        cols.append(gen)
        if c.is_bounded:
            groups.append((start, start + gen.shape[1]))
        start += gen.shape[1]
    return np.hstack(cols), groups


def _bounded_rows(groups: list[tuple[int, int]], n: int) -> tuple[NDArray | None, NDArray | None]:
    if not groups:
        return None, None
    A = np.zeros((len(groups), n))
    for k, (s, e) in enumerate(groups):
        A[k, s:e] = 1.0
    return A, np.ones(len(groups))


def wrench_in_cws_lp(contacts: Sequence[Contact], wrench: ArrayLike, tol: float = 1e-7) -> bool:
    """True when ``wrench`` is in the CWS, by an LP over the edge multipliers (Eq. 3.8)."""
    V, groups = _generator_columns(contacts)
    n = V.shape[1]
    w = np.asarray(wrench, dtype=float).reshape(6)
    scale = max(1.0, float(np.abs(w).max()))
    # min sum(s) s.t. V lam + s_plus - s_minus = w
    A_eq = np.hstack([V, np.eye(6), -np.eye(6)]) / scale
    c = np.concatenate([np.zeros(n), np.ones(12)])
    A_ub, b_ub = _bounded_rows(groups, n)
    if A_ub is not None:
        A_ub = np.hstack([A_ub, np.zeros((len(groups), 12))])
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=w / scale, bounds=(0, None),
                  method="highs")
    if res.status != 0:
        raise CWSError(f"wrench_in_cws_lp: HiGHS status {res.status}: {res.message}")
    return bool(res.fun <= tol)


def _support_point(V, groups, mg, direction) -> NDArray:
    """CoM xy maximizing ``direction . r`` over the static-equilibrium set (one LP)."""
    n = V.shape[1]
    # variables [lam (n), r_x, r_y]; V lam = [0, 0, mg, mg r_y, -mg r_x, 0]
    A_eq = np.hstack([V, np.zeros((6, 2))])
    A_eq[3, n + 1] = -mg
    A_eq[4, n] = mg
    b_eq = np.array([0.0, 0.0, mg, 0.0, 0.0, 0.0])
    A_ub, b_ub = _bounded_rows(groups, n)
    if A_ub is not None:
        A_ub = np.hstack([A_ub, np.zeros((len(groups), 2))])
    c = np.concatenate([np.zeros(n), -np.asarray(direction, dtype=float)])
    bounds = [(0, None)] * n + [(None, None)] * 2
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq / mg, b_eq=b_eq / mg, bounds=bounds,
                  method="highs")
    if res.status == 3:
        raise UnboundedRegionError("support_region_lp: the support region is unbounded")
    if res.status != 0:
        raise CWSError(f"support_region_lp: HiGHS status {res.status}: {res.message}")
    return res.x[n:]


def support_region_lp(
    contacts: Sequence[Contact], mass: float, tol: float = 1e-9, max_iter: int = 500
) -> NDArray[np.float64]:
    """Static support region (Eq. 5.43) by iterative projection with LPs, CCW vertices."""
    V, groups = _generator_columns(contacts)
    mg = mass * float(-GRAVITY[2])
    dirs = [np.array([np.cos(t), np.sin(t)]) for t in (0.0, 2 * np.pi / 3, 4 * np.pi / 3)]
    pts = [_support_point(V, groups, mg, d) for d in dirs]
    poly = order_ccw(np.unique(np.round(pts, 12), axis=0))
    done: set[tuple] = set()
    for _ in range(max_iter):
        grew = False
        for i in range(len(poly)):
            a, b = poly[i], poly[(i + 1) % len(poly)]
            key = (tuple(np.round(a, 10)), tuple(np.round(b, 10)))
            if key in done:
                continue
            edge = b - a
            normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
            p = _support_point(V, groups, mg, normal)
            if normal @ (p - a) > tol:
                poly = order_ccw(np.vstack([poly, p]))
                grew = True
                break
            done.add(key)
        if not grew:
            return poly
    raise CWSError("support_region_lp: iterative projection did not converge")
