"""Static posture optimization with the SOS support-region certificate (Sec. 5.4, Eq. 5.43-5.50).

The SDP certificate (Eq. 5.48-5.50) against the exact margin (Eq. 5.45) on random stances, the
casadi form of the same identity (Grams ``N N^T``, Eq. 5.21), and the posture NLP on Solo-12
(flat ground with fixed normals; stepping stones with the facet search of Eq. 5.34-5.36) and
TALOS (feet flat, left hand on a table with a 200 N force bound).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from cwslib import Contact, support_region_margin
from cwslib.contact_sets import random_contact_set
from cwslib.margin import support_region_halfplanes
from cwslib.posture import (
    CasadiSupportCertificate,
    SupportCertificateLayout,
    gram_factor,
    optimize_posture,
    shortest_arc_rotation,
    support_region_sos_sdp,
)

MASS = 60.0


def _problem(case: str, *overrides: str):
    """A posture problem built from the pipeline's config groups (conf/posture)."""
    from conftest import hydra_config

    from experiments.config import validate
    from experiments.posture import build_problem

    return build_problem(case, validate(hydra_config("posture", *overrides)))
TOL = 1e-6  # solver tolerance on a certified bound (metres)


def _hrep_margin(contacts, mass, com):
    G, h = support_region_halfplanes(contacts, mass)
    n = np.linalg.norm(G, axis=1)
    keep = n > 1e-12
    return float(np.min((h[keep] - G[keep] @ np.asarray(com)[:2]) / n[keep]))


def _random_stances(rng, count):
    """Flat, non-coplanar and bounded-hand stances with a CoM near the contacts' centroid."""
    out = []
    while len(out) < count:
        kind = len(out) % 3
        if kind == 0:
            P = rng.uniform(-0.3, 0.3, size=(4, 3))
            P[:, 2] = 0.0
            cs = [Contact(p, [0, 0, 1], rng.uniform(0.4, 1.0)) for p in P]
        elif kind == 1:
            cs = random_contact_set(rng, int(rng.integers(3, 5)))
        else:
            hand = Contact(
                rng.uniform(-0.2, 0.2, 3) + [0.4, 0.0, 0.8], [-1, 0, 0], 0.5, max_force=200.0
            )
            cs = random_contact_set(rng, 3) + [hand]
        P = np.array([c.position for c in cs])
        com = P[:, :2].mean(axis=0) + rng.normal(0.0, 0.02, 2)
        try:
            exact = support_region_margin(cs, MASS, com)
        except ValueError:  # no static equilibrium / unbounded region: not a test case
            continue
        out.append((kind, cs, com, exact))
    return out


# ------------------------------------------------------------------------------ the SDP
def test_sdp_certificate_is_below_and_close_to_exact_margin(rng):
    kinds_seen = set()
    for kind, cs, com, exact in _random_stances(rng, 12):
        cert = support_region_sos_sdp(cs, MASS, com)
        assert cert.status == "optimal"
        assert cert.eps <= exact + TOL, (kind, cert.eps, exact)
        assert cert.eps >= exact - 0.03 * abs(exact) - 1e-4, (kind, cert.eps, exact)
        kinds_seen.add(kind)
    assert kinds_seen == {0, 1, 2}


def test_sdp_certificate_matches_hand_computed_rectangle():
    # four feet at (+-0.1, +-0.05): the support region is the rectangle, margin = min slack
    feet = [Contact([x, y, 0.0], [0, 0, 1], 0.5) for x in (0.1, -0.1) for y in (0.05, -0.05)]
    for com, expected in [((0.0, 0.0), 0.05), ((0.07, 0.0), 0.03), ((0.0, 0.08), -0.03)]:
        cert = support_region_sos_sdp(feet, MASS, com)
        assert cert.eps == pytest.approx(expected, abs=1e-6)
        assert cert.eps <= expected + TOL


def test_bounded_hand_uses_b_indeterminate_and_enlarges_region():
    feet = [Contact([x, y, 0.0], [0, 0, 1], 0.7) for x in (0.1, -0.1) for y in (0.05, -0.05)]
    hand = Contact([0.4, 0.0, 0.8], [0, 0, 1], 0.5, max_force=200.0)
    com = (0.08, 0.0)
    without = support_region_sos_sdp(feet, 90.0, com)
    with_hand = support_region_sos_sdp([*feet, hand], 90.0, com)
    assert "l3" in with_hand.grams and "l3" not in without.grams  # Eq. (5.46) vs (5.47)
    assert sum(k.startswith("l4_") for k in with_hand.grams) == 4  # one per polytope vertex
    exact = support_region_margin([*feet, hand], 90.0, com)
    assert with_hand.eps <= exact + TOL
    assert with_hand.eps == pytest.approx(exact, rel=0.05)  # quadratic multipliers: 4 % gap
    assert with_hand.eps > without.eps + 0.01
    # quartic multipliers close the gap
    quartic = support_region_sos_sdp([*feet, hand], 90.0, com, degree=2)
    assert with_hand.eps < quartic.eps <= exact + TOL
    assert quartic.eps == pytest.approx(exact, rel=1e-4)


