"""The initial guess of Sec. 6.2.3: the LQR + force-feedback policy (Eq. 6.35-6.36), its
cost-to-go as ``V0`` and the level ``rho`` by bisection; plus the state scaling."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from cwslib.lyapunov.model import P1, P2, V1, V2, PusherBlock, lqr_controller, target_state
from cwslib.lyapunov.polynomials import variables
from cwslib.lyapunov.program import Certificate
from cwslib.sos import Polynomial

__all__ = ["lqr_value", "initial_certificate"]


def lqr_value(P: NDArray[np.float64], params: PusherBlock, scale: NDArray) -> Polynomial:
    """``V0 = sum_i e_i^T P_i e_i``, ``e_1 = [p1 + l, pd1]``, ``e_2 = [p2 - l, pd2]``: the
    LQR cost-to-go of the two pushers, as a polynomial in ``z`` (``x = D z``)."""
    x = variables(scale)
    V = Polynomial.constant(8, 0.0)
    for i, (p, v, target) in enumerate(((P1, V1, -params.l), (P2, V2, params.l))):
        e = [x[p] + (-target), x[v]]
        for a in range(2):
            for c in range(2):
                V = V + (e[a] * e[c]) * float(P[i][a, c])
    return V


def initial_certificate(params: PusherBlock, q_pos: float, q_vel: float, r: float,
                        gamma: float, scale: NDArray | None = None) -> Certificate:
    """The controller of Eq. (6.35)-(6.36) and ``V0`` (``rho`` still to be found)."""
    ctrl, P = lqr_controller(params, q_pos, q_vel, r, gamma)
    D = np.ones(8) if scale is None else np.asarray(scale, dtype=float)
    return Certificate(lqr_value(P, params, D), ctrl.K, ctrl.b, float("nan"), D,
                       target_state(params))
