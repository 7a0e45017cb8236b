"""The CWS margin of Eq. (4.8): frame invariance (Eq. 3.14), sign, and meaning (Eq. 3.11)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from oracles import (
    FEET_P_ORACLE,
    HANDS_P_ORACLE,
    hpp_tangent,
    make_contacts,
    minus_gravity_wrench,
    ray_shoot,
    rectangle_cwc,
    rotation_from_quaternion,
    scene_arrays,
    transform,
)

import cwslib
from cwslib.checks import wrench_in_cws_lp

MASS = 50.0
Z = [0.0, 0.0, 1.0]


def _stance():
    P = FEET_P_ORACLE + HANDS_P_ORACLE
    N = [Z] * 4 + [[-1.0, 0.0, 0.0]] * 2
    return make_contacts(P, N, 0.5, tangents=hpp_tangent)


def _block_rotation(R):
    D = np.zeros((6, 6))
    D[:3, :3] = R
    D[3:, 3:] = R
    return D


def _random_spd(rng, scales=(10, 10, 10, 1000, 1000, 1000)):
    M = rng.normal(size=(6, 6))
    Q, _ = np.linalg.qr(M)
    return Q @ np.diag(scales) @ Q.T


# --------------------------------------------------------------------------------------------
# 3. Frame invariance (Eq. 3.14)
# --------------------------------------------------------------------------------------------

quaternions = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.2
)
vectors = st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3)
perturbations = st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6)
coms = st.tuples(st.floats(-0.15, 0.45), st.floats(-0.2, 0.2), st.floats(0.6, 1.0))


# Rotations by ~180 degrees with entries ~1e-7 (near cdd's float zero tolerance), found by
# hypothesis; kept as explicit examples so they always run.
NEAR_HALF_TURNS = ([0.0, 1.0, 0.03125, 1e-07], [0.0, 0.0, 1.0, 1e-07], [0.03125, -1.0, 0.0, 1e-07])


@settings(max_examples=25, deadline=None, derandomize=True)
@given(q=quaternions, x=vectors, com=coms, dw=perturbations)
@example(q=NEAR_HALF_TURNS[0], x=[0.0, 0.0, 0.0], com=(0.0, 0.0, 1.0), dw=[0.0] * 6)
@example(q=NEAR_HALF_TURNS[1], x=[0.0, 0.0, 0.0], com=(0.0, 0.0, 1.0), dw=[0.0] * 6)
@example(q=NEAR_HALF_TURNS[2], x=[0.0, 1.7767363781272216, 1.4778428732617295],
         com=(0.0, 0.0, 1.0), dw=[0.0] * 6)
def test_margin_invariant_under_rigid_motion(q, x, com, dw):
    R = rotation_from_quaternion(q)
    x = np.array(x)
    contacts = _stance()
    com = np.array(com)
    w = minus_gravity_wrench(MASS, com) + 40.0 * np.array(dw)
    m0 = cwslib.cws_margin(contacts, w, com)
    moved = [c.transformed(R, x) for c in contacts]
    m1 = cwslib.cws_margin(moved, transform(x, R) @ w, R @ com + x)
    assert m1 == pytest.approx(m0, rel=1e-6, abs=1e-9 * MASS)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(q=quaternions, x=vectors, com=coms, seed=st.integers(0, 2**16))
@example(q=NEAR_HALF_TURNS[0], x=[0.0, 0.0, 0.0], com=(0.0, 0.0, 1.0), seed=0)
def test_margin_invariant_with_rotated_metric(q, x, com, seed):
    """With a general Q_w, the disturbance metric rotates along: Q' = D Q D^T, D = diag(R, R)."""
    R = rotation_from_quaternion(q)
    x = np.array(x)
    com = np.array(com)
    Q = _random_spd(np.random.default_rng(seed))
    contacts = _stance()
    w = minus_gravity_wrench(MASS, com)
    m0 = cwslib.cws_margin(contacts, w, com, Q)
    moved = [c.transformed(R, x) for c in contacts]
    D = _block_rotation(R)
    m1 = cwslib.cws_margin(moved, transform(x, R) @ w, R @ com + x, D @ Q @ D.T)
    assert m1 == pytest.approx(m0, rel=1e-6, abs=1e-12)
    # a pure translation keeps any metric
    m2 = cwslib.cws_margin([c.transformed(np.eye(3), x) for c in contacts],
                           transform(x) @ w, com + x, Q)
    assert m2 == pytest.approx(m0, rel=1e-6, abs=1e-12)


# --------------------------------------------------------------------------------------------
# Known value from the closed-form rectangular-foot facets
# --------------------------------------------------------------------------------------------


