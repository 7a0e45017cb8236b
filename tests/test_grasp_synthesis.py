"""Force-closure synthesis as a BMI (thesis Sec. 5.3.1-5.3.3, Eq. 5.27-5.36, Fig. 5-8).

Every synthesized grasp is re-checked here without the BMI's numbers: distance to the
surface from the geometry's own projection, the inward normal from the geometry, force
closure by a HiGHS LP written in this file (the origin strictly inside the convex hull of the
hand-built edge wrenches [e; (p - c) x e]) or by the SOCP test for second-order cones, and the
exact epsilon of cwslib.grasp.quality.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from cwslib.contacts import Contact
from cwslib.grasp import (
    ConvexPolyhedron,
    Cylinder,
    Ellipsoid,
    Sphere,
    epsilon_metric,
    force_closure_conic,
    grasp_rank_margin,
)
from cwslib.grasp.examples import diamond_polyhedron
from cwslib.grasp.synthesis import (
    build_force_closure_bmi,
    characteristic_length,
    quaternion_rotation,
    rank_threshold,
    synthesize_force_closure,
    verify_grasp,
)

GEOMETRIES = {
    "sphere": (lambda: Sphere([0.0, 0.0, 0.0], 0.04), 1.0, 3),
    "ellipsoid": (lambda: Ellipsoid([0.0, 0.0, 0.0], [0.1, 0.03, 0.02]), 1.0, 3),
    "cylinder": (lambda: Cylinder([0.0, 0.0, 0.0], 0.04, 0.1), 2.0, 3),
    "polyhedron": (lambda: diamond_polyhedron(), 1.0, 4),
}


def lp_force_closure_margin(contacts: list[Contact], centre: np.ndarray) -> float:
    """max t s.t. sum lambda_k v_k = 0, sum lambda = 1, lambda_k >= t (independent LP)."""
    V = np.array([np.r_[e, np.cross(c.position - centre, e)] for c in contacts for e in c.edges])
    m = len(V)
    res = linprog(
        np.r_[np.zeros(m), -1.0],
        A_ub=np.hstack([-np.eye(m), np.ones((m, 1))]),
        b_ub=np.zeros(m),
        A_eq=np.vstack([np.hstack([V.T, np.zeros((6, 1))]), np.r_[np.ones(m), 0.0]]),
        b_eq=np.r_[np.zeros(6), 1.0],
        bounds=[(0, None)] * m + [(None, None)],
        method="highs",
    )
    assert res.status == 0
    rank = np.linalg.matrix_rank(V - V.mean(axis=0), tol=1e-9)
    return float(res.x[-1]) if rank == 6 else 0.0


@pytest.mark.parametrize("num_edges", [4, None], ids=["linearized", "second_order"])
@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_synthesized_grasp_is_verified_independently(name, num_edges):
    make, mu, n = GEOMETRIES[name]
    geom = make()
    res = synthesize_force_closure(geom, n, mu, num_edges, seeds=range(4))
    assert res.status == "converged" and res.success, res.bmi.message
    assert res.num_sdp >= 1 and len(res.contacts) == n
    # the BMI's own points were already on the surface (before the projection)
    assert np.max(res.raw_distance) < 1e-4 * characteristic_length(geom)
    for c in res.contacts:
        assert geom.distance_to_surface(c.position) <= 1e-6
        assert np.allclose(c.normal, geom.inward_normal(c.position), atol=1e-9)
        assert c.mu == mu and c.num_edges == num_edges
    if num_edges is not None:
        assert lp_force_closure_margin(res.contacts, geom.centre) > 1e-6
        assert epsilon_metric(res.contacts, reference_point=geom).epsilon > 0
    else:
        fc = force_closure_conic(res.contacts)
        assert fc.force_closure and fc.margin > 1e-6
    # Eq. (5.27a) at the returned points, world units
    assert grasp_rank_margin([c.position for c in res.contacts], geom) > 0.5 * rank_threshold(
        characteristic_length(geom)
    )
    if isinstance(geom, ConvexPolyhedron):
        for c, k in zip(res.contacts, res.facets, strict=True):
            n_out = -c.normal
            r = geom.supporting_plane_residuals(c.position, n_out, -float(n_out @ c.position))
            assert r.satisfied(1e-9)  # Eq. (5.34)-(5.36)
            assert np.allclose(n_out, geom.facet_normals[k], atol=1e-9)


def test_polyhedron_contacts_pick_facets_themselves():
    geom = diamond_polyhedron()
    res = synthesize_force_closure(geom, 4, 1.0, 4, seeds=range(4))
    assert res.success
    # no facet prescribed, and a force-closure grasp of a diamond needs several facets
    assert len(set(res.facets)) >= 2


def test_verification_rejects_bad_grasps():
    geom = Sphere([0.0, 0.0, 0.0], 0.04)
    p = geom.surface_point([1.0, 0.0, 0.0])
    q = geom.surface_point([1.0, 0.1, 0.0])
    same_side = [geom.contact(p, 1.0, 4), geom.contact(q, 1.0, 4), geom.contact(p, 1.0, 4)]
    v = verify_grasp(geom, same_side)
    assert v.on_surface and not v.force_closure and not v.ok
    off = [Contact(1.01 * c.position, c.normal, 1.0, 4) for c in same_side]
    v = verify_grasp(geom, off)
    assert not v.on_surface and v.max_distance == pytest.approx(0.0004, rel=1e-6)


def test_quaternion_rotation_matches_rotation_matrix():
    rng = np.random.default_rng(3)
    z = rng.standard_normal(4)
    z /= np.linalg.norm(z)
    R = np.array(quaternion_rotation(np.outer(z, z)), dtype=float)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.linalg.det(R) > 0
    w, x, y, k = z
    # rotation of a vector by the quaternion product z v z*
    v = np.array([0.3, -0.2, 0.9])
    qv = np.r_[0.0, v]

    def qmul(a, b):
        return np.r_[
            a[0] * b[0] - a[1:] @ b[1:], a[0] * b[1:] + b[0] * a[1:] + np.cross(a[1:], b[1:])
        ]

    rot = qmul(qmul(z, qv), np.r_[w, -x, -y, -k])[1:]
    assert np.allclose(R @ v, rot, atol=1e-12)


def test_bmi_lifting_keeps_blocks_small():
    # Eq. (A.21): one small block per contact component, not one block for the whole grasp
    prob, _ = build_force_closure_bmi(Sphere([0, 0, 0], 0.04), 3, 1.0, 4)
    sizes = prob.psd_block_sizes
    assert len(sizes) >= 6 and max(sizes) <= 25


def test_two_point_contacts_are_never_force_closure():
    # G is 6 x 6: full rank (Eq. 5.27a) and G f = 0 force f = 0, against sum w = 1, so the BMI
    # is infeasible; it must never come back as a verified grasp
    geom = Sphere([0.0, 0.0, 0.0], 0.04)
    res = synthesize_force_closure(geom, 2, 1.0, 4, seeds=[0], max_iterations=20)
    assert not res.success
    assert res.status in ("certified_infeasible", "not_converged")
    if res.contacts:
        assert not verify_grasp(geom, res.contacts).force_closure
