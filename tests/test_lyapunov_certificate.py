"""Issue 25's honest checks: the impact-invariant coordinates (closed form), the region seal by
an SDP and by sampling (today's V does not seal), empty modes proven by an SDP, runs started
outside {V <= rho} counted, and the containment catching a doubled rho."""

from __future__ import annotations

import numpy as np
import pytest

from cwslib.lyapunov.checks import (
    boundary_layer_states,
    check_run,
    containment_eig,
    containment_sampled,
    mode_upper_level,
    seal_level,
    seal_sampled,
    started_outside_frac,
)
from cwslib.lyapunov.conditions import impact_matrix
from cwslib.lyapunov.falsify import value
from cwslib.lyapunov.initial import initial_certificate
from cwslib.lyapunov.model import Controller, PusherBlock, flow, impact_map, target_state
from cwslib.lyapunov.program import Certificate, Options, solve_step
from cwslib.lyapunov.region import ball, impact_invariant, invariant_coordinates
from cwslib.lyapunov.simulate import Trajectory, simulate_events
from cwslib.sos import Polynomial

PARAMS = PusherBlock()
SCALE = np.array([0.1, 0.1, 0.1, 4.0, 4.0, 1.0, 1.0, 1.0])

#: The committed certificate before issue 25 (results/lyapunov at 7919987, variant
#: vinit_region_jump_strict_trust): V in the unscaled state, exponents e0..e7 and coefficient.
TODAY_RHO = 0.9544197152884162
TODAY_V = [
    ("10000000", 0.001666303698), ("01000000", 0.4733444858),
    ("00100000", -0.4769332893), ("00010000", -0.004749081767),
    ("00001000", -0.004734831114), ("00000100", -9.015919869e-05),
    ("00000010", 0.02145372612), ("00000001", -0.02167820956),
    ("20000000", 51.77138467), ("11000000", -35.55289573),
    ("10100000", -35.58070429), ("10010000", 0.02791067422),
    ("10001000", -0.02571642437), ("10000100", -5.489821019),
    ("10000010", 1.759135805), ("10000001", 1.757288605),
    ("02000000", 23.37932126), ("01100000", 35.43623436),
    ("01010000", -0.09375058763), ("01001000", 0.007253783116),
    ("01000100", 1.094376172), ("01000010", 0.1691603476),
    ("01000001", -0.7091031617), ("00200000", 23.38712763),
    ("00110000", -0.007950487798), ("00101000", 0.09361168124),
    ("00100100", 1.092787469), ("00100010", -0.7098134469),
    ("00100001", 0.1705431739), ("00020000", 0.0002946097992),
    ("00011000", 0.0003162148464), ("00010100", 0.0002894651776),
    ("00010010", -0.002447302892), ("00010001", 0.003487233882),
    ("00002000", 0.0002955808103), ("00001100", -0.0005312812055),
    ("00001010", -0.003385120694), ("00001001", 0.002615427557),
    ("00000200", 0.249309647), ("00000110", -0.2217392046),
    ("00000101", -0.2221082559), ("00000020", 0.1569064602),
    ("00000011", 0.2364425874), ("00000002", 0.1570044493),
]


def _approaching(rng: np.random.Generator, n: int, which: tuple[int, ...]) -> np.ndarray:
    """States with the closed guards of which approaching (random elsewhere)."""
    X = target_state(PARAMS) + rng.normal(size=(n, 8)) * SCALE
    X[:, 3:5] = np.abs(X[:, 3:5])
    if 1 in which:
        X[:, 1] = X[:, 0] - PARAMS.l
        X[:, 6] = X[:, 5] + np.abs(X[:, 6] - X[:, 5]) + 0.01
    if 2 in which:
        X[:, 2] = X[:, 0] + PARAMS.l
        X[:, 7] = X[:, 5] - np.abs(X[:, 7] - X[:, 5]) - 0.01
    return X


@pytest.mark.parametrize("which", [(1,), (2,), (1, 2)])
def test_impact_map_leaves_w_and_momentum_unchanged(which):
    """w1 = zeta1 + k m1 pd1, w2 = zeta2 - k m2 pd2 and m pd0 + m1 pd1 + m2 pd2 do not jump
    (closed form), the kinetic energy drops, so the impact-invariant region maps into itself;
    the linear maps of the SOS program agree."""
    rng = np.random.default_rng(0)
    k, m, m1, m2 = PARAMS.k, PARAMS.m, PARAMS.m1, PARAMS.m2
    region = impact_invariant(2.0, SCALE, target_state(PARAMS), PARAMS)
    for x in _approaching(rng, 50, which):
        y = impact_map(x, PARAMS)
        assert not np.allclose(y, x)                         # an impulse was applied
        assert y[3] + k * m1 * y[6] == pytest.approx(x[3] + k * m1 * x[6], abs=1e-10)
        assert y[4] - k * m2 * y[7] == pytest.approx(x[4] - k * m2 * x[7], abs=1e-10)
        assert m * y[5] + m1 * y[6] + m2 * y[7] == pytest.approx(
            m * x[5] + m1 * x[6] + m2 * x[7], abs=1e-12)
        kinetic = [m * z[5] ** 2 + m1 * z[6] ** 2 + m2 * z[7] ** 2 for z in (x, y)]
        assert kinetic[1] < kinetic[0]
        assert region.q(y)[0] <= region.q(x)[0] + 1e-12
    M = invariant_coordinates(PARAMS)
    for i in (1, 2):
        np.testing.assert_allclose((M @ impact_matrix(i, PARAMS))[:6], M[:6], atol=1e-12)


