"""Tests of the grasp contact geometries (cwslib.grasp.quadrics, cwslib.polyhedron): contact
regions of thesis Sec. 5.3.3, Eq. 5.34-5.36.

Oracles are independent of the module: brute-force / scipy minimization of the distance over
explicit surface parametrizations, closed-form areas (spheroid zones by quadrature, box faces),
Euler's formula, hand-written box facets, and cvxpy LPs over the supporting-plane constraints.
"""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize
from scipy.spatial import ConvexHull

from cwslib.contacts import Contact
from cwslib.geometry import random_rotation
from cwslib.grasp import (
    ContactGeometry,
    ConvexPolyhedron,
    Cylinder,
    Ellipsoid,
    Sphere,
)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(53)


# ----- independent helpers -------------------------------------------------------------
def _ellipsoid_param(c, a, R, theta, phi):
    u = np.array(
        [math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)]
    )
    return c + R @ (a * u)


def _ellipsoid_distance_oracle(c, a, R, p) -> float:
    """min over the (theta, phi) parametrization: a coarse grid, then Nelder-Mead polish."""
    th = np.linspace(0, np.pi, 61)
    ph = np.linspace(0, 2 * np.pi, 121)
    T, P = np.meshgrid(th, ph, indexing="ij")
    U = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1).reshape(-1, 3)
    X = c + (U * a) @ R.T
    d = np.linalg.norm(X - p, axis=1)
    best = np.inf
    for k in np.argsort(d)[:6]:
        x0 = [T.reshape(-1)[k], P.reshape(-1)[k]]
        res = minimize(
            lambda z: np.linalg.norm(_ellipsoid_param(c, a, R, *z) - p),
            x0,
            method="Nelder-Mead",
            options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 4000},
        )
        best = min(best, res.fun)
    return best


def _interface_checks(g: ContactGeometry, rng: np.random.Generator, tol: float = 1e-9):
    """Common-interface properties every geometry must have."""
    X = g.sample_surface(200, rng)
    assert X.shape == (200, 3)
    for x in X[:40]:
        assert g.contains_on_surface(x, tol)
        np.testing.assert_allclose(g.project(x), x, atol=1e-9)
        n = g.inward_normal(x)
        assert abs(np.linalg.norm(n) - 1) < 1e-12
        # a small step along the inward normal leaves the surface; projecting comes back
        assert not g.contains_on_surface(x + 1e-3 * n, 1e-6)
        c = g.contact(x + 1e-4 * rng.standard_normal(3), mu=0.7)
        assert isinstance(c, Contact) and g.contains_on_surface(c.position, 1e-9)
    return X


# ----- sphere -----------------------------------------------------------------------------
def test_sphere_surface_normal_and_projection(rng):
    c, r = np.array([0.3, -0.2, 1.0]), 0.04
    s = Sphere(c, r)
    X = _interface_checks(s, rng)
    np.testing.assert_allclose(np.linalg.norm(X - c, axis=1), r, rtol=1e-12)
    np.testing.assert_allclose(s.quadric().residual(X), 0, atol=1e-14)
    for x in X[:10]:
        np.testing.assert_allclose(s.inward_normal(x), (c - x) / r, atol=1e-12)
    p = c + np.array([0.1, 0.0, 0.0])
    np.testing.assert_allclose(s.project(p), c + [r, 0, 0], atol=1e-15)
    np.testing.assert_allclose(s.surface_point([0, 0, 5]), c + [0, 0, r], atol=1e-15)
    # the quadric as an sos.Polynomial evaluates to |p - c|^2 - r^2
    P = rng.standard_normal((20, 3))
    np.testing.assert_allclose(
        s.quadric().polynomial()(P), np.sum((P - c) ** 2, axis=1) - r * r, atol=1e-12
    )
    with pytest.raises(ValueError):
        Sphere(c, -1.0)


