"""Contact wrench set H-representation (Eq. 3.8, 4.3): closed forms, LP membership, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from oracles import (
    FEET_P_ORACLE,
    generators,
    lp_member,
    lp_support_polygon,
    make_contacts,
    minus_gravity_wrench,
    rectangle_cwc,
    rotation_from_quaternion,
    same_vertex_sets,
    scene_arrays,
    simplify_polygon,
    transform,
)

import cwslib
from cwslib.checks import wrench_in_cws_lp

Z = [0.0, 0.0, 1.0]


def _unit_rows(M):
    M = np.asarray(M, dtype=float)
    return M / np.linalg.norm(M, axis=1, keepdims=True)


def _rows_match(A, B, tol=1e-8):
    """Every unit row of A equals some unit row of B and vice versa."""
    C = _unit_rows(A) @ _unit_rows(B).T
    return bool(np.all(C.max(axis=1) > 1 - tol) and np.all(C.max(axis=0) > 1 - tol))


def _random_wrenches(contacts, rng, n, noise=0.0):
    """Random generator combinations (members) plus noise: mixes members and non-members."""
    V, _ = generators(contacts)
    W = []
    for _ in range(n):
        lam = np.zeros(V.shape[1])
        start = 0
        for c in contacts:
            k = c.num_edges
            if c.max_force is None:
                lam[start:start + k] = 100.0 * rng.exponential(size=k)
            else:
                lam[start:start + k] = rng.uniform() * rng.dirichlet(np.ones(k))
            start += k
        w = V @ lam
        size = rng.uniform(0.0, 0.6) * np.linalg.norm(w) + rng.uniform(0.0, noise)
        W.append(w + size * rng.normal(size=6) / 2.5)
    return np.array(W)


def _compare_membership(contacts, W, cws, use_checks=True):
    """(#compared, #inside) after asserting cwslib agrees with the LP oracles off the boundary."""
    compared = inside = 0
    viol = cws.violation(W)
    for w, v in zip(W, viol, strict=True):
        if abs(v) < 1e-6 * max(1.0, np.linalg.norm(w)):
            continue
        mine = lp_member(contacts, w)
        assert bool(v <= 0) == mine, (w, v, mine)
        if use_checks:
            assert wrench_in_cws_lp(contacts, w) == mine, w
        compared += 1
        inside += mine
    return compared, inside


# --------------------------------------------------------------------------------------------
# 2. Closed-form wrench cone of a rectangular foot (Caron, Pham, Nakamura 2015)
# --------------------------------------------------------------------------------------------


def _foot(X, Y, mu, centre=(0.0, 0.0, 0.0), R=None):
    """Four corner contacts whose square pyramids are |f_x|, |f_y| <= mu f_z (foot frame)."""
    R = np.eye(3) if R is None else R
    c = np.asarray(centre, dtype=float)
    return [
        cwslib.Contact(
            c + R @ [sx * X, sy * Y, 0.0],
            R @ [0.0, 0.0, 1.0],
            mu * math.sqrt(2.0),
            tangent=R @ [1.0, 1.0, 0.0],
        )
        for sx in (1.0, -1.0)
        for sy in (1.0, -1.0)
    ]


@pytest.mark.parametrize(("X", "Y", "mu"), [(0.1, 0.05, 0.6), (0.12, 0.07, 0.3), (0.05, 0.05, 1.0)])
def test_closed_form_rows_are_the_true_facets(X, Y, mu):
    """Oracle self-check: each closed-form row is valid on every generator and tight on a
    5-dimensional set of them, i.e. a facet of cone(generators); none is redundant."""
    U = rectangle_cwc(X, Y, mu)
    V, _ = generators(_foot(X, Y, mu))
    M = U @ V
    assert M.max() < 1e-12
    for row in M:
        assert np.linalg.matrix_rank(V[:, np.abs(row) < 1e-12]) == 5
    assert len({tuple(np.round(r, 9)) for r in _unit_rows(U)}) == 16


@pytest.mark.parametrize(("X", "Y", "mu"), [(0.1, 0.05, 0.6), (0.12, 0.07, 0.3), (0.05, 0.05, 1.0)])
def test_rectangle_cwc_matches_closed_form(X, Y, mu):
    cws = cwslib.contact_wrench_set(_foot(X, Y, mu))
    U = rectangle_cwc(X, Y, mu)
    assert cws.A.shape == (16, 6)
    np.testing.assert_allclose(cws.b, 0.0, atol=1e-9)
    assert _rows_match(cws.A, U)


def test_rectangle_cwc_membership_random():
    X, Y, mu = 0.1, 0.05, 0.6
    cws = cwslib.contact_wrench_set(_foot(X, Y, mu))
    U = rectangle_cwc(X, Y, mu)
    rng = np.random.default_rng(11)
    W = rng.normal(size=(2000, 6)) * [0.5, 0.5, 1.0, 0.05, 0.08, 0.05]
    W[:, 2] = np.abs(W[:, 2]) + 0.2
    slack = (_unit_rows(U) @ W.T).max(axis=0)
    keep = np.abs(slack) > 1e-9
    truth = slack[keep] <= 0
    got = cws.contains(W[keep], tol=0.0)
    assert 0.1 < truth.mean() < 0.9
    np.testing.assert_array_equal(got, truth)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_moved_rectangle_cwc_matches_transformed_closed_form(seed):
    """A foot at c rotated by R: rows U T(c, R)^-1 in world-origin wrench coordinates."""
    rng = np.random.default_rng(seed)
    X, Y, mu = 0.11, 0.06, 0.5
    R = rotation_from_quaternion(rng.normal(size=4))
    centre = rng.uniform(-1.0, 1.0, 3)
    U = rectangle_cwc(X, Y, mu) @ np.linalg.inv(transform(centre, R))
    cws = cwslib.contact_wrench_set(_foot(X, Y, mu, centre, R))
    assert cws.A.shape == (16, 6)
    np.testing.assert_allclose(cws.b, 0.0, atol=1e-8)
    assert _rows_match(cws.A, U, tol=1e-7)
    # membership: wrench of a force at a random point of the foot (inside the sole area)
    W = rng.normal(size=(500, 6)) * [1, 1, 1, 0.1, 0.1, 0.1]
    W = W @ transform(centre, R).T  # local wrenches about the centre -> world origin
    slack = (_unit_rows(U) @ W.T).max(axis=0)
    keep = np.abs(slack) > 1e-7
    np.testing.assert_array_equal(cws.contains(W[keep], tol=0.0), slack[keep] <= 0)


# --------------------------------------------------------------------------------------------
# LP membership on random non-coplanar sets (and the LP checker against an own LP)
# --------------------------------------------------------------------------------------------


def test_membership_matches_lp_noncoplanar():
    rng = np.random.default_rng(5)
    compared = inside = 0
    for _ in range(4):
        P, N, mu = scene_arrays(rng)
        contacts = make_contacts(P, N, mu, tangents=lambda n: rng.normal(size=3))
        cws = cwslib.contact_wrench_set(contacts)
        c, i = _compare_membership(contacts, _random_wrenches(contacts, rng, 60), cws)
        compared += c
        inside += i
    assert compared > 200
    assert 20 < inside < compared - 20


@pytest.mark.parametrize(
    "q",
    [[0.0, 1.0, 0.03125, 1e-07], [0.0, 0.0, 1.0, 1e-07], [0.03125, -1.0, 0.0, 1e-07],
     [0.0, 1.0, 0.0, 0.0], [0.3, -0.5, 0.2, 0.7]],
)
def test_rotated_stance_cws_matches_lp(feet_and_hands, q):
    """The feet-and-hands stance of tests/oracles.py after a rotation (some with matrix
    entries ~1e-7, near cdd's float zero tolerance): the CWS must still be computed, with the
    same facet count as the unrotated stance and LP-consistent membership."""
    R = rotation_from_quaternion(q)
    moved = [c.transformed(R, [0.0, 0.0, 0.0]) for c in feet_and_hands]
    n_facets = cwslib.contact_wrench_set(feet_and_hands).num_facets
    cws = cwslib.contact_wrench_set(moved)
    W = _random_wrenches(moved, np.random.default_rng(14), 120)
    compared, inside = _compare_membership(moved, W, cws, use_checks=False)
    assert compared > 100
    assert cws.num_facets == n_facets


@pytest.mark.parametrize("angle", [1e-7, 1e-5, 1e-3, 1e-1])
@pytest.mark.parametrize("stance", ["feet", "feet_and_hands"])
def test_slightly_tilted_stance_cws_matches_lp(feet, feet_and_hands, stance, angle):
    """Tilting a whole stance about the x axis by a small angle (as measured contact normals
    are never exactly vertical) changes nothing but the frame: same facet count, and
    membership agreeing with the LP."""
    contacts = feet if stance == "feet" else feet_and_hands
    R = rotation_from_quaternion([math.cos(angle / 2), math.sin(angle / 2), 0.0, 0.0])
    moved = [c.transformed(R, [0.0, 0.0, 0.0]) for c in contacts]
    n_facets = cwslib.contact_wrench_set(contacts).num_facets
    cws = cwslib.contact_wrench_set(moved)
    W = _random_wrenches(moved, np.random.default_rng(15), 100)
    compared, _ = _compare_membership(moved, W, cws, use_checks=False)
    assert compared > 80
    assert cws.num_facets == n_facets


# --------------------------------------------------------------------------------------------
# 7. Errors and lineality
# --------------------------------------------------------------------------------------------


def test_empty_contact_set_raises():
    with pytest.raises(cwslib.EmptyContactSetError):
        cwslib.contact_wrench_set([])
    with pytest.raises(cwslib.EmptyContactSetError):
        cwslib.cws_margin([], np.zeros(6), np.zeros(3))
    with pytest.raises(cwslib.EmptyContactSetError):
        cwslib.support_region([], 50.0)


def test_single_point_contact_is_degenerate():
    c = cwslib.Contact([0.1, 0.2, 0.0], Z, 0.5)
    with pytest.raises(cwslib.DegenerateWrenchSetError):
        cwslib.contact_wrench_set([c])
    with pytest.raises(cwslib.DegenerateWrenchSetError):
        cwslib.cws_margin([c], minus_gravity_wrench(1.0, [0.1, 0.2, 0.5]), [0.1, 0.2, 0.5])


def test_collinear_contacts_are_degenerate():
    cs = [cwslib.Contact([x, 0.0, 0.0], Z, 0.7, num_edges=6) for x in (-0.1, 0.0, 0.2)]
    with pytest.raises(cwslib.DegenerateWrenchSetError):
        cwslib.contact_wrench_set(cs)


def test_second_order_cone_needs_linearization(feet):
    soc = cwslib.Contact([0.4, 0.0, 1.0], [-1.0, 0.0, 0.0], 0.5, num_edges=None)
    with pytest.raises(ValueError, match="second-order"):
        cwslib.contact_wrench_set([*feet, soc])


def test_frictionless_opposing_hands_lineality(feet):
    """Hands facing each other along x at the same height: the CWS contains the line
    spanned by the squeeze wrench [x; p x x] (a non-pointed cone)."""
    p = np.array([0.3, 0.3, 1.0])
    q = np.array([-0.3, 0.3, 1.0])
    hands = [cwslib.Contact(p, [-1.0, 0.0, 0.0], 0.0), cwslib.Contact(q, [1.0, 0.0, 0.0], 0.0)]
    contacts = [*feet, *hands]
    cws = cwslib.contact_wrench_set(contacts)
    line = np.concatenate([[1.0, 0.0, 0.0], np.cross(p, [1.0, 0.0, 0.0])])
    np.testing.assert_allclose(cws.A @ line, 0.0, atol=1e-9)
    w0 = minus_gravity_wrench(50.0, [0.0, 0.0, 0.9])
    for s in (-1e4, -10.0, 10.0, 1e4):
        assert lp_member(contacts, w0 + s * line)
        assert cws.contains(w0 + s * line)
    W = _random_wrenches(contacts, np.random.default_rng(8), 150)
    compared, inside = _compare_membership(contacts, W, cws)
    assert compared > 120
    assert 10 < inside < compared - 10


@pytest.mark.parametrize("case", ["squeezing_hands", "force_closure_grasp"])
def test_whole_space_cws_is_not_reported_degenerate(feet, case):
    """With friction, hands squeezing along their common normal (or a force-closure grasp of
    unbounded cones) generate every wrench: the CWS is all of R^6. That set has an interior,
    so DegenerateWrenchSetError ("no interior") is wrong; every wrench must be contained."""
    if case == "squeezing_hands":
        contacts = [
            *feet,
            cwslib.Contact([0.3, 0.3, 1.0], [-1.0, 0.0, 0.0], 0.5),
            cwslib.Contact([-0.3, 0.3, 1.0], [1.0, 0.0, 0.0], 0.5),
        ]
    else:
        contacts = [
            cwslib.Contact([math.cos(a), math.sin(a), 0.0], [-math.cos(a), -math.sin(a), 0.0],
                           1.0, tangent=Z)
            for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)
        ]
    basis = np.vstack([np.eye(6), -np.eye(6)])
    assert all(lp_member(contacts, 100.0 * e) for e in basis), "oracle: CWS is all of R^6"
    cws = cwslib.contact_wrench_set(contacts)
    W = np.random.default_rng(9).normal(size=(50, 6)) * 300.0
    assert np.all(cws.contains(W))


