"""The polynomial / SOS toolbox and the SOS margin certificate (Eq. 5.19, 5.20, A.12)."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

from cwslib import (
    Contact,
    DegenerateWrenchSetError,
    UnboundedRegionError,
    cws_margin,
    gravity_wrench,
    sos_cws_margin_lower_bound,
    support_region,
)
from cwslib.contact_sets import random_contact_set
from cwslib.sos import Polynomial, SOSProgram, monomial_basis


def test_monomial_basis_size_and_order():
    from math import comb

    for n, d in [(1, 3), (3, 2), (7, 2)]:
        basis = monomial_basis(n, d)
        assert len(basis) == comb(n + d, d)  # Eq. (A.13)
        assert basis[0] == (0,) * n
        assert [sum(m) for m in basis] == sorted(sum(m) for m in basis)


def test_polynomial_arithmetic_matches_pointwise_evaluation():
    rng = np.random.default_rng(0)
    Q = rng.normal(size=(3, 3))
    p = Polynomial.quadratic(Q, rng.normal(size=3), 0.7)
    q = Polynomial.linear(rng.normal(size=3), -0.2)
    x = rng.normal(size=(20, 3))
    direct_p = np.einsum("ni,ij,nj->n", x, Q, x) + x @ p.coeffs[1:4] + 0.7
    assert np.allclose(p(x), direct_p)
    assert np.allclose((p * q)(x), p(x) * q(x))
    assert np.allclose((p - 2.0 * q + 1.0)(x), p(x) - 2 * q(x) + 1)


def test_gram_sos_univariate_closed_form():
    # min c s.t. x^2 - 2x + c is SOS  ->  c = 1 (Eq. A.14)
    prog = SOSProgram(1)
    x = Polynomial.linear([1.0])
    c = cp.Variable()
    prog.add_sos(x * x - 2.0 * x + Polynomial.constant(1, 1.0) * c)
    cp.Problem(cp.Minimize(c), prog.constraints).solve(solver="CLARABEL")
    assert c.value == pytest.approx(1.0, abs=1e-6)


def test_gram_sos_rejects_negative_polynomial():
    # -x^2 - 1 is never SOS
    prog = SOSProgram(1)
    x = Polynomial.linear([1.0])
    prog.add_sos(-1.0 * (x * x) - 1.0)
    problem = cp.Problem(cp.Minimize(0), prog.constraints)
    problem.solve(solver="CLARABEL")
    assert problem.status == cp.INFEASIBLE


def test_gram_reconstructs_polynomial():
    # a bivariate quartic known to be SOS: (x^2 - y)^2 + (x y + 1)^2
    prog = SOSProgram(2)
    x, y = Polynomial.linear([1.0, 0.0]), Polynomial.linear([0.0, 1.0])
    p = (x * x - y) * (x * x - y) + (x * y + 1.0) * (x * y + 1.0)
    M = prog.add_sos(p)
    problem = cp.Problem(cp.Minimize(0), prog.constraints)
    problem.solve(solver="CLARABEL")
    assert problem.status == cp.OPTIMAL
    basis = np.array(monomial_basis(2, 2))
    pts = np.random.default_rng(1).normal(size=(10, 2))
    m = np.prod(pts[:, None, :] ** basis[None], axis=2)
    assert np.allclose(np.einsum("ni,ij,nj->n", m, M.value, m), p(pts), atol=1e-6)


def test_products_of_two_decision_polynomials_are_refused():
    prog = SOSProgram(2)
    a = prog.free_polynomial(1)
    with pytest.raises(TypeError):
        _ = a * a


def _random_sets(n_sets: int, seed: int, num_edges: int | None = 4):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n_sets:
        contacts = random_contact_set(rng, int(rng.integers(3, 6)), num_edges=4)
        try:
            poly = support_region(contacts, 50.0)
        except (DegenerateWrenchSetError, UnboundedRegionError, ValueError):
            continue
        xy = 0.5 * poly.mean(axis=0) + 0.5 * rng.dirichlet(np.ones(len(poly))) @ poly
        com = np.array([*xy, rng.uniform(0.6, 1.0)])
        acc = rng.normal(size=3) * 0.3
        f = 50.0 * (acc - np.array([0, 0, -9.81]))
        w = np.concatenate([f, np.cross(com, f)])
        if cws_margin(contacts, w, com) <= 0:
            continue
        if num_edges is None:
            contacts = [Contact(c.position, c.normal, c.mu, None) for c in contacts]
        out.append((contacts, w, com))
    return out


def test_sos_bound_below_and_within_3_percent_of_exact_margin_on_20_sets():
    sets = _random_sets(20, seed=7)
    gaps = []
    for contacts, w, com in sets:
        exact = cws_margin(contacts, w, com)
        cert = sos_cws_margin_lower_bound(contacts, w, com)
        assert cert.eps <= exact * (1 + 1e-6) + 1e-9  # a lower bound, up to solver tolerance
        gaps.append((exact - cert.eps) / exact)
    assert len(gaps) == 20
    assert max(gaps) < 0.03, gaps


def test_sos_bound_with_bounded_hand_and_weighted_metric():
    feet = [Contact([x, y, 0], [0, 0, 1], 0.6) for x in (-0.1, 0.1) for y in (-0.05, 0.05)]
    hand = Contact([0.4, 0.1, 1.0], [-1, 0, 0], 0.5, 4, max_force=150.0)
    com = np.array([0.15, 0.0, 0.9])
    w = -gravity_wrench(60.0, com)
    Q = np.diag([1, 1, 1, 10, 10, 10.0])
    exact = cws_margin([*feet, hand], w, com, Q)
    cert = sos_cws_margin_lower_bound([*feet, hand], w, com, Q)
    assert exact > 0
    assert cert.eps <= exact * (1 + 1e-6)
    assert cert.eps >= 0.97 * exact


def test_sos_bound_is_negative_outside():
    feet = [Contact([x, y, 0], [0, 0, 1], 0.5) for x in (-0.1, 0.1) for y in (-0.05, 0.05)]
    com = np.array([0.3, 0.0, 0.8])  # CoM far outside the feet
    w = -gravity_wrench(50.0, com)
    exact = cws_margin(feet, w, com)
    cert = sos_cws_margin_lower_bound(feet, w, com)
    assert exact < 0
    assert cert.eps <= exact * (1 - 1e-6)


def test_constant_multipliers_only_certify_zero():
    """Why the multipliers are quadratic: with degree-0 multipliers, eps > 0 is uncertifiable."""
    contacts, w, com = _random_sets(1, seed=3)[0]
    from cwslib.geometry import force_to_wrench
    from cwslib.margin import disturbance_metric
    from cwslib.wrench_set import normalizing_transform

    K = normalizing_transform(contacts)
    wn = K @ w
    S = K @ disturbance_metric(com) @ K.T
    prog = SOSProgram(6)
    eps = cp.Variable()
    lam = cp.Variable(nonneg=True)
    main = Polynomial.linear(wn) - Polynomial.constant(6, 1.0) * eps
    main = main - Polynomial.quadratic(S, c0=-1.0) * lam  # l1 constant
    for c in contacts:
        for e in c.edges:
            ray = K @ force_to_wrench(c.position) @ e
            main = main - Polynomial.linear(ray) * cp.Variable(nonneg=True)
    prog.add_sos(main)
    problem = cp.Problem(cp.Maximize(eps), prog.constraints)
    problem.solve(solver="CLARABEL")
    assert eps.value <= 1e-6
    assert sos_cws_margin_lower_bound(contacts, w, com).eps > 0.1 * cws_margin(contacts, w, com)


def test_sos_second_order_cones_below_bracket_upper():
    for contacts, w, com in _random_sets(3, seed=11, num_edges=None):
        bracket = cws_margin(contacts, w, com)
        cert = sos_cws_margin_lower_bound(contacts, w, com, refine=True)
        assert cert.eps <= bracket.upper * (1 + 1e-6)
        assert cert.eps >= 0.8 * bracket.lower  # free l0 makes it useful, Eq. (5.20b)


def test_scs_second_opinion_agrees():
    contacts, w, com = _random_sets(1, seed=5)[0]
    a = sos_cws_margin_lower_bound(contacts, w, com).eps
    b = sos_cws_margin_lower_bound(contacts, w, com, solver="SCS").eps
    assert b == pytest.approx(a, rel=2e-2)
