"""Tests of cwslib.grasp.quality and cwslib.grasp.force_closure (thesis Sec. 5.3, Eq. 5.27-5.41).

Independent oracles: the equator grasp (3 contacts at 0/120/240 deg, mu = 1, 4 edges with one
pair along +-z, Q_w = I) whose 12 hand-built wrenches [e; p x e] give, by qhull (min over the
hull's facets of -offset / |normal|), 0.345384 with unit-length edges and 0.488447 with edges of
unit normal component; the 6-D cross-polytope's 1/sqrt(6) (its facets s^T w = 1, s in
{-1, 1}^6, lie at distance 1/sqrt(6)) and its closed form under a diagonal Q_w, HiGHS
membership LPs (is eps * u in the hull of the edge wrenches?), the support function of the
grasp wrench set (eps = min over a^T Q_w^-1 a = 1 of max_k a^T v_k, and its smooth form for
the discs of Eq. 5.38 minimized by SLSQP), and hand-built wrenches [e; p x e] from the
contacts' public attributes.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.optimize import linprog, minimize

from cwslib.contacts import Contact
from cwslib.geometry import random_rotation
from cwslib.grasp import (
    Sphere,
    epsilon_from_wrenches,
    epsilon_metric,
    force_closure_conic,
    force_closure_lp,
    grasp_matrix,
    grasp_rank_margin,
    is_force_closure,
    soc_epsilon_bracket,
)
from cwslib.grasp import quality as quality_module
from cwslib.grasp.quality import soc_epsilon_exact, soc_support

Q_THESIS = np.diag([10.0, 10.0, 10.0, 1000.0, 1000.0, 1000.0])


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240611)


# ----- independent helpers -------------------------------------------------------------
def equator_grasp(
    mu: float = 1.0, num_edges: int | None = 4, radius: float = 1.0, centre=(0.0, 0.0, 0.0)
) -> list[Contact]:
    """3 contacts at 0/120/240 deg on the equator, inward normals, first edge pair along z."""
    c = np.asarray(centre, dtype=float)
    out = []
    for k in range(3):
        t = 2 * np.pi * k / 3
        u = np.array([math.cos(t), math.sin(t), 0.0])
        out.append(Contact(c + radius * u, -u, mu, num_edges, tangent=[0.0, 0.0, 1.0]))
    return out


def edge_wrenches(contacts, ref=(0.0, 0.0, 0.0), unit_normal=False) -> np.ndarray:
    rows = []
    for c in contacts:
        for e in c.edges:
            if unit_normal:
                e = e / (e @ c.normal)
            rows.append(np.r_[e, np.cross(c.position - np.asarray(ref), e)])
    return np.array(rows)


def in_hull(W: np.ndarray, w: np.ndarray) -> bool:
    """HiGHS LP: lambda >= 0, sum lambda = 1, W^T lambda = w."""
    m = len(W)
    res = linprog(
        np.zeros(m),
        A_eq=np.vstack([W.T, np.ones((1, m))]),
        b_eq=np.r_[w, 1.0],
        bounds=[(0, None)] * m,
        method="highs",
    )
    return res.status == 0


def random_sphere_grasp(rng, n, mu, num_edges=4, radius=1.0) -> list[Contact]:
    P = rng.standard_normal((n, 3))
    P /= np.linalg.norm(P, axis=1, keepdims=True)
    return [Contact(radius * p, -p, mu, num_edges, tangent=rng.standard_normal(3)) for p in P]


def fc_grasp(rng, n=4, mu=0.8) -> list[Contact]:
    while True:
        g = random_sphere_grasp(rng, n, mu)
        if epsilon_metric(g).epsilon > 0.05:
            return g


# ----- oracle values (qhull on hand-built wrenches, closed forms) ----------------------
def test_oracle_three_contacts_on_the_equator():
    g = equator_grasp()
    r = epsilon_metric(g)
    assert r.force_closure and r.status == "force_closure" and r.rank == 6
    assert abs(r.epsilon - 0.345384) < 5e-7, r.epsilon
    assert abs(float(r) - 0.345384) < 5e-7
    r2 = epsilon_metric(g, edge_normalization="unit_normal")
    assert abs(r2.epsilon - 0.488447) < 5e-7, r2.epsilon
    # the default tangent also puts one edge pair along +-z here: same value
    g_default = [Contact(c.position, c.normal, 1.0, 4) for c in g]
    assert abs(epsilon_metric(g_default).epsilon - 0.345384) < 5e-7


def test_oracle_cross_polytope():
    W = np.vstack([np.eye(6), -np.eye(6)])
    assert abs(epsilon_from_wrenches(W).epsilon - 1 / math.sqrt(6)) < 1e-12
    # diagonal Q_w: facets s / sqrt(6) with offset -1/sqrt(6), so eps = 1 / sqrt(sum 1/q_i)
    q = np.array([10.0, 10.0, 10.0, 1000.0, 1000.0, 1000.0])
    eps = epsilon_from_wrenches(W, np.diag(q)).epsilon
    assert abs(eps - 1 / math.sqrt(np.sum(1 / q))) < 1e-10


# ----- exactness against independent oracles --------------------------------------------
@pytest.mark.parametrize("Q", [None, Q_THESIS], ids=["identity", "thesis_Qw"])
def test_epsilon_matches_membership_lp_and_support_function(rng, Q):
    Qm = np.eye(6) if Q is None else Q
    Qinv = np.linalg.inv(Qm)
    L = np.linalg.cholesky(Qinv)  # w = eps L u, |u| = 1, is on the ellipsoid boundary
    for _ in range(3):
        g = fc_grasp(rng)
        if Q is not None:  # a radius-0.04 sphere, as in the thesis code
            g = [Contact(0.04 * c.position, c.normal, c.mu, 4, tangent=c.tangent) for c in g]
        r = epsilon_metric(g, Q)
        W = edge_wrenches(g)
        eps = r.epsilon
        assert r.force_closure and eps > 0
        # the ellipsoid (slightly shrunk) is inside, along random directions and the worst one
        U = rng.standard_normal((25, 6))
        U /= np.linalg.norm(U, axis=1, keepdims=True)
        for u in U:
            assert in_hull(W, (1 - 1e-6) * eps * (L @ u))
        w_star = r.worst_wrench
        assert abs(math.sqrt(w_star @ Qm @ w_star) - eps) < 1e-9 * max(1.0, eps)
        assert in_hull(W, (1 - 1e-5) * w_star)
        assert not in_hull(W, (1 + 1e-5) * w_star)
        # support function: h(a) / sqrt(a^T Q^-1 a) >= eps for every a, = eps at the facet
        A = rng.standard_normal((20000, 6))
        h = np.max(A @ W.T, axis=1) / np.sqrt(np.einsum("ij,jk,ik->i", A, Qinv, A))
        assert h.min() >= eps * (1 - 1e-12)
        n = r.limiting_normal
        assert abs(np.max(W @ n) / math.sqrt(n @ Qinv @ n) - eps) < 1e-9


def test_thesis_Qw_equals_identity_after_rescaling(rng):
    """{w^T D^2 w <= eps^2} in hull(W)  <=>  the eps-ball in hull(W D)."""
    D = np.sqrt(np.diag(Q_THESIS))
    g = equator_grasp(radius=0.04)
    W = edge_wrenches(g)
    eps_q = epsilon_metric(g, Q_THESIS).epsilon
    eps_i = epsilon_from_wrenches(W * D).epsilon
    assert eps_q > 0 and abs(eps_q - eps_i) < 1e-12 * max(1, eps_i)


# ----- invariances ------------------------------------------------------------------
def test_scaling_Qw_by_k2_scales_epsilon_by_k(rng):
    g = fc_grasp(rng)
    for Q in (np.eye(6), Q_THESIS):
        e0 = epsilon_metric(g, Q).epsilon
        for k in (0.1, 3.0):
            # the ellipsoid {w^T k^2 Q w <= eps^2} is {w^T Q w <= (eps/k)^2}
            assert abs(epsilon_metric(g, k * k * Q).epsilon - k * e0) < 1e-10 * k


def test_rotation_and_translation_invariance(rng):
    g = fc_grasp(rng)
    e0 = epsilon_metric(g).epsilon
    for _ in range(3):
        R = random_rotation(rng)
        gr = [c.transformed(R, np.zeros(3)) for c in g]
        assert abs(epsilon_metric(gr).epsilon - e0) < 1e-10
    # translating the grasp and its torque reference point together changes nothing
    t = np.array([0.3, -1.0, 2.0])
    gt = [c.transformed(np.eye(3), t) for c in g]
    for Q in (None, Q_THESIS):
        ref = epsilon_metric(g, Q).epsilon
        assert abs(epsilon_metric(gt, Q, reference_point=t).epsilon - ref) < 1e-10
        # a geometry as the reference point: its centre
        obj = Sphere(t, 1.0)
        assert abs(epsilon_metric(gt, Q, reference_point=obj).epsilon - ref) < 1e-10
    # ... while the torque reference point matters
    assert abs(epsilon_metric(gt).epsilon - e0) > 1e-3


def test_removing_contacts_never_increases_epsilon(rng):
    for _ in range(3):
        g = fc_grasp(rng, n=5, mu=0.6)
        eps = {tuple(range(5)): epsilon_metric(g).epsilon}
        for k in (4, 3, 2, 1):
            for sub in itertools.combinations(range(5), k):
                eps[sub] = epsilon_metric([g[i] for i in sub]).epsilon
                for i in range(5):
                    sup = tuple(sorted(set(sub) | {i}))
                    if sup in eps:
                        assert eps[sub] <= eps[sup] + 1e-12
        assert all(eps[s] == 0.0 for s in eps if len(s) <= 2)  # 2 point contacts: rank 5


def test_more_edges_never_decrease_epsilon():
    """The 8-edge cone's unit edges include the 4-edge ones (same first tangent)."""
    e4 = epsilon_metric(equator_grasp(num_edges=4)).epsilon
    e8 = epsilon_metric(equator_grasp(num_edges=8)).epsilon
    e16 = epsilon_metric(equator_grasp(num_edges=16)).epsilon
    assert e4 < e8 <= e16 + 1e-12