# ----- ellipsoid --------------------------------------------------------------------------
def test_ellipsoid_projection_matches_brute_force(rng):
    R = random_rotation(rng)
    c, a = np.array([0.1, 0.2, -0.3]), np.array([0.5, 1.3, 0.2])
    e = Ellipsoid(c, a, R)
    pts = [
        c + R @ v
        for v in (
            [0.9, 0.1, 0.05],
            [0.0, 0.0, 0.0],
            [0.2, 0.0, 0.0],
            [0.0, 0.4, 0.0],
            [0.3, 0.0, 1e-9],
            [0.0, 3.0, 0.0],
        )
    ]
    # near the medial axis (tiny components): the Lagrange root is tiny, no cancellation
    pts += [c + R @ v for v in ([0.2, 1e-13, 1e-13], [1e-13, 0.4, 1e-13])]
    pts += list(c + 1.5 * rng.standard_normal((6, 3)))
    cases = [(e, R, p) for p in pts]
    e_axes = Ellipsoid(c, a)  # axis-aligned: exact zeros take Eberly's 2-D branches
    cases += [
        (e_axes, np.eye(3), c + v)
        for v in ([0.0, 0.4, 1e-13], [0.3, 0.0, 1e-12], [0.0, 0.0, 0.0], [0.0, 2.0, 0.0])
    ]
    for e, R, p in cases:
        q = e.project(p)
        # on the surface: (q - c)^T A (q - c) = 1 with A built here from a and R
        A = R @ np.diag(a**-2) @ R.T
        assert abs((q - c) @ A @ (q - c) - 1) < 1e-10
        d = np.linalg.norm(q - p)
        oracle = _ellipsoid_distance_oracle(c, a, R, p)
        assert d <= oracle + 1e-9, (p, d, oracle)
        assert d >= oracle - 1e-6  # the oracle's polish is accurate to well below this
        # KKT: p - q is parallel to the surface normal at q
        n = A @ (q - c)
        if d > 1e-9:
            assert np.linalg.norm(np.cross(p - q, n)) <= 1e-8 * np.linalg.norm(n) * d + 1e-12


def test_ellipsoid_normal_is_gradient_and_interface(rng):
    R = random_rotation(rng)
    c, a = np.array([1.0, 0.0, 0.5]), np.array([0.3, 0.1, 0.2])
    e = Ellipsoid(c, a, R)
    X = _interface_checks(e, rng)

    def h(x):
        y = R.T @ (x - c)
        return float(np.sum((y / a) ** 2) - 1)

    for x in X[:10]:
        grad = np.array([(h(x + 1e-7 * ei) - h(x - 1e-7 * ei)) / 2e-7 for ei in np.eye(3)])
        np.testing.assert_allclose(e.inward_normal(x), -grad / np.linalg.norm(grad), atol=1e-6)
    np.testing.assert_allclose(e.quadric().residual(X), 0, atol=1e-12)
    # surface_point is the image of the unit sphere: p = c + R diag(a) u
    u = np.array([1.0, 2.0, -2.0]) / 3.0
    np.testing.assert_allclose(e.surface_point(3 * u), c + R @ (a * u), atol=1e-15)


def test_ellipsoid_sampling_is_area_uniform(rng):
    """Fraction of samples in the zone |z| < c/2 of a prolate spheroid vs quadrature."""
    a, cz = 1.0, 3.0
    R = random_rotation(rng)
    e = Ellipsoid([0.0, 0.0, 0.0], [a, a, cz], R)

    def dA(theta):  # |x_theta x x_phi| / (2 pi) for x = (a sin cos, a sin sin, c cos)
        return (
            a
            * math.sin(theta)
            * math.sqrt(cz**2 * math.sin(theta) ** 2 + a**2 * math.cos(theta) ** 2)
        )

    total = quad(dA, 0, math.pi)[0]
    zone = quad(dA, math.acos(0.5), math.acos(-0.5))[0]
    expected = zone / total
    X = e.sample_surface(20000, rng)
    frac = np.mean(np.abs(X @ R[:, 2]) < cz / 2)
    assert abs(frac - expected) < 0.015, (frac, expected)
    # the unweighted parametrization would give the sphere's fraction 0.5: far off
    assert abs(expected - 0.5) > 0.05


