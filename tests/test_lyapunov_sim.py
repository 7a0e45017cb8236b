"""The chapter-6 hybrid simulators against closed forms (free pusher under LQR, a block sliding
to rest, momentum in an inelastic impact) and against each other."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from cwslib.lyapunov.model import Controller, PusherBlock, impact_map, lqr_controller
from cwslib.lyapunov.simulate import Mode, find_mode, simulate_events, simulate_steps

PARAMS = PusherBlock()
ZERO = Controller(np.zeros((2, 6)), np.zeros(2))


def test_free_pusher_follows_the_lqr_closed_form():
    ctrl, _ = lqr_controller(PARAMS, 1.0e4, 1.0, 1.0, 0.5)
    x0 = np.array([0.0, -0.6, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0])
    traj = simulate_events(x0, ctrl, PARAMS, 0.06, dt_out=0.002)
    assert all(m.startswith("free") for m in traj.mode)
    kp, kd = -ctrl.K[0, 0], -ctrl.K[0, 4]
    A = np.array([[0.0, 1.0], [-kp / PARAMS.m1, -kd / PARAMS.m1]])
    e0 = np.array([x0[1] + PARAMS.l, x0[6]])
    expected = np.array([sla.expm(A * t) @ e0 for t in traj.t])
    np.testing.assert_allclose(traj.x[:, 1] + PARAMS.l, expected[:, 0], atol=1e-7)
    np.testing.assert_allclose(traj.x[:, 6], expected[:, 1], atol=1e-6)
    # the closed-loop eigenvalues are the LQR's: A - B K stable
    assert np.all(np.linalg.eigvals(A).real < 0)


@pytest.mark.parametrize("v", [0.8, -1.5])
def test_block_slides_to_rest_after_v2_over_2_mu_g(v):
    x0 = np.array([0.0, -3.0, 3.0, 0.0, 0.0, v, 0.0, 0.0])
    traj = simulate_events(x0, ZERO, PARAMS, 1.0, dt_out=0.001)
    d = v * abs(v) / (2 * PARAMS.mu * PARAMS.g)
    assert traj.x[-1, 0] == pytest.approx(d, abs=1e-9)
    assert traj.x[-1, 5] == 0.0
    t_stop = abs(v) / (PARAMS.mu * PARAMS.g)
    moving = traj.t[np.abs(traj.x[:, 5]) > 0]
    assert moving.max() < t_stop + 1e-3 and moving.max() > t_stop - 2e-3


def test_inelastic_impact_conserves_momentum_and_charges_the_sensor():
    x = np.array([0.0, -PARAMS.l, 1.0, 0.2, 0.0, -0.1, 1.3, 0.0])
    y = impact_map(x, PARAMS)
    m = np.array([PARAMS.m, PARAMS.m1, PARAMS.m2])
    assert m @ y[5:] == pytest.approx(m @ x[5:], abs=1e-12)
    v_common = (PARAMS.m * x[5] + PARAMS.m1 * x[6]) / (PARAMS.m + PARAMS.m1)
    assert y[5] == pytest.approx(v_common) and y[6] == pytest.approx(v_common)
    impulse = PARAMS.m * (y[5] - x[5])
    assert y[3] - x[3] == pytest.approx(PARAMS.k * impulse)
    assert np.array_equal(y[:3], x[:3])


def test_separating_contact_gets_no_impulse():
    x = np.array([0.0, -PARAMS.l, 1.0, 0.0, 0.0, 0.4, 0.1, 0.0])   # block moves away
    np.testing.assert_array_equal(impact_map(x, PARAMS), x)


def test_event_driven_and_time_stepping_agree():
    ctrl, _ = lqr_controller(PARAMS, 1.0e4, 1.0, 1.0, 0.5)
    x0 = np.array([0.1, -0.3, 0.4, 0.0, 0.0, 0.2, 0.0, 0.0])
    ev = simulate_events(x0, ctrl, PARAMS, 2.0)
    st = simulate_steps(x0, ctrl, PARAMS, 2.0, dt=2e-4)
    assert ev.impacts >= 1
    np.testing.assert_allclose(ev.x[-1, :3], st.x[-1, :3], atol=2e-3)


def test_pybullet_model_agrees_with_the_event_driven_simulator():
    from cwslib.lyapunov.pybullet_model import simulate_pybullet

    ctrl, _ = lqr_controller(PARAMS, 1.0e4, 1.0, 1.0, 0.5)
    x0 = np.array([0.1, -0.3, 0.4, 0.0, 0.0, 0.2, 0.0, 0.0])
    pbt = simulate_pybullet(x0, ctrl, PARAMS, 2.0)
    ev = simulate_events(x0, ctrl, PARAMS, 2.0)
    np.testing.assert_allclose(pbt.x[-1, :3], ev.x[-1, :3], atol=2e-3)
    x0 = np.array([0.0, -3.0, 3.0, 0.0, 0.0, 0.8, 0.0, 0.0])
    slide = simulate_pybullet(x0, ZERO, PARAMS, 1.0)
    assert slide.x[-1, 0] == pytest.approx(0.64 / (2 * PARAMS.mu * PARAMS.g), rel=0.02)


def test_block_at_the_friction_limit_starts_to_slide():
    """Both pushers hold the block at rest with a net push of exactly mu m g: once the
    sticking mode ends there (the event that ended it is ``avoid``), the only other
    consistent mode is sliding along the push (acceleration zero at the limit). The
    simulator used to reject it (strict ``acc > 0``) and re-enter sticking at the same
    instant until its event limit."""
    fmax = PARAMS.mu * PARAMS.m * PARAMS.g
    x = np.array([0.0, -PARAMS.l, PARAMS.l, 0.0, 0.0, 0.0, 0.0, 0.0])
    u = np.array([fmax + 2.0, -2.0])
    stick = Mode((True, True), 0)
    assert find_mode(x, u, PARAMS) in (stick, Mode((True, True), 1))
    assert find_mode(x, u, PARAMS, avoid=stick) == Mode((True, True), 1)
    assert find_mode(x, np.array([2.0, -fmax - 2.0]), PARAMS, avoid=stick) \
        == Mode((True, True), -1)
    # below the limit sticking stays the only consistent mode
    assert find_mode(x, np.array([fmax + 0.5, -1.0]), PARAMS, avoid=stick) == stick