# ----- no force closure: clear results, no crash ---------------------------------------
def test_two_frictionless_contacts_have_no_force_closure():
    g = [Contact([1, 0, 0], [-1, 0, 0], 0.0, 4), Contact([-1, 0, 0], [1, 0, 0], 0.0, 4)]
    r = epsilon_metric(g)
    assert not r.force_closure and r.epsilon == 0.0 and r.status == "degenerate"
    assert not force_closure_lp(g).force_closure
    assert not force_closure_conic(g).force_closure
    assert not is_force_closure([Contact(c.position, c.normal, 0.0, None) for c in g])


def test_degenerate_and_outside_cases():
    # two antipodal contacts with friction: no torque about their axis (rank 5)
    g2 = [Contact([1, 0, 0], [-1, 0, 0], 1.0, 4), Contact([-1, 0, 0], [1, 0, 0], 1.0, 4)]
    r = epsilon_metric(g2)
    assert not r.force_closure and r.rank == 5 and r.epsilon == 0.0
    lp = force_closure_lp(g2)
    assert lp.rank == 5 and not lp.force_closure and lp.margin > 0  # balanced, not spanning
    # three frictionless contacts on the equator: no torques at all
    assert epsilon_metric(equator_grasp(mu=0.0)).status == "degenerate"
    # all contacts on one side: every force has a negative x component
    side = []
    for y, z in ((0.2, 0.0), (-0.1, 0.17), (-0.1, -0.17)):
        p = np.array([math.sqrt(1 - y * y - z * z), y, z])
        side.append(Contact(p, -p, 0.3, 4))
    r = epsilon_metric(side)
    assert r.rank == 6 and r.status == "origin_outside" and r.signed_epsilon < 0
    assert r.epsilon == 0.0 and not r.force_closure
    assert not force_closure_lp(side).force_closure
    assert epsilon_metric([]).status == "empty"
    # origin on a facet: the cross-polytope shifted so that its facet sum(x) = 1 passes 0
    W = np.vstack([np.eye(6), -np.eye(6)]) - 1.0 / 6.0
    r = epsilon_from_wrenches(W)
    assert r.status == "origin_on_boundary" and not r.force_closure and r.epsilon == 0.0
    assert abs(r.signed_epsilon) < 1e-12
    r = epsilon_from_wrenches(W + 1e-3 / 6)  # pushed inside: force closure, eps = 1e-3/sqrt6
    assert r.force_closure and abs(r.epsilon - 1e-3 / math.sqrt(6)) < 1e-12