def test_certificate_invariant_to_normalized_frame(rng):
    kind, cs, com, exact = _random_stances(rng, 2)[1]
    a = support_region_sos_sdp(cs, MASS, com)
    b = support_region_sos_sdp(cs, MASS, com, origin=[0.3, -0.2, 0.1], scale=0.7)
    assert a.eps == pytest.approx(b.eps, abs=1e-6)


def test_min_eig_gives_a_slightly_weaker_bound_with_a_definite_gram():
    feet = [Contact([x, y, 0.0], [0, 0, 1], 0.5) for x in (0.2, -0.2) for y in (0.1, -0.1)]
    exact = support_region_margin(feet, MASS, (0.03, 0.02))
    cert = support_region_sos_sdp(feet, MASS, (0.03, 0.02), min_eig=1e-4)
    assert np.linalg.eigvalsh(cert.grams["main"]).min() >= 1e-4 - 1e-7
    assert exact - 0.01 < cert.eps <= exact + TOL


# ------------------------------------------------------------------------------ casadi form
def test_gram_factor_reproduces_psd_matrices():
    rng = np.random.default_rng(3)
    F = rng.normal(size=(6, 3))
    for M in (F @ F.T, F @ F.T + 0.1 * np.eye(6)):  # singular and definite
        for kind in ("triangular", "full"):
            N = gram_factor(M, kind)
            assert np.allclose(N @ N.T, M, atol=1e-10)
        L = gram_factor(M, "triangular")
        assert np.allclose(np.triu(L, 1), 0.0) and np.all(np.diag(L) >= 0)


def test_casadi_identity_holds_at_sdp_certificate_and_detects_changes():
    feet = [Contact([x, y, 0.0], [0, 0, 1], 0.6) for x in (0.15, -0.1) for y in (0.08, -0.06)]
    hand = Contact([0.4, 0.3, 0.8], [0, -1, 0], 0.5, max_force=200.0)
    for cs, mass in ((feet, 50.0), ([*feet, hand], 90.0)):
        com = np.array([0.02, 0.01])
        cert = support_region_sos_sdp(cs, mass, com)
        o, L = cert.origin, cert.scale
        rays, verts = [], []
        for c in cs:
            p = (c.position - o) / L
            rows = [np.r_[e, np.cross(p, e)] for e in c.edges]
            if c.is_bounded:
                verts += [r * c.max_force / (mass * 9.81) for r in rows]
            else:
                rays += rows
        C = CasadiSupportCertificate(len(rays), len(verts))
        r = ca.SX.sym("r", 2)
        res = ca.Function(
            "res",
            [C.z, r],
            [C.residual(ca.DM(np.array(rays)), ca.DM(np.array(verts)) if verts else None, r)],
        )
        z = C.pack(cert)
        assert np.abs(np.asarray(res(z, (com - o[:2]) / L))).max() < 1e-6
        # moving the CoM (or claiming a larger eps) breaks the identity
        assert np.abs(np.asarray(res(z, (com + 0.01 - o[:2]) / L))).max() > 1e-3
        z[0] += 0.01
        assert np.abs(np.asarray(res(z, (com - o[:2]) / L))).max() > 1e-3
        assert C.layout.num_monomials == len(SupportCertificateLayout(bool(verts)).monomials)


def test_shortest_arc_rotation_is_a_rotation_taking_z_to_c():
    rng = np.random.default_rng(1)
    for _ in range(5):
        c = rng.normal(size=3)
        c[2] = abs(c[2])
        c /= np.linalg.norm(c)
        R = shortest_arc_rotation(c)
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        assert np.allclose(R[:, 2], c)
        assert np.allclose(np.asarray(ca.DM(shortest_arc_rotation(ca.DM(c)))), R)


# ------------------------------------------------------------------------------ posture NLP
def _check_kinematics(problem, res):
    lo, hi = problem.bounds()
    q = res.q
    assert np.all(q >= lo - 1e-7) and np.all(q <= hi + 1e-7)  # joint limits
    assert np.linalg.norm(q[3:7]) == pytest.approx(1.0, abs=1e-6)  # unit quaternion
    model, data = problem.model, problem.model.createData()
    pin.framesForwardKinematics(model, data, q)
    for frame, h in problem.clearance:  # no penetration of the ground
        assert data.oMf[model.getFrameId(frame)].translation[2] >= h - 1e-6
    com = pin.centerOfMass(model, data, q)
    assert np.allclose(com, res.com, atol=1e-9)


