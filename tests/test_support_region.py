"""Static support region (Eq. 5.43-5.45) against hpp-centroidal-dynamics and LP oracles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from oracles import (
    FEET_P_ORACLE,
    HANDS_P_ORACLE,
    contact_frame,
    hpp_equilibrium,
    hpp_tangent,
    inside_convex_polygon,
    lp_support_polygon,
    make_contacts,
    minus_gravity_wrench,
    same_vertex_sets,
    scene_arrays,
    shoelace,
    simplify_polygon,
)
from scipy.optimize import linprog

import cwslib
from cwslib.checks import support_region_lp

MASS = 50.0
Z = [0.0, 0.0, 1.0]
MINUS_X = [-1.0, 0.0, 0.0]


# --------------------------------------------------------------------------------------------
# (a) harness check: hpp reproduces its recorded robustness values (hpp-centroidal-dynamics
#     9.0.2, LP algorithm, four feet, mu 0.5, 50 kg)
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("com", "acc", "expected"),
    [
        ((0.02, 0.0, 0.8), None, 43.8716537186),
        ((0.0, 0.0, 0.8), None, 54.8395671483),
        ((0.09, 0.0, 0.8), None, 5.4839567148),
        ((0.11, 0.0, 0.8), None, -5.4839567148),
        ((0.02, 0.0, 0.8), (1.0, 0.0, 0.0), 21.0861210278),
    ],
)
def test_hpp_harness_robustness_values(hpp, com, acc, expected):
    eq = hpp_equilibrium(FEET_P_ORACLE, [Z] * 4, 0.5, MASS)
    args = (np.array(com),) if acc is None else (np.array(com), np.array(acc))
    status, value = eq.computeEquilibriumRobustness(*args)
    assert status == hpp.LP_status.LP_STATUS_OPTIMAL
    assert value == pytest.approx(expected, abs=1e-7)


def _min_multiplier(positions, normals, mu, wrench, angle0, frame):
    """max b0 s.t. G beta = wrench, beta >= b0 with unit generators at angle0 + k pi/2."""
    cols = []
    for p, n in zip(positions, normals, strict=True):
        n = np.asarray(n) / np.linalg.norm(n)
        if frame == "n_x_y":
            t1 = np.cross(n, [0.0, 1.0, 0.0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n, t1)
        else:  # cwslib's default frame
            t1, t2, _ = contact_frame(n)
        for k in range(4):
            t = angle0 + k * math.pi / 2
            g = n + mu * (math.cos(t) * t1 + math.sin(t) * t2)
            g /= np.linalg.norm(g)
            cols.append(np.concatenate([g, np.cross(p, g)]))
    G = np.array(cols).T
    m = G.shape[1]
    res = linprog(
        np.r_[np.zeros(m), -1.0],
        A_ub=np.hstack([-np.eye(m), np.ones((m, 1))]),
        b_ub=np.zeros(m),
        A_eq=np.hstack([G, np.zeros((6, 1))]),
        b_eq=wrench,
        bounds=[(None, None)] * (m + 1),
        method="highs",
    )
    assert res.status == 0
    return res.x[-1]


def test_hpp_generator_orientation(hpp):
    """hpp's robustness is a fixed multiple of the LP "largest minimal generator multiplier"
    only for generators at 45 + 90 k degrees in the frame (T1 = n x y, T2 = n x T1)."""
    rng = np.random.default_rng(7)
    P = np.array([[0.3, 0.0, 0.0], [-0.3, 0.1, 0.2], [0.0, 0.4, 0.5], [0.0, -0.3, 0.1]])
    N = np.array([[0.2, 0.1, 1.0], [0.3, -0.4, 1.0], [0.1, -1.0, 0.3], [0.1, 0.5, 1.0]])
    N = N / np.linalg.norm(N, axis=1, keepdims=True)
    mu = 0.8
    eq = hpp_equilibrium(P, N, mu, MASS)
    candidates = {
        ("45deg", "n_x_y"): [],
        ("0deg", "n_x_y"): [],
        ("45deg", "default"): [],
        ("0deg", "default"): [],
    }
    hpp_vals = []
    for _ in range(12):
        com = np.r_[rng.uniform(-0.3, 0.3, 2), 0.8]
        _, r = eq.computeEquilibriumRobustness(com)
        hpp_vals.append(r)
        w = minus_gravity_wrench(MASS, com)
        for angle, frame in candidates:
            a0 = math.pi / 4 if angle == "45deg" else 0.0
            candidates[(angle, frame)].append(_min_multiplier(P, N, mu, w, a0, frame))
    hpp_vals = np.array(hpp_vals)
    assert np.sum(hpp_vals > 0) >= 3, "need interior CoMs to discriminate orientations"

    def ratio_spread(vals):
        ratio = hpp_vals / np.array(vals)
        return np.ptp(ratio) / np.mean(np.abs(ratio))

    assert ratio_spread(candidates[("45deg", "n_x_y")]) < 1e-6
    for key in [("0deg", "n_x_y"), ("45deg", "default"), ("0deg", "default")]:
        assert ratio_spread(candidates[key]) > 1e-3, key


def test_hpp_tangent_reproduces_hpp_generators():
    """cwslib edges with hpp_tangent are the hpp generator set (45 deg in n x y, n x T1)."""
    for n in ([0, 0, 1.0], [-1.0, 0, 0], [0.3, -0.2, 0.9], [-0.8, 0.3, 0.2]):
        n = np.asarray(n) / np.linalg.norm(n)
        c = cwslib.Contact([0.0, 0.0, 0.0], n, 0.6, tangent=hpp_tangent(n))
        T1 = np.cross(n, [0, 1.0, 0])
        T1 /= np.linalg.norm(T1)
        T2 = np.cross(n, T1)
        expected = []
        for k in range(4):
            t = math.pi / 4 + k * math.pi / 2
            g = n + 0.6 * (math.cos(t) * T1 + math.sin(t) * T2)
            expected.append(g / np.linalg.norm(g))
        D = np.linalg.norm(c.edges[:, None] - np.array(expected)[None], axis=2)
        assert np.all(D.min(axis=1) < 1e-12)
        assert np.all(D.min(axis=0) < 1e-12)


# --------------------------------------------------------------------------------------------
# (b) static equilibrium membership against hpp's sign of robustness
# --------------------------------------------------------------------------------------------


def _agreement(eq, cws, polygon, coms, accs=None):
    """Count (compared, disagreements) between hpp and cwslib on the given CoMs."""
    compared, bad = 0, []
    for i, com in enumerate(coms):
        if accs is None:
            status, r = eq.computeEquilibriumRobustness(com)
            w = minus_gravity_wrench(MASS, com)
        else:
            status, r = eq.computeEquilibriumRobustness(com, accs[i])
            f = MASS * (accs[i] + np.array([0.0, 0.0, 9.81]))
            w = np.concatenate([f, np.cross(com, f)])
        if abs(r) < 1e-6:
            continue
        viol = float(cws.violation(w)[0])
        if abs(viol) < 1e-6 * np.linalg.norm(w):
            continue
        hpp_in = r > 0
        compared += 1
        if bool(cws.contains(w, tol=0.0)) != hpp_in:
            bad.append(("cws", com, r, viol))
        if polygon is not None and accs is None:
            d = inside_convex_polygon(polygon, com[:2])
            if abs(d) > 1e-6 and (d > 0) != hpp_in:
                bad.append(("polygon", com, r, d))
    return compared, bad


def test_feet_membership_matches_hpp(hpp):
    eq = hpp_equilibrium(FEET_P_ORACLE, [Z] * 4, 0.5, MASS)
    contacts = make_contacts(FEET_P_ORACLE, [Z] * 4, 0.5, tangents=hpp_tangent)
    cws = cwslib.contact_wrench_set(contacts)
    poly = cwslib.support_region(contacts, MASS)
    rng = np.random.default_rng(1)
    coms = np.c_[rng.uniform(-0.2, 0.2, 200), rng.uniform(-0.1, 0.1, 200), np.full(200, 0.8)]
    compared, bad = _agreement(eq, cws, poly, coms)
    assert compared > 150
    assert not bad, bad[:5]


def test_noncoplanar_membership_matches_hpp(hpp):
    rng = np.random.default_rng(2)
    total = 0
    inside = 0
    for k in range(6):
        P, N, mu = scene_arrays(rng)
        eq = hpp_equilibrium(P, N, mu, MASS, name=f"scene{k}")
        contacts = make_contacts(P, N, mu, tangents=hpp_tangent)
        cws = cwslib.contact_wrench_set(contacts)
        try:
            poly = cwslib.support_region(contacts, MASS)
        except cwslib.UnboundedRegionError:
            poly = None
        coms = np.c_[rng.uniform(-0.4, 0.7, 60), rng.uniform(-0.4, 0.4, 60),
                     rng.uniform(0.5, 1.0, 60)]
        compared, bad = _agreement(eq, cws, poly, coms)
        assert not bad, (k, bad[:5])
        total += compared
        inside += sum(eq.computeEquilibriumRobustness(c)[1] > 0 for c in coms)
        # dynamic wrenches: random CoM accelerations
        accs = rng.normal(0.0, 3.0, (40, 3))
        compared, bad = _agreement(eq, cws, None, coms[:40], accs)
        assert not bad, (k, "acc", bad[:5])
        total += compared
    assert total > 400
    assert inside > 20, "the random scenes should contain statically stable CoMs"


# --------------------------------------------------------------------------------------------
# (c) the 12-vertex static support polygon of the feet-and-hands stance with hpp's generator
#     orientation (recorded values; its edges are re-checked against hpp's equilibrium below)
# --------------------------------------------------------------------------------------------


def test_feet_and_hands_polygon_matches_hpp_values():
    P = FEET_P_ORACLE + HANDS_P_ORACLE
    N = [Z] * 4 + [MINUS_X] * 2
    contacts = make_contacts(P, N, 0.5, tangents=hpp_tangent)
    V = cwslib.support_region(contacts, MASS)
    assert len(V) == 12
    assert shoelace(V) == pytest.approx(0.15271544, abs=1e-7)
    assert V[:, 0].max() == pytest.approx(0.461204, abs=1e-6)
    assert V[:, 1].max() == pytest.approx(0.18919, abs=1e-5)
    assert V[:, 1].min() == pytest.approx(-0.18919, abs=1e-5)


def test_feet_and_hands_polygon_matches_hpp_boundary(hpp):
    """Points just inside/outside every polygon edge have the matching hpp sign."""
    P = FEET_P_ORACLE + HANDS_P_ORACLE
    N = [Z] * 4 + [MINUS_X] * 2
    contacts = make_contacts(P, N, 0.5, tangents=hpp_tangent)
    V = cwslib.support_region(contacts, MASS)
    eq = hpp_equilibrium(P, N, 0.5, MASS)
    c = V.mean(axis=0)
    for i in range(len(V)):
        mid = 0.5 * (V[i] + V[(i + 1) % len(V)])
        for s, expect in ((0.999, True), (1.001, False)):
            p = c + s * (mid - c)
            _, r = eq.computeEquilibriumRobustness(np.r_[p, 0.9])
            assert (r > 0) == expect, (i, s, r)


# --------------------------------------------------------------------------------------------
# 5. Known values and LP cross-checks
# --------------------------------------------------------------------------------------------


def test_feet_rectangle(feet):
    V = cwslib.support_region(feet, MASS)
    expected = np.array([[0.1, 0.05], [0.1, -0.05], [-0.1, 0.05], [-0.1, -0.05]])
    assert V.shape == (4, 2)
    assert same_vertex_sets(V, expected, tol=1e-9)
    assert shoelace(V) == pytest.approx(0.02, rel=1e-9)  # positive: counter-clockwise


@pytest.mark.parametrize(
    ("com", "expected"),
    [((0.0, 0.0), 0.05), ((0.07, 0.0), 0.03), ((0.2, 0.0), -0.1), ((0.0, 0.08), -0.03),
     ((0.13, 0.09), -0.05), ((0.05, 0.04, 0.9), 0.01)],
)
def test_feet_support_region_margin(feet, com, expected):
    assert cwslib.support_region_margin(feet, MASS, com) == pytest.approx(expected, abs=1e-9)


def test_support_region_independent_of_mass_when_unbounded(feet_and_hands):
    V1 = cwslib.support_region(feet_and_hands, 20.0)
    V2 = cwslib.support_region(feet_and_hands, 90.0)
    assert same_vertex_sets(simplify_polygon(V1), simplify_polygon(V2), tol=1e-7)


def test_support_region_matches_lp_random():
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(8):
        P, N, mu = scene_arrays(rng)
        contacts = make_contacts(P, N, mu)
        try:
            V_lp = lp_support_polygon(contacts, MASS)
        except OverflowError:
            with pytest.raises(cwslib.UnboundedRegionError):
                cwslib.support_region(contacts, MASS)
            continue
        V = cwslib.support_region(contacts, MASS)
        assert shoelace(V) > 0
        assert same_vertex_sets(simplify_polygon(V), V_lp, tol=1e-6), (V, V_lp)
        V_chk = simplify_polygon(support_region_lp(contacts, MASS))
        assert same_vertex_sets(simplify_polygon(V), V_chk, tol=1e-6)
        checked += 1
    assert checked >= 5


def test_squeezing_hands_support_region_is_unbounded(feet):
    """Hands squeezing along their common normal with friction can hold the robot anywhere:
    the static support region is the whole plane, so UnboundedRegionError is documented."""
    contacts = [
        *feet,
        cwslib.Contact([0.3, 0.3, 1.0], [-1.0, 0.0, 0.0], 0.5),
        cwslib.Contact([-0.3, 0.3, 1.0], [1.0, 0.0, 0.0], 0.5),
    ]
    with pytest.raises(OverflowError):
        lp_support_polygon(contacts, MASS)
    with pytest.raises(cwslib.UnboundedRegionError):
        support_region_lp(contacts, MASS)
    with pytest.raises(cwslib.UnboundedRegionError):
        cwslib.support_region(contacts, MASS)


def test_support_region_keeps_every_vertex_of_nearly_parallel_halfplanes():
    """Regression: float double description dropped three vertices of this stance's region
    (9.61 cm instead of 24.05 cm); the LP projection is the oracle."""
    from cwslib.checks import support_region_lp
    from cwslib.polygon import polygon_signed_distance

    P = [(0.2227, 0.2425, 0.0063), (0.2729, -0.2425, 0.0063), (-0.2122, 0.2425, 0.0063),
         (-0.2729, -0.2425, 0.0063)]
    N = [(0, 0.6402, 0.7682), (0, -0.6402, 0.7682), (0, 0.6402, 0.7682), (0, -0.6402, 0.7682)]
    cs = [cwslib.Contact(p, n, 0.8, 4, tangent=[1, 0, 0]) for p, n in zip(P, N, strict=True)]
    com = [0.00565, 0.0, 0.161]
    oracle = polygon_signed_distance(support_region_lp(cs, 2.5), com)
    assert cwslib.support_region_margin(cs, 2.5, com) == pytest.approx(oracle, abs=1e-6)
    assert oracle > 0.2