def test_qhull_failure_is_reported_not_raised(monkeypatch):
    from scipy.spatial import QhullError

    def boom(*args, **kwargs):
        raise QhullError("QH6154 Qhull precision error: initial simplex is flat")

    monkeypatch.setattr(quality_module, "ConvexHull", boom)
    r = epsilon_metric(equator_grasp())
    assert not r.force_closure and r.epsilon == 0.0 and r.status == "degenerate"
    assert "QH6154" in r.detail


def test_invalid_inputs():
    with pytest.raises(ValueError):
        epsilon_metric(equator_grasp(num_edges=None))  # second-order cones: use the bracket
    with pytest.raises(ValueError):
        epsilon_metric(equator_grasp(), -np.eye(6))
    with pytest.raises(ValueError):
        epsilon_metric(equator_grasp(), edge_normalization="unit_area")  # type: ignore[arg-type]


# ----- force closure by LP / SOCP -----------------------------------------------------------
def test_grasp_matrix_and_rank_margin(rng):
    P = rng.standard_normal((4, 3))
    F = rng.standard_normal((4, 3))
    r = np.array([0.1, 0.2, 0.3])
    G = grasp_matrix(P, r)
    expected = np.r_[F.sum(axis=0), np.sum(np.cross(P - r, F), axis=0)]
    np.testing.assert_allclose(G @ F.reshape(-1), expected, atol=1e-12)
    assert grasp_rank_margin(P[:2]) < 1e-12  # two points: rank 5 (Eq. 5.27a fails)
    assert grasp_rank_margin(P[:3]) > 1e-3