# ----- cylinder ---------------------------------------------------------------------------
def test_cylinder_band(rng):
    R = random_rotation(rng)
    c = np.array([0.5, 0.0, 0.2])
    cyl = Cylinder(c, radius=0.05, height=0.3, rotation=R, band=(-0.05, 0.1))
    X = _interface_checks(cyl, rng)
    G, g = cyl.linear_inequalities()
    assert np.all(X @ G.T <= g + 1e-12)
    np.testing.assert_allclose(cyl.quadric().residual(X), 0, atol=1e-14)
    ax = R[:, 2]
    z = (X - c) @ ax
    assert z.min() >= -0.05 - 1e-12 and z.max() <= 0.1 + 1e-12
    assert z.min() < -0.04 and z.max() > 0.09  # the band is covered
    for x in X[:10]:
        n = cyl.inward_normal(x)
        assert abs(n @ ax) < 1e-12
        radial = (x - c) - ((x - c) @ ax) * ax
        np.testing.assert_allclose(n, -radial / np.linalg.norm(radial), atol=1e-12)
    # outside the band (side surface) and on the cap: not admissible
    side_above = c + R @ np.array([0.05, 0.0, 0.12])
    cap = c + R @ np.array([0.01, 0.0, 0.15])
    assert not cyl.contains_on_surface(side_above, 1e-6)
    assert not cyl.contains_on_surface(cap, 1e-6)
    np.testing.assert_allclose(
        cyl.project(side_above), c + R @ np.array([0.05, 0, 0.1]), atol=1e-15
    )
    # projection vs a dense grid of the band
    th, zz = np.meshgrid(np.linspace(0, 2 * np.pi, 721), np.linspace(-0.05, 0.1, 301))
    B = c + np.stack([0.05 * np.cos(th), 0.05 * np.sin(th), zz], -1).reshape(-1, 3) @ R.T
    for p in c + 0.2 * rng.standard_normal((8, 3)):
        d = np.linalg.norm(cyl.project(p) - p)
        grid = np.min(np.linalg.norm(B - p, axis=1))
        assert d <= grid + 1e-12 and d >= grid - 5e-4
    np.testing.assert_allclose(
        cyl.surface_point([math.pi / 2, 0.02]), c + R @ np.array([0.0, 0.05, 0.02]), atol=1e-15
    )
    with pytest.raises(ValueError):
        Cylinder(c, 0.05, 0.3, band=(-0.2, 0.1))


# ----- polyhedron -------------------------------------------------------------------------
def test_box_facets_centre_and_sampling(rng):
    h = np.array([1.0, 2.0, 3.0])
    box = ConvexPolyhedron.box(h, shrink=0.2)
    assert box.num_facets == 6
    assert abs(box.volume - 8 * h.prod()) < 1e-9
    np.testing.assert_allclose(box.centre, 0, atol=1e-12)
    # facets are +-e_i with offset h_i
    found = {
        (tuple(np.round(n, 9)), round(b, 9))
        for n, b in zip(box.facet_normals, box.facet_offsets, strict=True)
    }
    expected = {(tuple(s * np.eye(3)[i]), h[i]) for i in range(3) for s in (1.0, -1.0)}
    assert found == {(tuple(np.round(n, 9)), round(b, 9)) for n, b in expected}
    X = _interface_checks(box, rng)
    X = box.sample_surface(20000, rng)
    # on face i the two other coordinates lie in the shrunk rectangle (1 - 0.2) h_j
    face = np.argmax(np.abs(X) / h, axis=1)
    for i in range(3):
        Y = X[face == i]
        np.testing.assert_allclose(np.abs(Y[:, i]), h[i], atol=1e-12)
        others = [j for j in range(3) if j != i]
        assert np.all(np.abs(Y[:, others]) <= 0.8 * h[others] + 1e-12)
    # face frequencies follow the face areas 4 h_j h_k
    areas = np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])
    freq = np.array([np.mean(face == i) for i in range(3)])
    np.testing.assert_allclose(freq, areas / areas.sum(), atol=0.015)
    # the admissible region excludes the box's edges, the full boundary does not
    edge_pt = np.array([1.0, 2.0, 0.5])
    assert not box.contains_on_surface(edge_pt, 1e-6)
    np.testing.assert_allclose(box.project(edge_pt, admissible=False), edge_pt)
    np.testing.assert_allclose(box.project([1.5, 0.3, 0.1]), [1.0, 0.3, 0.1], atol=1e-12)
    # nearer to the shrunk y = 2 face (x clamped to 0.8) than to the x = 1 face
    np.testing.assert_allclose(box.project([1.5, 5.0, 0.1]), [0.8, 2.0, 0.1], atol=1e-12)