# --------------------------------------------------------------------------------------------
# 8. Bounded contacts (Eq. 3.3, 3.7)
# --------------------------------------------------------------------------------------------


def _bounded_hands(max_force, mu=0.5):
    return [
        cwslib.Contact(p, [-1.0, 0.0, 0.0], mu, max_force=max_force)
        for p in ([0.4, 0.2, 1.0], [0.4, -0.2, 1.0])
    ]


def test_bounded_hands_membership_matches_lp(feet):
    contacts = [*feet, *_bounded_hands(100.0)]
    cws = cwslib.contact_wrench_set(contacts)
    assert np.any(cws.b > 1e-6), "bounded contacts give offset facets"
    W = _random_wrenches(contacts, np.random.default_rng(12), 200)
    compared, inside = _compare_membership(contacts, W, cws)
    assert compared > 180
    assert 15 < inside < compared - 15


def test_all_bounded_membership_matches_lp():
    """A three-finger grasp with unit force bounds: a polytope containing 0 in its interior."""
    contacts = [
        cwslib.Contact([math.cos(a), math.sin(a), 0.0], [-math.cos(a), -math.sin(a), 0.0], 1.0,
                       max_force=1.0, tangent=Z)
        for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)
    ]
    cws = cwslib.contact_wrench_set(contacts)
    assert np.all(cws.b > 0)
    W = _random_wrenches(contacts, np.random.default_rng(13), 150, noise=3.0)
    compared, inside = _compare_membership(contacts, W, cws)
    assert compared > 140
    assert 15 < inside < compared - 15