def test_force_closure_lp_agrees_with_qhull_sign(rng):
    counts = {True: 0, False: 0}
    for _ in range(150):
        n = int(rng.integers(2, 6))
        mu = float(rng.choice([0.0, 0.1, 0.3, 0.6, 1.0]))
        g = random_sphere_grasp(rng, n, mu, num_edges=int(rng.choice([3, 4, 6])))
        r = epsilon_metric(g)
        if r.rank == 6 and abs(r.signed_epsilon) < 1e-7:
            continue  # on the boundary: either answer is right
        lp = force_closure_lp(g)
        assert lp.force_closure == r.force_closure, (n, mu, r, lp)
        counts[r.force_closure] += 1
        if lp.force_closure:
            # the balancing forces: G f = 0 and each f_i inside its friction cone
            G = grasp_matrix([c.position for c in g])
            np.testing.assert_allclose(G @ lp.forces.reshape(-1), 0, atol=1e-8)
            for c, f in zip(g, lp.forces, strict=True):
                fn = f @ c.normal
                assert np.linalg.norm(f - fn * c.normal) <= c.mu * fn + 1e-9
    assert counts[True] > 20 and counts[False] > 20, counts


def test_conic_test_agrees_with_lp_on_linearized_contacts(rng):
    for _ in range(25):
        g = random_sphere_grasp(rng, int(rng.integers(3, 5)), float(rng.choice([0.2, 0.7])))
        r = epsilon_metric(g)
        if abs(r.signed_epsilon) < 1e-5:
            continue
        assert force_closure_conic(g).force_closure == force_closure_lp(g).force_closure


