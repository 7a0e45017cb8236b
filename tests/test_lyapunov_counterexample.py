"""The counterexample behind the ``lyapunov.initial_guess_found`` row (issue 22).

The initial Lyapunov function is the LQR cost-to-go ``V0 = sum_i e_i^T P_i e_i`` (Sec. 6.2.3,
Eq. 6.35-6.36). On the impact set of pusher 1 (``phi_1 = p0 - p1 - l = 0``) with ``p1dot = 0``
and ``p0 = p1 + l < 0``, ``dV0/dp1dot = 2 P12 (p1 + l) < 0``; ``V0`` reads neither the block
nor the sensors, so the impact condition Eq. (6.29),
``dV/dpdot . [1/m, -1/m1, 0] + dV/dzeta . [k, 0] <= 0``, evaluates to
``-2 P12 (p1 + l) / m1 > 0``: violated. Scaling the state away from the target makes ``V0``
as large as wanted, so the violating states lie in ``{V0 >= rho}`` for every ``rho``: no level
is feasible, the row's "no" is the formulation's, not a solver failure.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from cwslib.lyapunov.initial import lqr_value
from cwslib.lyapunov.model import P0, P1, P2, V1, PusherBlock, impulse_direction, lqr_controller
from cwslib.lyapunov.polynomials import derivative


def _committed_setup() -> tuple[PusherBlock, dict]:
    cfg = yaml.safe_load(open("conf/lyapunov/config.yaml"))  # PyYAML reads 1.0e4 as text
    num = {k: float(v) for k, v in cfg["model"].items()}
    return PusherBlock(**num), {k: float(v) for k, v in cfg["controller"].items()}


def _impact_state(params: PusherBlock, p1: float) -> np.ndarray:
    """``p1dot = 0``, the block touching pusher 1 (``p0 = p1 + l``), pusher 2 at its target."""
    x = np.zeros(8)
    x[P1], x[P0], x[P2] = p1, p1 + params.l, params.l
    return x


def test_closed_form_counterexample_violates_eq_6_29() -> None:
    params, c = _committed_setup()
    _, P = lqr_controller(params, c["q_pos"], c["q_vel"], c["r"], c["gamma"])
    P12 = float(P[0][0, 1])
    assert P12 > 0.0
    V = lqr_value(P, params, np.ones(8))
    dV = [derivative(V, j) for j in range(8)]
    d1 = impulse_direction(1, params)
    for p1 in (-0.1, -1.0, -10.0):  # p0 = p1 + l < 0
        x = _impact_state(params, p1)
        assert x[P0] < 0 and x[V1] == 0.0
        grad = np.array([float(g(x)) for g in dV])
        # the closed form of the row
        assert grad[V1] == pytest.approx(2.0 * P12 * (p1 + params.l), rel=1e-12)
        assert grad[V1] < 0.0
        # Eq. (6.29): the change of V per unit impulse of pusher 1 must be <= 0; it is > 0
        assert grad @ d1 == pytest.approx(-2.0 * P12 * (p1 + params.l) / params.m1, rel=1e-12)
        assert grad @ d1 > 0.0


def test_counterexample_above_every_level() -> None:
    """``V0`` grows without bound along the violating states: every ``{V0 >= rho}`` holds one."""
    params, c = _committed_setup()
    _, P = lqr_controller(params, c["q_pos"], c["q_vel"], c["r"], c["gamma"])
    V = lqr_value(P, params, np.ones(8))
    values = [float(V(_impact_state(params, p1))) for p1 in (-0.1, -1.0, -10.0, -100.0)]
    assert np.all(np.diff(values) > 0) and values[-1] > 1e4 * values[0]