def test_w_rate_does_not_depend_on_the_contact_force():
    """w1' = k (u1 - zeta1) and w2' = -k (u2 + zeta2) whatever lambda (Eq. 6.1-6.2, 6.8-6.9)."""
    rng = np.random.default_rng(1)
    X = rng.normal(size=(100, 8))
    U = rng.normal(size=(100, 2))
    L = np.abs(rng.normal(size=(100, 3)))
    M = invariant_coordinates(PARAMS)
    W = flow(X, U, L, PARAMS) @ M[3:5].T
    np.testing.assert_allclose(W[:, 0], PARAMS.k * (U[:, 0] - X[:, 3]), atol=1e-10)
    np.testing.assert_allclose(W[:, 1], -PARAMS.k * (U[:, 1] + X[:, 4]), atol=1e-10)


def _today() -> Certificate:
    mons = [tuple(int(c) for c in e) for e, _ in TODAY_V]
    V = Polynomial(8, mons, np.array([c for _, c in TODAY_V]))
    guess = initial_certificate(PARAMS, 1.0e4, 1.0, 1.0, 0.5, SCALE)
    return Certificate(V, guess.K, guess.b, TODAY_RHO, np.ones(8), target_state(PARAMS))


def test_sealing_sdp_rejects_todays_V():
    """The committed V (level 0.954 on the ball of radius 2) does not seal the region: the
    SDP's level is below rho, and sampling the boundary agrees (and bounds it from above)."""
    cert = _today()
    region = ball(2.0, SCALE, cert.center)
    level, status = seal_level(cert, region, PARAMS)
    sampled = seal_sampled(cert, region, PARAMS, np.random.default_rng(2), 200_000)
    assert status == "optimal"
    assert level < cert.rho and sampled < cert.rho
    assert level <= sampled + 1e-7
    assert level == pytest.approx(-0.0435, abs=0.01)    # the committed level_in_region


def _round(weights=None, rho=0.5) -> Certificate:
    """V = sum_j w_j (z_j - z*_j)^2 about the grasp."""
    guess = initial_certificate(PARAMS, 1.0e4, 1.0, 1.0, 0.5, SCALE)
    zc = guess.center / SCALE
    w = np.ones(8) if weights is None else np.asarray(weights, float)
    V = Polynomial.constant(8, 0.0)
    for j in range(8):
        lin = Polynomial.linear(np.eye(8)[j], -zc[j])
        V = V + (lin * lin) * w[j]
    return guess.copy(V=V, rho=rho)


def test_a_round_V_seals_and_its_empty_mode_is_proven_vacuous():
    cert = _round()
    region = ball(2.0, SCALE, cert.center)
    level, _ = seal_level(cert, region, PARAMS)
    assert level == pytest.approx(4.0, rel=1e-5)
    assert seal_sampled(cert, region, PARAMS, np.random.default_rng(3), 10_000) == \
        pytest.approx(4.0, rel=1e-9)
    # V = pd0^2 (scaled): zero on the sticking states, up to R^2 = 4 on the sliding ones
    only_pd0 = _round([0, 0, 0, 0, 0, 1, 0, 0])
    stick, _ = mode_upper_level(only_pd0, region, PARAMS, "free-stick")
    slide, _ = mode_upper_level(only_pd0, region, PARAMS, "free-slide+")
    assert stick <= 1e-6 < only_pd0.rho < slide
    assert slide == pytest.approx(4.0, rel=1e-4)


def test_a_run_started_outside_the_level_set_is_counted():
    cert = _round()
    region = ball(2.0, SCALE, cert.center)
    ctrl = Controller(cert.K, cert.b)
    x_in = cert.center.copy()
    x_out = cert.center + np.array([0.0, -0.15, 0.15, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert value(cert, x_out[None])[0] > cert.rho > value(cert, x_in[None])[0]
    runs = [check_run(cert, simulate_events(x, ctrl, PARAMS, 1.0)) for x in (x_out, x_in)]
    assert runs[0].V[0] > cert.rho and runs[0].entered
    assert started_outside_frac(runs, cert.rho) == 0.5
    assert started_outside_frac([runs[0]] * 3, cert.rho) == 1.0
    # a hand-made run that starts outside and never enters is not converged, but counted
    traj = Trajectory(np.array([0.0, 1.0]), np.stack([x_out, x_out]), ["free"] * 2, 0)
    never = check_run(cert, traj)
    assert not never.entered and started_outside_frac([never], cert.rho) == 1.0
    # the boundary layer of a sealed set: every start has V >= rho, inside the region
    X0 = boundary_layer_states(np.random.default_rng(4), 200, cert, PARAMS, region, 4.0)
    V0 = value(cert, X0)
    assert len(X0) == 200 and V0.min() >= 0.81 * 4.0 - 1e-9 and V0.max() <= 4.0 + 1e-9
    assert (region.q(X0) <= 1 + 1e-9).all()


def test_the_checks_still_catch_rho_doubled():
    """A certificate with rho doubled claims {V <= 2 rho} inside its outer ellipsoid: the
    containment's eigenvalue test and its sampler both reject it."""
    opts = Options(products=True, region=2.0, strict=0.01, impact="jump")
    guess = initial_certificate(PARAMS, 1.0e4, 1.0, 1.0, 0.5, SCALE)
    cert = solve_step("v_init", guess, PARAMS, opts).certificate
    cert = cert.copy(G=cert.G * (1 - 1e-5))
    rng = np.random.default_rng(5)
    assert containment_eig(cert) >= -1e-7 and containment_sampled(cert, rng, 20_000) <= 1.0
    doubled = cert.copy(rho=2 * cert.rho)
    assert containment_eig(doubled) < 0
    assert containment_sampled(doubled, rng, 20_000) > 1.0