# ----- second-order cones ------------------------------------------------------------------
def _soc_support_epsilon(contacts, Qinv, a0) -> float:
    """Local minimum of h(a) = max_i a^T G_i c_i + mu |P_i G_i^T a| on a^T Q^-1 a = 1.

    h is the support function of the disc forces of Eq. (5.38) (c^T f = 1, |f_t| <= mu);
    any value of it is >= the true epsilon. SLSQP on the epigraph from a0.
    """
    Gs = []
    for c in contacts:
        G = np.vstack(
            [
                np.eye(3),
                np.array(
                    [
                        [0, -c.position[2], c.position[1]],
                        [c.position[2], 0, -c.position[0]],
                        [-c.position[1], c.position[0], 0],
                    ]
                ),
            ]
        )
        Gs.append((G, c.normal, np.eye(3) - np.outer(c.normal, c.normal), c.mu))

    def pieces(a):
        return np.array([a @ G @ n + mu * np.linalg.norm(P @ G.T @ a) for G, n, P, mu in Gs])

    x0 = np.r_[a0 / math.sqrt(a0 @ Qinv @ a0), 0.0]
    x0[-1] = pieces(x0[:6]).max()
    cons = [
        {"type": "ineq", "fun": lambda x: x[-1] - pieces(x[:6])},
        {"type": "eq", "fun": lambda x: x[:6] @ Qinv @ x[:6] - 1.0},
    ]
    res = minimize(
        lambda x: x[-1],
        x0,
        constraints=cons,
        method="SLSQP",
        options={"ftol": 1e-12, "maxiter": 500},
    )
    a = res.x[:6] / math.sqrt(res.x[:6] @ Qinv @ res.x[:6])
    return float(pieces(a).max())


@pytest.mark.parametrize("Q", [None, Q_THESIS], ids=["identity", "thesis_Qw"])
def test_soc_bracket_contains_the_support_function_minimum(Q):
    radius = 1.0 if Q is None else 0.04
    soc = equator_grasp(num_edges=None, radius=radius)
    br = soc_epsilon_bracket(soc, Q, max_edges=32, rtol=1e-4)
    assert br.force_closure is True and 0 < br.lower <= br.upper and br.num_edges == 32
    assert br.width < 0.01 * br.upper
    # the linearized 4-edge cone (unit normal edges) is inscribed: a lower bound
    lin4 = epsilon_metric(equator_grasp(radius=radius), Q, edge_normalization="unit_normal")
    assert lin4.epsilon <= br.lower
    if Q is None:
        assert abs(lin4.epsilon - 0.488447) < 5e-7
    Qinv = np.linalg.inv(np.eye(6) if Q is None else Q)
    inner = epsilon_metric([c.linearized(32) for c in soc], Q, edge_normalization="unit_normal")
    h_min = _soc_support_epsilon(soc, Qinv, inner.limiting_normal)
    assert br.lower - 1e-9 <= h_min <= br.upper + 1e-7, (br, h_min)


def test_soc_force_closure(rng):
    assert is_force_closure(equator_grasp(num_edges=None))
    two = [Contact([0, 0, 1], [0, 0, -1], 1.0, None), Contact([0, 0, -1], [0, 0, 1], 1.0, None)]
    res = force_closure_conic(two)
    assert res.rank == 5 and not res.force_closure
    # random grasps: the inscribed/circumscribed bracket decides, the SOCP must agree
    decided = 0
    for _ in range(20):
        g = random_sphere_grasp(rng, 3, float(rng.choice([0.1, 0.3, 0.6])), num_edges=None)
        br = soc_epsilon_bracket(g, max_edges=16)
        if br.force_closure is None:
            continue
        assert force_closure_conic(g).force_closure == br.force_closure
        decided += 1
        # the 4-edge inscribed cone: force closure implies that of the second-order cone
        if is_force_closure([c.linearized(4) for c in g]):
            assert br.force_closure
    assert decided >= 15


