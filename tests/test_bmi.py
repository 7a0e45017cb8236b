"""BMI solver (thesis appendix A.3, Algorithm 4): statuses, lifting, components, DPP re-solves."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

from cwslib.bmi import (
    CERTIFIED_INFEASIBLE,
    CONVERGED,
    NOT_CONVERGED,
    BMIProblem,
)
from cwslib.bmi.affine import affine_from_canonicalization, affine_from_evaluation

L1, L2 = 1.0, 0.7


def product_problem(extra=()):
    """x y = 1, x + y = 2.5: solutions (2, 0.5) and (0.5, 2)."""
    prob = BMIProblem()
    x, y = prob.variable("x"), prob.variable("y")
    xy = prob.product(x, y)
    prob.add_constraints(xy == 1, x + y == 2.5, *[c(x, y) for c in extra])
    return prob, x, y, xy


def two_link(target):
    """Planar 2-link IK: q_i = (cos theta_i, sin theta_i), end effector bilinear in q1, q2."""
    prob = BMIProblem()
    q1, q2 = prob.variable("q1", 2), prob.variable("q2", 2)
    Q1, Q2, P = prob.bilinear(q1, q1), prob.bilinear(q2, q2), prob.bilinear(q1, q2)
    prob.add_constraints(
        cp.trace(Q1) == 1,
        cp.trace(Q2) == 1,
        L1 * q1[0] + L2 * (P[0, 0] - P[1, 1]) == target[0],
        L1 * q1[1] + L2 * (P[1, 0] + P[0, 1]) == target[1],
    )
    return prob


def end_effector(q1, q2):
    c1, s1 = q1
    c2, s2 = q2
    return np.array([L1 * c1 + L2 * (c1 * c2 - s1 * s2), L1 * s1 + L2 * (s1 * c2 + c1 * s2)])


def test_product_equalities_converge_to_a_root():
    prob, x, y, xy = product_problem()
    res = prob.solve()
    assert res.status == CONVERGED and res.converged
    xv, yv = res.x["x"], res.x["y"]
    assert abs(xv * yv - 1.0) < 1e-4
    assert abs(xv + yv - 2.5) < 1e-6
    assert min(np.hypot(xv - 2, yv - 0.5), np.hypot(xv - 0.5, yv - 2)) < 1e-4
    # histories are per SDP; the step-0 relaxation is the symmetric, rank-2 point
    assert len(res.t_history) == len(res.gap_history) == res.num_sdp >= 2
    assert res.gap_history[0] == pytest.approx(4.25 - 2 * 1.25**2, abs=1e-5)
    assert res.gap_history[-1] < 1e-3 and res.gap == res.gap_history[-1]
    assert all(t >= g - 1e-7 for t, g in zip(res.t_history, res.gap_history, strict=True))
    assert res.residual < 1e-4
    # the lifted expression evaluates to the exact product at the returned point
    assert xy.value == pytest.approx(xv * yv, abs=1e-12)
    assert x.value == pytest.approx(xv)
    assert res.solver == "CLARABEL" and len(res.sdp_times_s) == res.num_sdp


def test_objective_selects_the_root():
    prob, x, _, _ = product_problem()
    prob.minimize(x)
    res = prob.solve()
    assert res.status == CONVERGED
    assert res.x["x"] == pytest.approx(0.5, abs=1e-4) and res.objective == pytest.approx(0.5, 1e-4)
    prob.maximize(x)
    res = prob.solve()
    assert res.status == CONVERGED
    assert res.x["x"] == pytest.approx(2.0, abs=1e-4) and res.objective == pytest.approx(2.0, 1e-4)


def test_infeasible_relaxation_is_a_certificate():
    prob = BMIProblem()
    z = prob.variable("z")
    prob.add_constraints(prob.product(z, z) <= -1)  # X_zz <= -1 contradicts M >= 0
    res = prob.solve()
    assert res.status == CERTIFIED_INFEASIBLE
    assert res.num_sdp == 1 and res.x == {}


def test_feasible_relaxation_of_infeasible_bmi_never_converges():
    # x y = 1 with x = 0: the relaxation is feasible (X_xy = 1) but X - x x^T >= 0 with x_x = 0
    # forces X_xx (X_yy - y^2) >= 1, so the rank gap is at least 2 at every iterate.
    prob = BMIProblem()
    x, y = prob.variable("x"), prob.variable("y")
    prob.add_constraints(prob.product(x, y) == 1, x == 0)
    res = prob.solve(max_iterations=15, restarts=1)
    assert res.status == NOT_CONVERGED
    assert res.num_sdp == 1 + sum(res.iterations) == 31
    assert min(res.gap_history) >= 2 - 1e-5
    assert res.residual == pytest.approx(1.0, abs=1e-5)  # |x y - 1| at the returned point


@pytest.mark.parametrize("target", [(1.2, 0.6), (0.5, 1.0), (0.0, -1.5), (1.69, 0.0)])
def test_two_link_ik_reaches_target(target):
    prob = two_link(target)
    assert prob.psd_block_sizes == [5]
    res = prob.solve()
    assert res.status == CONVERGED
    assert res.num_sdp <= 100
    q1, q2 = res.x["q1"], res.x["q2"]
    assert np.linalg.norm(end_effector(q1, q2) - target) < 1e-3
    assert abs(q1 @ q1 - 1) < 1e-3 and abs(q2 @ q2 - 1) < 1e-3


def test_two_link_ik_beyond_reach_is_certified_infeasible():
    # In the relaxation |l1 q1| <= l1 and |ee - l1 q1| <= l2 still hold, so it is infeasible.
    res = two_link((L1 + L2 + 0.05, 0.0)).solve()
    assert res.status == CERTIFIED_INFEASIBLE


def test_two_link_ik_inside_inner_radius_is_not_converged():
    # |target| < l1 - l2 is unreachable, but the relaxation is feasible: no certificate and,
    # above all, no convergence claim.
    res = two_link((0.1, 0.0)).solve(max_iterations=25, restarts=1)
    assert res.status == NOT_CONVERGED
    assert res.gap > 1e-3 and res.num_sdp == 51


def test_connected_components_give_one_block_each():
    prob = BMIProblem()
    a, b = prob.variable("a"), prob.variable("b")
    v = prob.variable("v", 3)
    f = prob.variable("f")  # never multiplied: in no PSD block
    c, s = prob.variable("c", 2), prob.variable("s", 2)
    prob.add_constraints(
        prob.product(a, b) == 2,
        prob.product(v[0], v[1]) + prob.product(v[1], v[2]) == 1,
        a + f == 3,
        # entrywise products: joints stay separate, and one product spans two blocks
        prob.product(c, c) + prob.product(s, s) == 1,
        prob.product(c, s) == 0,
        cp.sum(v) == 3,
        f >= 0,
    )
    comps = prob.components
    assert sorted(prob.psd_block_sizes) == [3, 3, 3, 4]
    labels = {frozenset(comp.labels) for comp in comps}
    assert labels == {
        frozenset({"a", "b"}),
        frozenset({"v[0]", "v[1]", "v[2]"}),
        frozenset({"c[0]", "s[0]"}),
        frozenset({"c[1]", "s[1]"}),
    }
    assert all(comp.matrix.shape == (comp.block_size,) * 2 for comp in comps)
    res = prob.solve()
    assert res.status == CONVERGED
    assert res.x["a"] * res.x["b"] == pytest.approx(2, abs=1e-4)
    vv = res.x["v"]
    assert vv[0] * vv[1] + vv[1] * vv[2] == pytest.approx(1, abs=1e-4)
    cc, ss = res.x["c"], res.x["s"]
    np.testing.assert_allclose(cc**2 + ss**2, 1, atol=1e-4)
    np.testing.assert_allclose(cc * ss, 0, atol=1e-4)


def test_scs_gives_the_same_answer():
    # x >= y singles out the root (2, 0.5)
    prob, *_ = product_problem(extra=[lambda x, y: x >= y])
    ref = prob.solve()
    res = prob.solve(solver="SCS")
    assert ref.status == res.status == CONVERGED
    assert res.solver == "SCS"
    assert res.x["x"] == pytest.approx(2.0, abs=1e-3) and res.x["y"] == pytest.approx(0.5, abs=1e-3)
    assert res.x["x"] == pytest.approx(ref.x["x"], abs=1e-3)


def test_iterations_are_dpp_resolves(monkeypatch):
    prob = two_link((1.2, 0.6))
    assert prob.is_dpp() and prob.sdp.is_dpp()
    params = {p.id for p in prob.sdp.parameters()}
    assert params == {comp.direction.id for comp in prob.components}
    calls = []
    original = cp.Problem._construct_chain

    def counting(self, *args, **kwargs):
        calls.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(cp.Problem, "_construct_chain", counting)
    sdp = prob.sdp
    res = prob.solve()
    assert res.status == CONVERGED and res.num_sdp > 3
    assert calls == [sdp] and res.compile_time_s > 0
    res2 = prob.solve(seed=1)  # same compiled problem, new parameter values only
    assert res2.status == CONVERGED and calls == [sdp] and res2.compile_time_s == 0.0
    assert prob.sdp is sdp


def test_output_feedback_lyapunov_bmi():
    # Find k, P: P >= I, (A + k B C)^T P + P (A + k B C) <= -I; A + k B C is Hurwitz iff k < -1.
    A = np.array([[0.0, 1.0], [1.0, -1.0]])
    BC = np.array([[0.0, 0.0], [1.0, 0.0]])
    prob = BMIProblem()
    p, k = prob.variable("p", 3), prob.variable("k")
    kp = prob.bilinear(k, p)
    P = cp.bmat([[p[0], p[1]], [p[1], p[2]]])
    kPBC = cp.bmat([[kp[1], 0], [kp[2], 0]])  # k P B C
    lyap = A.T @ P + P @ A + kPBC + kPBC.T
    prob.add_constraints(P >> np.eye(2), lyap << -np.eye(2), cp.abs(k) <= 10)
    res = prob.solve()
    assert res.status == CONVERGED
    Acl = A + res.x["k"] * BC
    assert np.all(np.linalg.eigvals(Acl).real < 0)
    pv = res.x["p"]
    Pn = np.array([[pv[0], pv[1]], [pv[1], pv[2]]])
    assert np.linalg.eigvalsh(Acl.T @ Pn + Pn @ Acl).max() < -1 + 1e-3
    assert res.residual < 1e-3


def test_affine_operands_and_lifted_values():
    prob = BMIProblem()
    a = prob.variable("a")
    b = prob.variable("b", 2, nonneg=True)
    e = prob.product(a + 1, 2 * b[0] - 3)  # constant offsets: linear terms are kept exact
    f = prob.bilinear(cp.hstack([a, 1.0]), b)
    prob.add_constraints(e == 2, a + b[0] == 3, f[0, 1] == 0.5, f[1, 1] + b[1] <= 3)
    assert prob.psd_block_sizes == [4]
    res = prob.solve()
    assert res.status == CONVERGED
    av, bv = res.x["a"], res.x["b"]
    # roots: (a, b0) in {(1, 2), (-0.5, 3.5)}; a b1 = 0.5 with b1 >= 0 leaves a = 1, b1 = 0.5
    np.testing.assert_allclose([av, *bv], [1.0, 2.0, 0.5], atol=1e-4)
    assert e.value == pytest.approx((av + 1) * (2 * bv[0] - 3), abs=1e-10)
    np.testing.assert_allclose(f.value, np.outer([av, 1.0], bv), atol=1e-10)


def test_coefficient_extraction_matches_evaluation():
    prob = BMIProblem()
    X = prob.variable("X", (2, 3))
    v = prob.variable("v", 4, nonpos=True)
    expr = cp.hstack([2 * X[1, 2] - v[3] + 1, cp.sum(X[:, 0]), 3.0, (X.T @ np.ones(2))[1]])
    offsets = {X.id: 0, v.id: 6}
    A1, a1 = affine_from_canonicalization(expr, offsets, 10)
    A2, a2 = affine_from_evaluation(expr, offsets, 10)
    np.testing.assert_allclose(A1.toarray(), A2.toarray())
    np.testing.assert_allclose(a1, a2)
    expected = np.zeros((4, 10))
    expected[0, 1 + 2 * 2] = 2  # X[1, 2] is entry 5 in column-major order
    expected[0, 6 + 3] = -1
    expected[1, [0, 1]] = 1
    expected[3, [2, 3]] = 1  # column 1 of X
    np.testing.assert_allclose(A1.toarray(), expected)
    np.testing.assert_allclose(a1, [1, 0, 3, 0])
    assert v.value is None and X.value is None  # evaluation restored the values


def test_bad_operands_are_rejected():
    prob = BMIProblem()
    x = prob.variable("x", 2)
    with pytest.raises(ValueError, match="not declared"):
        prob.bilinear(x, cp.Variable(2))
    with pytest.raises(ValueError, match="Parameters"):
        prob.product(x, cp.Parameter(2, value=np.ones(2)) + x)
    with pytest.raises(ValueError, match="affine"):
        prob.product(cp.square(x), x)
    with pytest.raises(ValueError, match="already declared"):
        prob.variable("x")
    with pytest.raises(ValueError, match="shapes"):
        prob.product(x, prob.variable("y", 3))


def test_cross_product_constraint():
    # unit c, p in the xy-plane with c x p = e_z (the c_i x p_i terms of grasp torques)
    prob = BMIProblem()
    c, p = prob.variable("c", 3), prob.variable("p", 3)
    cxp = prob.cross(c, p)
    prob.add_constraints(
        cp.sum(prob.product(c, c)) == 1,
        cp.sum(prob.product(p, p)) == 1,
        cxp == np.array([0.0, 0.0, 1.0]),
        c[0] >= 0.5,
    )
    assert prob.psd_block_sizes == [7]
    res = prob.solve()
    assert res.status == CONVERGED
    cv, pv = res.x["c"], res.x["p"]
    np.testing.assert_allclose(np.cross(cv, pv), [0, 0, 1], atol=1e-4)
    assert abs(cv @ cv - 1) < 1e-4 and abs(pv @ pv - 1) < 1e-4 and cv[0] >= 0.5 - 1e-6
    np.testing.assert_allclose(cxp.value, np.cross(cv, pv), atol=1e-10)


def test_parameterized_resolve_equals_a_fresh_build():
    """Issue 11: the SDP built once and re-solved with new directions ``w_k`` (DPP Parameters)
    has the optimum of the same SDP built from scratch for those directions."""
    rng = np.random.default_rng(3)
    prob = two_link((1.2, 0.6))
    sdp = prob.sdp
    for _ in range(3):
        ws = [rng.normal(size=c.size) for c in prob.components]
        for c, w in zip(prob.components, ws, strict=True):
            c.direction.value = w
        sdp.solve(solver="CLARABEL")
        reused = (sdp.value, prob.declared_values())
        fresh = two_link((1.2, 0.6))
        for c, w in zip(fresh.components, ws, strict=True):
            c.direction.value = w
        fresh.sdp.solve(solver="CLARABEL")
        assert sdp.status == fresh.sdp.status == cp.OPTIMAL
        assert reused[0] == pytest.approx(fresh.sdp.value, rel=1e-6, abs=1e-7)
        for name, val in fresh.declared_values().items():
            np.testing.assert_allclose(reused[1][name], val, atol=1e-5)
    assert prob.sdp is sdp


def test_solver_times_are_recorded_per_sdp():
    prob = two_link((1.2, 0.6))
    res = prob.solve()
    assert len(res.solver_times_s) == len(res.sdp_times_s) == res.num_sdp
    assert all(0 <= t <= s for t, s in zip(res.solver_times_s, res.sdp_times_s, strict=True))


def test_warm_start_at_a_solution_converges_in_one_sdp_to_it():
    """Step 0 at ``initial = x*`` minimizes ``|x - x*|^2 + gap`` (up to a constant): a
    rank-one solution is its optimum, found in one SDP. x* is the closed-form IK solution."""
    target = np.array([1.2, 0.6])
    r2 = target @ target
    c2 = (r2 - L1**2 - L2**2) / (2 * L1 * L2)
    t2 = np.arccos(c2)
    t1 = np.arctan2(target[1], target[0]) - np.arctan2(L2 * np.sin(t2), L1 + L2 * c2)
    q1, q2 = np.array([np.cos(t1), np.sin(t1)]), np.array([np.cos(t2), np.sin(t2)])
    np.testing.assert_allclose(end_effector(q1, q2), target, atol=1e-12)
    prob = two_link(target)
    res = prob.solve(initial={"q1": q1, "q2": q2})
    assert res.status == CONVERGED and res.num_sdp == 1
    np.testing.assert_allclose(res.x["q1"], q1, atol=1e-4)
    np.testing.assert_allclose(res.x["q2"], q2, atol=1e-4)
    with pytest.raises(KeyError, match="nope"):
        prob.component_points({"nope": 1.0})
