"""SOS lower bound of the grasp epsilon (Eq. 5.41/5.42) and grasp optimization (Alg. 1, 2).

The exact metric used for comparison is computed in this file from scratch: qhull on the
hand-built wrenches [e; (p - c) x e] of the unit-length edges (the convention of Eq. 5.37 and
of the thesis code), eps = min over facets of -b / sqrt(n^T Q_w^-1 n). It is anchored by
0.345384, the metric of 3 contacts at 0/120/240 deg on the unit sphere's equator (mu = 1,
4 unit-length edges, one pair along +-z, Q_w = I): qhull on those 12 hand-built wrenches gives
0.3453842 (as in test_grasp_quality.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from cwslib.contacts import Contact
from cwslib.grasp import Sphere, soc_epsilon_bracket
from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.bisection import binary_search
from cwslib.grasp.examples import POLYHEDRON_Q_W, SPHERE_Q_W, diamond_polyhedron
from cwslib.grasp.records import TABLE_COLUMNS, pairwise_angles
from cwslib.grasp.sos_bound import grasp_epsilon_sos
from cwslib.grasp.synthesis import synthesize_force_closure

SPHERE = Sphere([0.0, 0.0, 0.0], 0.04)


def exact_eps(contacts, Q, centre=(0.0, 0.0, 0.0)) -> float:
    centre = np.asarray(centre, dtype=float)
    V = np.array([np.r_[e, np.cross(c.position - centre, e)] for c in contacts for e in c.edges])
    hull = ConvexHull(V)
    N, b = hull.equations[:, :6], hull.equations[:, 6]
    vals = -b / np.sqrt(np.einsum("ij,jk,ik->i", N, np.linalg.inv(Q), N))
    return float(vals.min())


def sphere_point(az_deg: float, el_deg: float) -> np.ndarray:
    a, e = math.radians(az_deg), math.radians(el_deg)
    return SPHERE.surface_point([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])


def poor_sphere_grasp(num_edges):
    return [
        SPHERE.contact(sphere_point(az, el), 1.0, num_edges)
        for az, el in [(0, 10), (95, -15), (215, 20)]
    ]


def test_exact_oracle_of_the_equator_grasp():
    out = []
    for k in range(3):
        t = 2 * np.pi * k / 3
        u = np.array([math.cos(t), math.sin(t), 0.0])
        out.append(Contact(u, -u, 1.0, 4, tangent=[0.0, 0.0, 1.0]))
    assert exact_eps(out, np.eye(6)) == pytest.approx(0.345384, abs=1e-6)
    # the symmetric grasp is the hardest case for l0 = 1 (many touching facets)
    cert = grasp_epsilon_sos(out, np.eye(6))
    assert 0.97 * 0.345384 <= cert.eps <= 0.345384 * (1 + 1e-6)


def test_sos_bound_below_and_within_3_percent_on_random_sphere_grasps():
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 5:
        contacts = SPHERE.contacts(SPHERE.sample_surface(3, rng), 1.0, 4)
        V = np.array([np.r_[e, np.cross(c.position, e)] for c in contacts for e in c.edges])
        if np.linalg.matrix_rank(V - V.mean(axis=0)) < 6:
            continue
        ex = exact_eps(contacts, SPHERE_Q_W)
        if ex <= 1e-2:
            continue
        cert = grasp_epsilon_sos(contacts, SPHERE_Q_W, reference_point=SPHERE)
        # below the exact metric up to the SDP's tolerance, and within 3 %
        assert cert.eps <= ex * (1 + 1e-6) + 1e-8
        assert cert.eps >= 0.97 * ex
        checked += 1


def test_sos_bound_is_not_positive_without_force_closure():
    p = SPHERE.surface_point([1.0, 0.0, 0.0])
    contacts = [SPHERE.contact(p, 1.0, 4), SPHERE.contact(sphere_point(20, 0), 1.0, 4)]
    cert = grasp_epsilon_sos(contacts, SPHERE_Q_W, reference_point=SPHERE)
    assert cert.eps <= 1e-6


def test_second_order_sos_bound_within_the_bracket():
    contacts = poor_sphere_grasp(None)
    br = soc_epsilon_bracket(contacts, SPHERE_Q_W, reference_point=SPHERE)
    cert = grasp_epsilon_sos(contacts, SPHERE_Q_W, reference_point=SPHERE)
    assert cert.model == "second_order"
    assert cert.eps <= br.upper * (1 + 1e-6)
    assert cert.eps >= 0.97 * br.lower


def _nondecreasing(xs, rtol=1e-9):
    return all(b >= a * (1 - rtol) for a, b in zip(xs, xs[1:], strict=False))


def spread(contacts) -> float:
    return float(np.sum(np.abs(pairwise_angles(contacts, SPHERE.centre) - 120.0)))


def test_bilinear_alternation_linearized_increases_and_spreads_contacts():
    init = poor_sphere_grasp(4)
    res = bilinear_alternation(SPHERE, init, SPHERE_Q_W, max_iterations=3)
    assert len(res.history) >= 3
    assert all(h.accepted for h in res.history)
    eps_sos, eps_ex = res.eps_sos, res.eps_exact
    assert _nondecreasing(eps_sos) and _nondecreasing(eps_ex)
    assert eps_sos[-1] > 1.05 * eps_sos[0]
    # the recorded exact values are the metric of the recorded contacts
    for h in res.history:
        assert h.eps_exact == pytest.approx(exact_eps(h.contacts, SPHERE_Q_W), rel=1e-9)
        assert h.eps_sos <= h.eps_exact * (1 + 1e-6)
        assert max(SPHERE.distance_to_surface(c.position) for c in h.contacts) <= 1e-6
    # the contacts spread towards 120 degrees apart
    assert spread(res.contacts) < spread(init) - 5.0
    rows = res.table_rows()
    assert len(rows) == 3 * len(res.history)
    assert tuple(rows[0]) == TABLE_COLUMNS


def test_bilinear_alternation_second_order_does_not_decrease():
    init = poor_sphere_grasp(None)
    res = bilinear_alternation(SPHERE, init, SPHERE_Q_W, max_iterations=1)
    assert _nondecreasing(res.eps_sos) and _nondecreasing(res.eps_exact)
    assert res.eps_sos[-1] > res.eps_sos[0]
    for h in res.history:
        br = soc_epsilon_bracket(h.contacts, SPHERE_Q_W, reference_point=SPHERE)
        assert h.eps_sos <= br.upper * (1 + 1e-6)
    assert res.table_rows()[0]["num_edges"] is None


def test_binary_search_increases_epsilon_on_the_diamond():
    geom = diamond_polyhedron()
    init = synthesize_force_closure(geom, 4, 1.0, 4, Q_w=POLYHEDRON_Q_W, seeds=[0]).contacts
    assert len(init) == 4
    res = binary_search(geom, init, POLYHEDRON_Q_W, max_steps=2, upper_factor=1.3,
                        variant="reduced")
    ex0 = exact_eps(init, POLYHEDRON_Q_W)
    assert res.history[0].eps_exact == pytest.approx(ex0, rel=1e-9)
    assert _nondecreasing(res.eps_sos) and _nondecreasing(res.eps_exact)
    assert exact_eps(res.contacts, POLYHEDRON_Q_W) > 1.02 * ex0
    assert res.eps_sos[-1] > 1.02 * res.eps_sos[0]
    for c in res.contacts:
        assert geom.distance_to_surface(c.position) <= 1e-6
    lo, hi = res.bracket
    assert lo == pytest.approx(res.eps_sos[-1])
    assert any(h.trial_eps is not None for h in res.history[1:])


def test_the_package_exports_algorithms_1_and_2():
    import cwslib.grasp

    assert cwslib.grasp.bilinear_alternation is bilinear_alternation
    assert cwslib.grasp.binary_search is binary_search


def _cube_start():
    """4 contacts on a cube, two of them on the +x facet: moving one to the -y facet (the
    only one pushing +y) raises the epsilon metric (0.2055 -> 0.2995, best of a 7 x 7 grid on
    that facet); sliding within the facets raises it too (0.32 by the joint search), so this
    start does not force a crossing."""
    from cwslib.polyhedron import ConvexPolyhedron

    w = 0.05
    V = np.array([[sx, sy, sz] for sx in (-w, w) for sy in (-w, w) for sz in (-w, w)])
    cube = ConvexPolyhedron(V, shrink=0.2, centre=np.zeros(3))
    pts = [(w, 0.01, 0.02), (w, -0.02, -0.01), (-w, 0.0, 0.0), (0.0, w, 0.0)]
    normals = [(-1, 0, 0), (-1, 0, 0), (1, 0, 0), (0, -1, 0)]
    return cube, [Contact(np.array(p), np.array(n, float), 1.0, 4)
                  for p, n in zip(pts, normals, strict=True)]


def _joint_search(geom, start, steps):
    return binary_search(geom, start, POLYHEDRON_Q_W, max_steps=steps, variant="joint",
                         multipliers="scaled", warm_start=True, upper_factor=1.1,
                         regrow_upper=True, rtol=0.002, bmi_iterations=15)


@pytest.mark.slow
def test_joint_binary_search_raises_eps_on_the_cube():
    """Algorithm 2 with the multipliers searched (l2 = s l2_ref), warm-started BMIs and levels
    at most 10 % above the incumbent: certified levels rise (exact eps by this file's qhull)."""
    cube, start = _cube_start()
    res = _joint_search(cube, start, 3)
    assert res.variant == "joint" and res.levels_converged >= 2
    e0, e1 = exact_eps(start, POLYHEDRON_Q_W), exact_eps(res.contacts, POLYHEDRON_Q_W)
    assert e1 >= 1.05 * e0
    assert res.eps_sos[-1] <= e1 * (1 + 1e-6)
    assert max(cube.distance_to_surface(c.position) for c in res.contacts) <= 1e-6


W_SMALL = 0.05
"""Half side of the cube of the facet-crossing test (admissible squares of half side 5 mm)."""


def _small_region_cube():
    """A cube with shrink 0.9: each facet's admissible region is a square of half side
    0.1 w about its centre, so contacts barely slide; the facet assignment decides eps."""
    from cwslib.polyhedron import ConvexPolyhedron

    w = W_SMALL
    V = np.array([[sx, sy, sz] for sx in (-w, w) for sy in (-w, w) for sz in (-w, w)])
    return ConvexPolyhedron(V, shrink=0.9, centre=np.zeros(3))


def _face_contact(n, uv, twist):
    """A contact on the cube facet of outward normal ``n`` (hand-built, not cwslib): in-plane
    offset ``uv`` clipped to the admissible square, cone edge 0 rotated by ``twist``."""
    n = np.asarray(n, float)
    a = int(np.argmax(np.abs(n)))
    u, v = np.eye(3)[(a + 1) % 3], np.eye(3)[(a + 2) % 3]
    uv = np.clip(uv, -0.1 * W_SMALL, 0.1 * W_SMALL)
    p = W_SMALL * n + uv[0] * u + uv[1] * v
    return Contact(p, -n, 1.0, 4, tangent=np.cos(twist) * u + np.sin(twist) * v)


def _best_on_facets(normals, starts=4, seed=0) -> float:
    """Largest exact eps (this file's qhull) over placements and cone twists with every
    contact kept on its facet's admissible square: Nelder-Mead from random starts."""
    from scipy.optimize import minimize

    def score(x):
        cs = [_face_contact(n, x[3 * i:3 * i + 2], x[3 * i + 2]) for i, n in enumerate(normals)]
        try:
            return -max(0.0, exact_eps(cs, POLYHEDRON_Q_W))
        except Exception:  # degenerate hull
            return 0.0

    rng = np.random.default_rng(seed)
    best = 0.0
    for _ in range(starts):
        x0 = np.concatenate([np.r_[rng.uniform(-0.1, 0.1, 2) * W_SMALL, rng.uniform(0, np.pi / 2)]
                             for _ in normals])
        r = minimize(score, x0, method="Nelder-Mead", options={"maxfev": 1500})
        best = max(best, -r.fun)
    return best


@pytest.mark.slow
def test_joint_binary_search_moves_a_contact_to_another_facet():
    """Two contacts on +x, one on -x, one on +y of a cube whose admissible squares are small:
    no placement on those facets beats about 0.213 (qhull over placements); moving a +x
    contact to -y allows about 0.35. Exceeding the on-facet optimum by 5 % needs a crossing,
    which the warm-started sequential SDP alone never makes (it stays on its facets);
    Algorithm 2 with the facet search (facet_candidates) makes it."""
    from cwslib.grasp.records import facets_of

    X, mX, Y, mY = (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)
    on_facets = _best_on_facets([X, X, mX, Y])
    moved_best = _best_on_facets([mY, X, mX, Y])
    assert moved_best > 1.3 * on_facets  # the premise: the neighbouring facet is better
    cube = _small_region_cube()
    start = [_face_contact(X, (0.002, 0.003), 0.0), _face_contact(X, (-0.003, -0.002), 0.0),
             _face_contact(mX, (0.0, 0.0), 0.0), _face_contact(Y, (0.0, 0.0), 0.0)]
    assert 0 < exact_eps(start, POLYHEDRON_Q_W) <= on_facets
    res = binary_search(cube, start, POLYHEDRON_Q_W, max_steps=3, variant="joint",
                        multipliers="scaled", warm_start=True, upper_factor=1.1,
                        regrow_upper=True, rtol=0.002, bmi_iterations=15, facet_candidates=2)
    f0, f1 = facets_of(cube, start), facets_of(cube, res.contacts)
    assert sum(a != b for a, b in zip(f0, f1, strict=True)) >= 1 and res.facet_moves >= 1
    e1 = exact_eps(res.contacts, POLYHEDRON_Q_W)
    assert e1 >= 1.05 * on_facets
    assert res.eps_sos[-1] <= e1 * (1 + 1e-6)
    assert max(cube.distance_to_surface(c.position) for c in res.contacts) <= 1e-6


def test_facet_moves_rank_single_contact_moves_by_the_exact_metric():
    from cwslib.grasp.facet_search import adjacent_facets, facet_moves

    cube = _small_region_cube()
    adj = adjacent_facets(cube)
    assert all(len(a) == 4 for a in adj)  # a cube facet borders 4 others, not its opposite
    for k, a in enumerate(adj):
        assert all(abs(cube.facet_normals[k] @ cube.facet_normals[j]) < 1e-9 for j in a)
    X, mX, Y = (1, 0, 0), (-1, 0, 0), (0, 1, 0)
    start = [_face_contact(X, (0.002, 0.003), 0.0), _face_contact(X, (-0.003, -0.002), 0.0),
             _face_contact(mX, (0.0, 0.0), 0.0), _face_contact(Y, (0.0, 0.0), 0.0)]
    moves = facet_moves(cube, start, POLYHEDRON_Q_W)
    assert len(moves) >= 1
    vals = [exact_eps(m.contacts, POLYHEDRON_Q_W) for m in moves]
    np.testing.assert_allclose(vals, [m.eps_exact for m in moves], rtol=1e-6)
    assert vals == sorted(vals, reverse=True)
    for m in moves:
        c = m.contacts[m.contact]
        assert cube.facet_index(c.position) == m.target != m.source
        assert cube.distance_to_surface(c.position) <= 1e-9


def test_reduced_binary_search_is_a_named_option():
    with pytest.raises(ValueError, match="joint"):
        binary_search(diamond_polyhedron(), [], POLYHEDRON_Q_W, variant="other")


def even_equator_grasp() -> list[Contact]:
    """3 contacts at 0/120/240 deg on the equator, edge 0 tangent horizontal (hand-built)."""
    out = []
    for az in np.radians([0.0, 120.0, 240.0]):
        u = np.array([np.cos(az), np.sin(az), 0.0])
        out.append(Contact(SPHERE.radius * u, -u, 1.0, 4,
                           tangent=np.array([-np.sin(az), np.cos(az), 0.0])))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("start", ["fc", "degenerate"])
def test_alternation_reaches_the_even_grasp(start):
    """Fig. 5-15: the 3 contacts end within 5 deg of 120 deg apart and the exact eps within 2 %
    of the even grasp's (the best 3-contact grasp, test_best_sphere_grasp_is_the_even_one)."""
    from experiments.grasp import sphere_fc_start

    if start == "fc":
        init = sphere_fc_start(SPHERE, 1.0, 4)
        assert exact_eps(init, SPHERE_Q_W) > 0.3  # non-degenerate
    else:  # the pipeline's synthesized start: two contacts ~16 deg apart, eps ~0.036
        init = synthesize_force_closure(SPHERE, 3, 1.0, 4, Q_w=SPHERE_Q_W,
                                        seeds=(0, 1, 2)).contacts
    res = bilinear_alternation(SPHERE, init, SPHERE_Q_W, max_iterations=40)
    best = exact_eps(even_equator_grasp(), SPHERE_Q_W)
    assert best == pytest.approx(0.494540, rel=1e-5)
    assert np.max(np.abs(pairwise_angles(res.contacts, SPHERE.centre) - 120.0)) <= 5.0
    assert exact_eps(res.contacts, SPHERE_Q_W) >= 0.98 * best
    assert res.eps_sos[-1] <= exact_eps(res.contacts, SPHERE_Q_W) * (1 + 1e-6)


def test_best_sphere_grasp_is_the_even_one():
    from cwslib.grasp.best_grasp import best_sphere_grasp

    best = best_sphere_grasp(SPHERE, 3, 1.0, 4, SPHERE_Q_W, starts=0, twists=(0.0,),
                             max_evaluations=150)
    assert best.eps == pytest.approx(0.494540, rel=1e-4) and best.eps >= best.eps_even
    assert exact_eps(best.contacts, SPHERE_Q_W) == pytest.approx(best.eps, rel=1e-6)
    np.testing.assert_allclose(pairwise_angles(best.contacts, SPHERE.centre), 120.0, atol=0.5)


def test_incumbent_point_satisfies_the_contact_constraints():
    """The warm start of the certificate BMI is the grasp itself: R(z) = [t1, t2, n] with the
    edges e0 rotated onto the contact's edges, c = -p' on the sphere, d = c^T p' on a cube."""
    from cwslib.contacts import friction_cone_edges
    from cwslib.grasp.certificate_bmi import incumbent_point
    from cwslib.grasp.sos_bound import whitening
    from cwslib.grasp.synthesis import characteristic_length, quaternion_rotation

    E0 = friction_cone_edges([0.0, 0.0, 1.0], 1.0, 4, [1.0, 0.0, 0.0])
    cube, cube_start = _cube_start()
    for geom, contacts in ((SPHERE, poor_sphere_grasp(4)), (cube, cube_start)):
        L = characteristic_length(geom)
        pt = incumbent_point(geom, contacts, whitening(SPHERE_Q_W), multipliers="scaled")
        for i, c in enumerate(contacts):
            z, R, p = pt[f"z{i}"], pt[f"R{i}"], pt[f"p{i}"]
            assert z @ z == pytest.approx(1.0)
            np.testing.assert_allclose(np.array(quaternion_rotation(np.outer(z, z))), R,
                                       atol=1e-12)
            np.testing.assert_allclose(E0 @ R.T, c.edges, atol=1e-12)
            np.testing.assert_allclose(c.position, geom.centre + L * p, atol=1e-15)
            u = pt[f"u{i}_1"]
            np.testing.assert_allclose(u, np.r_[c.edges[1], L * np.cross(p, c.edges[1])])
            if geom is SPHERE:
                np.testing.assert_allclose(R[:, 2], -p, atol=1e-12)
            else:
                assert pt[f"d{i}"] == pytest.approx(R[:, 2] @ p)


def test_alternation_stops_after_patience_idle_iterations(monkeypatch):
    """Consecutive iterations without an accepted step end the run (``patience``); the
    iteration itself is replaced by one that never accepts, so only the loop is tested."""
    from cwslib.grasp import alternation
    from cwslib.grasp.steps import unchanged_record

    calls = []

    def never_accepted(ctx, st, it, best, min_rho, seed):
        calls.append(it)
        return unchanged_record(it, best, None, "not_converged", 0, "mocked")

    monkeypatch.setattr(alternation, "_iteration", never_accepted)
    monkeypatch.setattr(alternation, "_refresh_l0", lambda *a: True)  # a refresh never stops it
    init = poor_sphere_grasp(4)
    for patience in (1, 3):
        calls.clear()
        res = bilinear_alternation(SPHERE, init, SPHERE_Q_W, max_iterations=10,
                                   l0_refreshes=10, patience=patience)
        assert calls == list(range(1, patience + 1))
        assert [h.accepted for h in res.history] == [True] + [False] * patience
    with pytest.raises(ValueError, match="patience"):
        bilinear_alternation(SPHERE, init, SPHERE_Q_W, patience=0)


def test_recertify_accepts_a_step_a_loose_fixed_l0_bound_would_reject(monkeypatch):
    """Step 1 (``l0`` fixed) is made 20 % loose: the step is rejected, unless ``recertify``
    certifies the new grasp with ``l0`` free; that bound is checked against qhull's eps."""
    from dataclasses import replace

    from cwslib.grasp import alternation

    real = alternation.certify

    def loose(*args):
        cert = real(*args)
        return replace(cert, eps=0.8 * cert.eps)

    monkeypatch.setattr(alternation, "certify", loose)
    init = poor_sphere_grasp(4)
    off = bilinear_alternation(SPHERE, init, SPHERE_Q_W, max_iterations=1, l0_refreshes=0)
    assert not off.history[-1].accepted
    on = bilinear_alternation(SPHERE, init, SPHERE_Q_W, max_iterations=1, l0_refreshes=0,
                              recertify=True)
    last = on.history[-1]
    assert last.accepted and last.eps_sos > on.history[0].eps_sos
    assert last.eps_sos <= exact_eps(last.contacts, SPHERE_Q_W) * (1 + 1e-6)