def test_bounded_hands_support_region_depends_on_mass(feet):
    contacts = [*feet, *_bounded_hands(60.0)]
    regions = {}
    for mass in (10.0, 40.0, 90.0):
        V = cwslib.support_region(contacts, mass)
        V_lp = lp_support_polygon(contacts, mass)
        assert same_vertex_sets(simplify_polygon(V), V_lp, tol=1e-6), (mass, V, V_lp)
        regions[mass] = V_lp
    assert regions[10.0][:, 0].max() > regions[40.0][:, 0].max() + 0.05
    assert regions[40.0][:, 0].max() > regions[90.0][:, 0].max() + 0.05
    # unbounded hands: the region is the same for every mass
    free = [*feet, *(cwslib.Contact(c.position, c.normal, c.mu) for c in _bounded_hands(1.0))]
    assert same_vertex_sets(
        lp_support_polygon(free, 10.0), simplify_polygon(cwslib.support_region(free, 90.0))
    )


def test_feet_only_region_matches_lp_polygon():
    """Sanity check of the own LP polygon oracle on the known rectangle."""
    contacts = [cwslib.Contact(p, Z, 0.5) for p in FEET_P_ORACLE]
    V = lp_support_polygon(contacts, 50.0)
    expected = [[0.1, 0.05], [0.1, -0.05], [-0.1, 0.05], [-0.1, -0.05]]
    assert same_vertex_sets(V, expected, tol=1e-9)