def test_random_polyhedron_facets_euler_and_hrep_roundtrip(rng):
    pts = rng.standard_normal((40, 3)) * [1.0, 0.6, 0.3]
    P = ConvexPolyhedron(pts, shrink=0.1)
    V, F = len(P.vertices), P.num_facets
    E = sum(len(fv) for fv in P.facet_vertices) // 2
    assert V - E + F == 2  # Euler's formula for the facet polygons
    # every input point inside, every facet vertex on its plane, normals unit
    np.testing.assert_allclose(np.linalg.norm(P.facet_normals, axis=1), 1, atol=1e-12)
    assert np.all(pts @ P.facet_normals.T <= P.facet_offsets + 1e-9)
    for n, b, fv in zip(P.facet_normals, P.facet_offsets, P.facet_vertices, strict=True):
        np.testing.assert_allclose(fv @ n, b, atol=1e-9)
        assert len(fv) >= 3
    # H-rep round trip with a redundant row
    A = np.vstack([P.facet_normals, [[0.0, 0.0, 1.0]]])
    b = np.r_[P.facet_offsets, 100.0]
    Q = ConvexPolyhedron.from_hrep(A, b)
    assert Q.num_facets == F and len(Q.vertices) == V
    d = np.linalg.norm(Q.vertices[:, None, :] - P.vertices[None, :, :], axis=2)
    assert np.max(np.min(d, axis=1)) < 1e-9
    assert abs(Q.volume - P.volume) < 1e-9
    # the shrunk polyhedron lies inside P and contains every shrunk facet
    A_s, b_s = P.shrunk_hrep()
    for sv in P.shrunk_facet_vertices:
        assert np.all(sv @ A_s.T <= b_s + 1e-9)
        assert np.all(sv @ P.facet_normals.T <= P.facet_offsets + 1e-9)
    # radial surface points are on the boundary
    for dvec in rng.standard_normal((10, 3)):
        x = P.surface_point(dvec)
        assert abs(np.max(P.facet_normals @ x - P.facet_offsets)) < 1e-12
        assert np.linalg.norm(np.cross(x - P.centre, dvec)) < 1e-9 * np.linalg.norm(dvec)
    _interface_checks(P, rng)
    with pytest.raises(ValueError):
        ConvexPolyhedron.from_hrep(np.eye(3), np.ones(3))  # an unbounded orthant
    with pytest.raises(ValueError):
        ConvexPolyhedron.from_hrep(np.vstack([np.eye(3), -np.eye(3)]), [1, 1, 1, -2, 0, 0])


def test_polyhedron_projection_matches_qp(rng):
    """Closest admissible point vs a cvxpy QP over each shrunk facet's vertex hull."""
    P = ConvexPolyhedron(rng.standard_normal((15, 3)), shrink=0.25)
    for p in 1.5 * rng.standard_normal((5, 3)):
        best = np.inf
        for sv in P.shrunk_facet_vertices:
            lam = cp.Variable(len(sv), nonneg=True)
            prob = cp.Problem(cp.Minimize(cp.sum_squares(sv.T @ lam - p)), [cp.sum(lam) == 1])
            prob.solve(solver="CLARABEL")
            best = min(best, math.sqrt(max(prob.value, 0.0)))
        d = np.linalg.norm(P.project(p) - p)
        assert abs(d - best) < 1e-6, (d, best)


def test_supporting_plane_constraints_identify_the_facet(rng):
    """Eq. (5.34)-(5.36): at an admissible point the only supporting plane is the facet's."""
    P = ConvexPolyhedron(rng.standard_normal((20, 3)), shrink=0.2)
    c, d = cp.Variable(3), cp.Variable()
    for x in P.sample_surface(6, rng):
        k = P.facet_index(x)
        n, b = P.facet_normals[k], P.facet_offsets[k]
        assert P.supporting_plane_residuals(x, n, -b).satisfied(1e-9)
        other = (k + 1) % P.num_facets
        r = P.supporting_plane_residuals(x, P.facet_normals[other], -P.facet_offsets[other])
        assert not r.satisfied(1e-6)
        # the LP over (c, d) with c^T n = 1: every other direction of c is pinned to 0
        u = np.cross(n, rng.standard_normal(3))
        u /= np.linalg.norm(u)
        cons = P.supporting_plane_constraints(x, c, d) + [n @ c == 1, cp.abs(c) <= 10]
        for sense in (cp.Maximize, cp.Minimize):
            prob = cp.Problem(sense(u @ c), cons)
            prob.solve(solver="CLARABEL")
            assert prob.status == cp.OPTIMAL and abs(prob.value) < 1e-6
        np.testing.assert_allclose(d.value, -b, atol=1e-6)