@pytest.fixture(scope="module")
def solo_flat():
    problem = _problem("quadruped", "terrain@quadruped.terrain=flat")
    return problem, optimize_posture(problem)


def test_nlp_raises_margin_of_poor_solo_stance(solo_flat):
    problem, res = solo_flat
    assert res.initial_margin < 0.04  # deliberately poor: feet close, CoM off centre
    assert res.initial_eps <= res.initial_margin + TOL
    assert res.certified, (res.status, res.certificate_residual, res.constraint_violation)
    assert res.margin > res.initial_margin + 0.15
    # the certified eps never exceeds the exact margin recomputed at the solution
    assert res.eps <= res.margin + TOL
    assert res.eps <= res.margin_hrep + TOL
    assert res.eps >= 0.97 * res.margin
    assert res.eps_sdp == pytest.approx(res.margin, rel=1e-3)
    assert res.total_time_s < 30.0


def test_solo_solution_satisfies_contact_constraints(solo_flat):
    problem, res = solo_flat
    _check_kinematics(problem, res)
    feet = np.vstack(res.contact_positions)
    assert np.abs(feet[:, 2]).max() < 1e-6  # feet on the ground
    for spec, p in zip(problem.contacts, res.contact_positions, strict=True):
        assert np.all(spec.surface.A @ p[0] <= spec.surface.b + 1e-6)  # foot regions
    # the margin is computed from these positions and the pinocchio CoM
    contacts = [
        Contact(p[0], [0, 0, 1], spec.mu)
        for spec, p in zip(problem.contacts, res.contact_positions, strict=True)
    ]
    assert support_region_margin(contacts, problem.mass, res.com) == pytest.approx(res.margin)


@pytest.fixture(scope="module")
def solo_stones():
    problem = _problem("quadruped")
    return problem, optimize_posture(problem, facet_relaxation=3.0)


def test_facet_search_on_stepping_stones(solo_stones):
    problem, res = solo_stones
    assert res.certified, (res.status, res.certificate_residual, res.constraint_violation)
    assert res.initial_margin < 0.08
    assert res.margin > res.initial_margin + 0.1
    assert res.eps <= res.margin + TOL
    assert res.eps <= res.margin_hrep + TOL
    _check_kinematics(problem, res)
    leaves_top = 0
    for spec, p, c in zip(
        problem.contacts, res.contact_positions, res.contact_normals, strict=True
    ):
        poly = spec.surface
        x = p[0]
        # Eq. (5.34)-(5.36): a supporting plane through the foot, inside the shrunk polyhedron
        resid = poly.supporting_plane_residuals(x, c, -c @ x)
        assert resid.satisfied(1e-6), resid
        k = int(np.argmax(poly.facet_normals @ c))
        assert poly.facet_normals[k] @ c == pytest.approx(1.0, abs=1e-6)  # a facet normal
        leaves_top += poly.facet_normals[k][2] < 0.99
    assert leaves_top >= 1  # the search switched facets (Sec. 5.4.2)
    # round feet: the sphere centre (the foot frame) is one radius off the contact along the
    # facet normal, and the shank stays off the supporting plane (keep_out)
    centres = problem.frame_points(res.q)
    model, data = problem.model, problem.model.createData()
    pin.framesForwardKinematics(model, data, res.q)
    for spec, p, ctr, c in zip(
        problem.contacts, res.contact_positions, centres, res.contact_normals, strict=True
    ):
        assert spec.radius > 0
        np.testing.assert_allclose(ctr[0] - p[0], spec.radius * c, atol=1e-6)
        M = data.oMf[model.getFrameId(spec.frame)]
        for x, y, z, h in spec.keep_out:
            w = M.rotation @ [x, y, z] + M.translation
            assert c @ (w - p[0]) >= h - 1e-6
        assert abs(c @ M.rotation[:, 1]) <= spec.max_side_cos + 1e-6


@pytest.fixture(scope="module")
def talos_table():
    problem = _problem("humanoid")
    return problem, optimize_posture(problem)