def _disc_support(contacts, A, samples=4096) -> np.ndarray:
    """Support function of the disc wrench set of Eq. (5.38) by sampling each disc's
    boundary (an inscribed 4096-gon): max over sampled forces f of a^T [f; p x f]."""
    t = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    W = []
    for c in contacts:
        n = c.normal
        t1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        F = n + c.mu * (np.cos(t)[:, None] * t1 + np.sin(t)[:, None] * t2)
        W.append(np.hstack([F, np.cross(c.position, F)]))
    return (np.atleast_2d(A) @ np.vstack(W).T).max(axis=1)


def test_soc_support_matches_sampled_discs(rng):
    g = random_sphere_grasp(rng, 3, 0.7, num_edges=None)
    A = rng.normal(size=(50, 6))
    h, grad = soc_support(g, A)
    sampled = _disc_support(g, A)
    assert np.all(sampled <= h + 1e-12)
    assert np.all(h - sampled <= 1e-6 * np.abs(A).sum(axis=1))
    # the gradient of a positively homogeneous function: h(a) = grad(a)^T a
    assert np.allclose(np.einsum("ij,ij->i", grad, A), h, atol=1e-12)


@pytest.mark.parametrize("Q", [None, Q_THESIS], ids=["identity", "thesis_Qw"])
def test_soc_epsilon_exact_between_finely_linearized_cones(rng, Q):
    radius = 1.0 if Q is None else 0.04
    grasps = [equator_grasp(num_edges=None, radius=radius)]
    while len(grasps) < 3:
        g = random_sphere_grasp(rng, 3, 0.8, num_edges=None, radius=radius)
        if soc_epsilon_bracket(g, Q, max_edges=8).force_closure:
            grasps.append(g)
    Qi = np.linalg.inv(np.eye(6) if Q is None else Q)
    for g in grasps:
        ex = soc_epsilon_exact(g, Q)
        los = [epsilon_metric([c.linearized(n) for c in g], Q, edge_normalization="unit_normal")
               .epsilon for n in (8, 16, 32)]
        hi = epsilon_metric([c.linearized(32, circumscribed=True) for c in g], Q,
                            edge_normalization="unit_normal").epsilon
        # nested inscribed linearizations increase towards eps from below, the circumscribed
        # one bounds it from above
        assert los[0] <= los[1] <= los[2] <= ex.epsilon + 1e-12 <= hi + 1e-9
        assert ex.epsilon - los[2] <= 0.02 * ex.epsilon
        # directions near the minimizer (sampled discs, an independent support function):
        # none has a smaller support ratio
        a = ex.direction
        A = a + 0.05 * np.linalg.norm(a) * rng.normal(size=(2000, 6))
        ratio = _disc_support(g, A, 2048) / np.sqrt(np.einsum("ij,jk,ik->i", A, Qi, A))
        assert ratio.min() >= ex.epsilon * (1 - 1e-5)
        # the returned direction attains eps (normalized, a^T Q^-1 a = 1)
        assert abs(a @ Qi @ a - 1.0) < 1e-9
        assert abs(soc_support(g, a)[0][0] - ex.epsilon) < 1e-12
        assert ex.lower <= ex.epsilon and ex.gap_rel >= 0


def test_soc_epsilon_exact_agrees_with_the_independent_support_minimum():
    soc = equator_grasp(num_edges=None, radius=0.04)
    inner = epsilon_metric([c.linearized(32) for c in soc], Q_THESIS,
                           edge_normalization="unit_normal")
    h_min = _soc_support_epsilon(soc, np.linalg.inv(Q_THESIS), inner.limiting_normal)
    assert abs(soc_epsilon_exact(soc, Q_THESIS).epsilon - h_min) <= 1e-7 * h_min