def test_supporting_plane_at_an_edge():
    """On an edge the supporting planes are not unique; the shrunk region (5.36) rules it out."""
    c, d = cp.Variable(3), cp.Variable()
    edge = np.array([1.0, 1.0, 0.0])
    extra = [c[0] == 1, cp.abs(c) <= 5]
    box0 = ConvexPolyhedron.box([1, 1, 1])
    prob = cp.Problem(cp.Maximize(c[1]), box0.supporting_plane_constraints(edge, c, d) + extra)
    prob.solve(solver="CLARABEL")
    assert prob.status == cp.OPTIMAL and prob.value > 4.9  # c = (1, t, 0) for any t >= 0
    box = ConvexPolyhedron.box([1, 1, 1], shrink=0.2)
    assert box.supporting_plane_residuals(edge, [1, 0, 0], -1).shrunk > 0.1
    prob = cp.Problem(cp.Maximize(c[1]), box.supporting_plane_constraints(edge, c, d) + extra)
    prob.solve(solver="CLARABEL")
    assert prob.status == cp.INFEASIBLE
    # with both p and c decision variables, (5.34) is bilinear: left to the BMI lifting
    p = cp.Variable(3)
    with pytest.raises(TypeError):
        box.supporting_plane_constraints(p, c, d)
    lin = box.supporting_plane_constraints(p, c, d, include_bilinear=False)
    assert len(lin) == 2 and all(con.is_dcp() for con in lin)


@pytest.mark.parametrize("num_facets", [4, 10, 30, 100])
def test_random_polyhedron_has_exact_facet_count(num_facets):
    from cwslib.polyhedron import random_polyhedron

    poly = random_polyhedron(num_facets, seed=num_facets, radius=0.05)
    hull = ConvexHull(poly.vertices)  # independent count: qhull's simplices, all triangles
    assert poly.num_facets == num_facets == len(hull.simplices)
    assert np.allclose(np.linalg.norm(poly.vertices, axis=1), 0.05)
    with pytest.raises(ValueError, match="even"):
        random_polyhedron(11)


def test_surface_mesh_lies_on_the_surface():
    from cwslib.grasp.mesh import surface_mesh

    shapes = [Sphere([0.01, 0, 0], 0.04), Ellipsoid(np.zeros(3), [0.1, 0.03, 0.02]),
              Cylinder(np.zeros(3), 0.04, 0.1, band=(-0.03, 0.03)),
              ConvexPolyhedron(np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0],
                                         [0, 0, 1], [0, 0, -1]], float) * 0.05)]
    for g in shapes:
        V, T = surface_mesh(g, 12)
        assert T.min() >= 0 and T.max() < len(V)
        if isinstance(g, Sphere):
            assert np.allclose(np.linalg.norm(V - g.centre, axis=1), 0.04)
        elif isinstance(g, Ellipsoid):
            assert np.allclose(np.sum((V / [0.1, 0.03, 0.02]) ** 2, axis=1), 1.0)
        elif isinstance(g, Cylinder):
            assert np.allclose(np.hypot(V[:, 0], V[:, 1]), 0.04)
        else:  # every vertex on a facet plane, 8 facets -> 8 triangles
            d = np.abs(V @ g.facet_normals.T - g.facet_offsets).min(axis=1)
            assert np.all(d < 1e-12) and len(T) == 8


def test_the_package_exports_the_shared_classes():
    import cwslib.grasp
    import cwslib.polyhedron

    assert cwslib.grasp.ConvexPolyhedron is cwslib.polyhedron.ConvexPolyhedron
    assert issubclass(cwslib.polyhedron.ConvexPolyhedron, ContactGeometry)
    box = cwslib.polyhedron.ConvexPolyhedron.box([1.0, 2.0, 3.0], [0.5, 0.0, 0.0])
    assert np.allclose(np.sort(box.vertices, axis=0),
                       np.sort(cwslib.polyhedron.box_corners([1.0, 2.0, 3.0], [0.5, 0, 0]), axis=0))