def test_humanoid_with_bounded_hand_contact(talos_table):
    problem, res = talos_table
    assert res.certified, (res.status, res.certificate_residual, res.constraint_violation)
    assert res.margin > res.initial_margin + 0.05
    assert res.eps <= res.margin + TOL
    assert res.eps <= res.margin_hrep + TOL
    assert res.solve_time_s < 10.0
    _check_kinematics(problem, res)
    model, data = problem.model, problem.model.createData()
    pin.framesForwardKinematics(model, data, res.q)
    for sole in ("left_sole_link", "right_sole_link"):
        M = data.oMf[model.getFrameId(sole)]
        assert abs(M.translation[2]) < 1e-6  # on the ground
        assert M.rotation[2, 2] == pytest.approx(1.0, abs=1e-6)  # flat
    corners = np.vstack(res.contact_positions[:2])
    assert np.abs(corners[:, 2]).max() < 1e-6
    hand = res.contact_positions[2][0]
    table = problem.contacts[2].surface
    assert hand[2] == pytest.approx(0.7, abs=1e-6)
    # fingertips pressing down: the gripper frame's z axis along the table normal
    assert data.oMf[model.getFrameId("gripper_left_base_link")].rotation[2, 2] == pytest.approx(
        1.0, abs=1e-6)
    assert np.all(table.A @ hand <= table.b + 1e-6)
    # dropping the hand's force bound would change the certificate: it is bounded (Eq. 5.46)
    assert any(c.is_bounded and c.max_force == 200.0 for c in res.contacts)


# ------------------------------------------------------------------------------ NLP pieces
def _numeric_rays(contacts, origin, scale, mg):
    """Rays ``[e; (p - o)/L x e]`` and Minkowski vertices (forces / m g) of Eq. (5.11)-(5.12),
    by hand, in the order of ``itertools.product`` over (0, edges) per bounded contact."""
    import itertools

    rays, per = [], []
    for c in contacts:
        p = (c.position - origin) / scale
        rows = [np.r_[e, np.cross(p, e)] for e in c.edges]
        if c.is_bounded:
            per.append([np.zeros(6)] + [r * c.max_force / mg for r in rows])
        else:
            rays += rows
    verts = [np.sum(v, axis=0) for v in itertools.product(*per)][1:] if per else []
    return np.array(rays).reshape(-1, 6), np.array(verts).reshape(-1, 6)


@pytest.mark.parametrize("case", ["talos_table", "solo_stones"])
def test_wrench_data_are_the_contacts_rays(case, request):
    """The symbolic rays and vertices of the NLP (:func:`wrench_data`) evaluated at ``q0``
    are those of :meth:`PostureProblem.contacts_at` (facet-search cones included)."""
    from cwslib.posture.formulation import formulate, wrench_data

    problem = request.getfixturevalue(case)[0]
    form = formulate(problem)
    o, L = np.array([0.1, -0.05, 0.2]), 0.4
    rays, verts, r = wrench_data(problem, form, o, L)
    outs = [rays, r] + ([] if verts is None else [verts])
    F = ca.Function("w", [form.q, form.cd], outs)
    vals = F(problem.q0, form.cd0)
    normals = [form.cd0[4 * k : 4 * k + 3] for k in range(len(form.cd0) // 4)]
    R, V = _numeric_rays(problem.contacts_at(problem.q0, normals), o, L, problem.mass * 9.81)
    np.testing.assert_allclose(np.asarray(vals[0]), R, atol=1e-12)
    np.testing.assert_allclose(np.asarray(vals[1]).ravel(), (problem.com(problem.q0)[:2]
                               - o[:2]) / L, atol=1e-12)
    assert (verts is None) == (len(V) == 0)
    if len(V):
        np.testing.assert_allclose(np.asarray(vals[2]), V, atol=1e-12)


@pytest.mark.parametrize(("case", "elastic"), [("talos_table", False), ("solo_stones", True)])
def test_stage_starts_feasible_at_the_warm_start(case, elastic, request):
    """One stage built alone (:func:`build_stage`): at the warm start (``q0`` from
    ``solve_stance``, its facets, the SDP certificate's Gram factors) the kinematic and contact
    constraints and the certificate's coefficient matching Eq. (5.48) hold."""
    from cwslib.posture.nlp import NLPSettings, build_stage
    from cwslib.posture.optimize import warm_start

    problem = request.getfixturevalue(case)[0]
    settings = NLPSettings()
    warm = warm_start(problem, settings)
    nlp = build_stage(problem, warm.origin, warm.scale, settings, elastic)
    start = warm.start
    assert nlp.num_cd == len(start.cd) and nlp.num_slack == (len(start.cd) // 4 if elastic else 0)
    vals = [start.q, start.cd, np.zeros(nlp.num_slack), nlp.certificate.pack(start.cert)]
    assert np.abs(np.asarray(nlp.residual(*vals))).max() < 1e-6
    assert np.abs(np.asarray(nlp.g_eq(*vals))).max() < 1e-6
    assert np.asarray(nlp.g_le(*vals)).max() < 1e-6
    assert vals[3][0] * warm.scale == pytest.approx(start.cert.eps)
