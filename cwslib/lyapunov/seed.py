"""A Lyapunov candidate fitted to simulated runs (issue 25, approach 4), to be certified by
the SOS programs of :mod:`cwslib.lyapunov.program` with ``V`` fixed.

:func:`fit_to_runs` solves one SDP for a quadratic ``V(z) = z^T S z + s^T z + s_0`` (scaled
state, ``S >= eps I``) that

* does not increase between consecutive samples of the runs (soft: slacks, weighted), across
  impacts too (the event-driven runs jump there);
* is at least 1 on every physical state outside the region (``V - 1 + t r - sum_k s_k h_k``
  SOS, ``t, s_k >= 0``: the region sealed at level 1, Eq. 6.10's set kept inside it);
* is nonnegative (SOS) and as small as possible (``gamma``) at the runs' final states and at
  the grasp ``x*``.

A ``gamma < 1`` leaves room for a level ``rho`` in ``(gamma, 1)``; the SOS conditions then
decide whether one holds (:func:`cwslib.lyapunov.program.bisect_rho`).
"""

from __future__ import annotations

from collections.abc import Sequence

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from cwslib.lyapunov.conditions import physical_constraints
from cwslib.lyapunov.model import PusherBlock
from cwslib.lyapunov.region import Region
from cwslib.lyapunov.simulate import Trajectory
from cwslib.sos import Polynomial, SOSProgram, monomial_basis, solve_sdp

__all__ = ["features", "fit_to_runs"]


def features(Z: NDArray) -> NDArray[np.float64]:
    """The values of the monomials of :func:`~cwslib.sos.monomial_basis` ``(8, 2)`` at the
    rows of ``Z`` (N, 8): ``V(z) = features(z) @ theta``."""
    Z = np.atleast_2d(np.asarray(Z, dtype=float))
    cols = []
    for m in monomial_basis(Z.shape[1], 2):
        col = np.ones(len(Z))
        for j, e in enumerate(m):
            if e:
                col = col * Z[:, j] ** e
        cols.append(col)
    return np.stack(cols, axis=1)


def fit_to_runs(runs: Sequence[Trajectory], scale: NDArray, center: NDArray, region: Region,
                params: PusherBlock, eps: float = 1.0e-3, weight: float = 100.0
                ) -> tuple[Polynomial | None, float, float, str]:
    """The fitted ``V`` (in ``z = x / D``; None unless the SDP is optimal or
    ``optimal_inaccurate``: only a candidate, the SOS programs decide), ``gamma`` (the
    largest ``V`` at the final states and ``x*``), the total slack of the decrease along the
    runs (0: ``V`` never increases between samples) and the SDP status."""
    D = np.asarray(scale, dtype=float)
    basis = monomial_basis(8, 2)
    theta = cp.Variable(len(basis))
    before = np.concatenate([r.x[:-1] for r in runs]) / D
    after = np.concatenate([r.x[1:] for r in runs]) / D
    ends = np.stack([r.x[-1] for r in runs] + [np.asarray(center, float)]) / D
    dF = features(after) - features(before)
    norm = np.linalg.norm(dF, axis=1) + 1e-12
    slack = cp.Variable(len(dF), nonneg=True)
    gamma = cp.Variable()
    V = Polynomial(8, basis, theta)
    prog = SOSProgram(8)
    expr = V + Polynomial.constant(8, -1.0) + region.polynomial(D) * cp.Variable(nonneg=True)
    hs = physical_constraints(params, D)
    sk = cp.Variable(len(hs), nonneg=True)
    for k, h in enumerate(hs):
        expr = expr - h * sk[k]
    prog.add_sos(expr, name="seal")
    prog.add_sos(V, name="nonnegative")          # V >= 0: gamma measures the final states
    quad = [k for k, m in enumerate(basis) if sum(m) == 2]
    S = cp.Variable((8, 8), symmetric=True)
    cons = list(prog.constraints)
    for k in quad:
        idx = [j for j, e in enumerate(basis[k]) for _ in range(e)]
        i, j = idx
        cons.append(theta[k] == (S[i, i] if i == j else 2 * S[i, j]))
    cons += [S - eps * np.eye(8) >> 0, (dF / norm[:, None]) @ theta <= slack,
             features(ends) @ theta <= gamma]
    problem = cp.Problem(cp.Minimize(gamma + weight * cp.sum(slack) / len(dF)), cons)
    status, _ = solve_sdp(problem)
    if status not in ("optimal", "optimal_inaccurate"):   # a candidate: certified later
        return None, float("nan"), float("nan"), status
    return (Polynomial(8, basis, np.asarray(theta.value, dtype=float)), float(gamma.value),
            float(np.sum(slack.value)), status)