def test_margin_matches_closed_form_foot():
    X, Y, mu = 0.1, 0.05, 0.6
    contacts = [
        cwslib.Contact([sx * X, sy * Y, 0.0], Z, mu * math.sqrt(2.0), tangent=[1.0, 1.0, 0.0])
        for sx in (1.0, -1.0)
        for sy in (1.0, -1.0)
    ]
    U = rectangle_cwc(X, Y, mu)
    rng = np.random.default_rng(21)
    signs = set()
    for _ in range(30):
        com = np.r_[rng.uniform(-0.15, 0.15), rng.uniform(-0.08, 0.08), rng.uniform(0.5, 1.0)]
        w = minus_gravity_wrench(MASS, com) + rng.normal(size=6) * [40, 40, 40, 5, 5, 5]
        p = com + rng.normal(size=3) * 0.1
        Q = np.diag(rng.uniform(0.5, 20.0, 6))
        S = transform(p) @ np.linalg.inv(Q) @ transform(p).T
        expected = np.min(-(U @ w) / np.sqrt(np.einsum("ij,jk,ik->i", U, S, U)))
        got = cwslib.cws_margin(contacts, w, p, Q)
        assert got == pytest.approx(expected, rel=1e-7, abs=1e-9)
        signs.add(bool(expected > 0))
    assert signs == {True, False}


# --------------------------------------------------------------------------------------------
# 4. Sign and meaning of the margin
# --------------------------------------------------------------------------------------------


def test_margin_sign_matches_lp_membership():
    rng = np.random.default_rng(31)
    n_in = n_out = 0
    for _ in range(4):
        P, N, mu = scene_arrays(rng)
        contacts = make_contacts(P, N, mu)
        for _ in range(40):
            com = np.r_[rng.uniform(-0.3, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(0.6, 1.0)]
            w = minus_gravity_wrench(MASS, com) + rng.normal(size=6) * [30, 30, 50, 10, 10, 10]
            m = cwslib.cws_margin(contacts, w, com)
            if abs(m) < 1e-6 * np.linalg.norm(w):
                continue
            inside = wrench_in_cws_lp(contacts, w)
            assert (m > 0) == inside, (w, m)
            n_in += inside
            n_out += not inside
    assert n_in > 15
    assert n_out > 15


def _metric_parts(p, Q):
    """T(p), and L with Q = L L^T: directions u = L^-T v (|v| = 1) satisfy u^T Q u = 1."""
    return transform(p), np.linalg.cholesky(Q)


@pytest.mark.parametrize("metric", ["identity", "thesis_grasp", "random"])
def test_margin_is_the_largest_inscribed_ellipsoid(metric):
    rng = np.random.default_rng({"identity": 41, "thesis_grasp": 42, "random": 43}[metric])
    Q = {
        "identity": np.eye(6),
        "thesis_grasp": np.diag([10.0, 10.0, 10.0, 1000.0, 1000.0, 1000.0]),
        "random": _random_spd(rng, rng.uniform(0.1, 100.0, 6)),
    }[metric]
    checked = 0
    for _ in range(3):
        P, N, mu = scene_arrays(rng)
        contacts = make_contacts(P, N, mu)
        cws = cwslib.contact_wrench_set(contacts)
        for _ in range(6):
            com = np.r_[rng.uniform(-0.1, 0.2), rng.uniform(-0.1, 0.1), rng.uniform(0.6, 1.0)]
            w0 = minus_gravity_wrench(MASS, com) + rng.normal(size=6) * [10, 10, 10, 3, 3, 3]
            p = com + rng.normal(size=3) * 0.05
            if not wrench_in_cws_lp(contacts, w0):
                continue
            eps = cwslib.cws_margin(contacts, w0, p, Q)
            assert eps > 0
            T, L = _metric_parts(p, Q)
            # every direction of the ellipsoid stays inside
            for _ in range(8):
                v = rng.normal(size=6)
                u = np.linalg.solve(L.T, v / np.linalg.norm(v))
                assert wrench_in_cws_lp(contacts, w0 + T @ u * eps * (1 - 1e-6))
                assert ray_shoot(contacts, w0, T @ u) >= eps * (1 - 1e-6)
            # the direction towards the binding facet leaves right after eps
            Qi = np.linalg.inv(Q)
            a = cws.A[np.argmin((cws.b - cws.A @ w0)
                                / np.sqrt(np.einsum("ij,jk,ik->i", cws.A, T @ Qi @ T.T, cws.A)))]
            u = Qi @ T.T @ a
            u /= math.sqrt(u @ Q @ u)
            assert not wrench_in_cws_lp(contacts, w0 + T @ u * eps * (1 + 1e-3))
            assert ray_shoot(contacts, w0, T @ u) == pytest.approx(eps, rel=1e-6)
            checked += 1
    assert checked >= 6


def test_bad_metric_raises(feet):
    w = minus_gravity_wrench(MASS, [0.0, 0.0, 0.8])
    with pytest.raises(ValueError):
        cwslib.cws_margin(feet, w, [0, 0, 0.8], -np.eye(6))
    with pytest.raises(ValueError):
        cwslib.cws_margin(feet, w, [0, 0, 0.8], np.eye(5))
    with pytest.raises(ValueError):
        cwslib.cws_margin(feet, w, [0, 0, 0.8], np.triu(np.ones((6, 6))))
