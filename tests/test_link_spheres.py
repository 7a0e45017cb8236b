"""Conservative link spheres (cwslib.robots.link_spheres) against coal's own collision data."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cwslib.robots.link_spheres import (
    fit_link_spheres,
    load_collision_model,
    sphere_centers_world,
    stack_spheres,
)
from cwslib.robots.models import load_robot


def _surface_points(geometry: object, rng: np.random.Generator) -> np.ndarray:
    """Oracle points on a geometry surface, read from coal directly (not from the module)."""
    kind = type(geometry).__name__
    if kind.startswith("BVHModel"):
        v = np.asarray(geometry.vertices(), dtype=float)
        tri = np.array(
            [[t[0], t[1], t[2]] for t in map(geometry.tri_indices, range(geometry.num_tris))]
        )
        w = rng.dirichlet(np.ones(3), size=tri.shape[0])
        return np.vstack([v, np.einsum("mk,mkd->md", w, v[tri])])
    if kind == "Box":
        h = np.asarray(geometry.halfSide)
        return rng.uniform(-1, 1, size=(400, 3)) * h
    if kind == "Cylinder":
        a = rng.uniform(0, 2 * np.pi, 400)
        z = rng.uniform(-geometry.halfLength, geometry.halfLength, 400)
        return np.column_stack([geometry.radius * np.cos(a), geometry.radius * np.sin(a), z])
    if kind == "Sphere":
        u = rng.normal(size=(400, 3))
        return geometry.radius * u / np.linalg.norm(u, axis=1, keepdims=True)
    raise AssertionError(kind)


@pytest.fixture(scope="module", params=[("talos", True), ("allegro", False), ("ur5", False)])
def robot(request: pytest.FixtureRequest) -> tuple:
    name, floating = request.param
    model = load_robot(name, floating_base=floating)
    geom = load_collision_model(name, model)
    return model, geom, fit_link_spheres(model, geom, n_spheres=3)


def test_spheres_contain_every_mesh_vertex_and_triangle(robot: tuple) -> None:
    model, geom, spheres = robot
    rng = np.random.default_rng(3)
    data, gdata = model.createData(), geom.createData()
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    pin.forwardKinematics(model, data, pin.normalize(model, q))
    pin.updateGeometryPlacements(model, data, geom, gdata)  # pinocchio's own placement chain
    centres = sphere_centers_world(model, data, spheres)
    start = np.cumsum([0] + [s.n_spheres for s in spheres])
    assert len(spheres) == geom.ngeoms
    for i, go in enumerate(geom.geometryObjects):
        pts = _surface_points(go.geometry, rng)
        M = gdata.oMg[i]
        world = pts @ M.rotation.T + M.translation
        c, r = centres[start[i] : start[i + 1]], spheres[i].radii
        outside = (np.linalg.norm(world[:, None] - c[None], axis=2) - r[None]).min(axis=1)
        assert outside.max() <= 1e-9, (go.name, outside.max())
        # not trivially conservative: no sphere is larger than the geometry's bounding ball
        half_diag = 0.5 * np.linalg.norm(np.ptp(pts, axis=0))
        assert r.max() <= half_diag + 1e-9, go.name


def test_frame_and_joint_centres_agree(robot: tuple) -> None:
    model, _, spheres = robot
    data = model.createData()
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    pin.framesForwardKinematics(model, data, pin.normalize(model, q))
    via_frames = np.vstack(
        [
            s.centers_frame @ data.oMf[s.frame_id].rotation.T + data.oMf[s.frame_id].translation
            for s in spheres
        ]
    )
    assert np.allclose(via_frames, sphere_centers_world(model, data, spheres), atol=1e-12)
    joints, _, radii = stack_spheres(spheres)
    assert joints.shape == radii.shape == (via_frames.shape[0],)


def test_more_spheres_fit_tighter_and_selection_by_body() -> None:
    model = load_robot("talos")
    geom = load_collision_model("talos", model)
    few = fit_link_spheres(model, geom, n_spheres=2, links=["leg_left_4_link"])
    many = fit_link_spheres(
        model, geom, n_spheres={"leg_left_4_link": 8}, links=["leg_left_4_link"]
    )
    assert [s.body for s in few] == ["leg_left_4_link"] and many[0].n_spheres == 8
    assert many[0].radii.max() < few[0].radii.max()
