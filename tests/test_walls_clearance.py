"""The walls clearance replay (cwslib.walls.clearance): depth past the faces that look at the
robot, against coal's mesh/half-space penetration and against a rigid shift of known size."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest
from conftest import hydra_config

from cwslib.walls import Trajectory, WholeBody
from cwslib.walls.clearance import (
    ClearanceSettings,
    collision_model,
    geometry_distances,
    link_geometries,
    scene_half_spaces,
)
from experiments.config import validate
from experiments.walls import build_scene
from experiments.walls_tables import clearance_table, worst_clearance


@pytest.fixture(scope="module")
def setup():
    cfg = validate(hydra_config("walls", "profile=quick"))
    robot = WholeBody.from_spec(cfg.robot)
    scene = build_scene(cfg, robot)
    geom = collision_model(robot.model, cfg.robot.urdf)
    return cfg, robot, scene, geom


def _coal_depth(model, geom, q, normal, offset) -> dict[str, float]:
    """Per link, coal's penetration of its meshes into the solid past the face ``n x = d``
    (coal's half-space ``n x <= d``), 0 when clear."""
    data, gdata = model.createData(), geom.createData()
    pin.framesForwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    solid = coal.Halfspace(np.asarray(normal, float), float(offset))
    out: dict[str, float] = {}
    for k, g in enumerate(geom.geometryObjects):
        if not isinstance(g.geometry, coal.BVHModelBase):
            continue
        req, res = coal.CollisionRequest(), coal.CollisionResult()
        req.enable_contact = True
        req.num_max_contacts = 100000
        M = gdata.oMg[k]
        coal.collide(g.geometry, coal.Transform3s(M.rotation, M.translation), solid,
                     coal.Transform3s(), req, res)
        depth = max((abs(c.penetration_depth) for c in res.getContacts()), default=0.0)
        link = model.frames[g.parentFrame].name
        out[link] = max(out.get(link, 0.0), depth if res.isCollision() else 0.0)
    return out


def test_colliding_configuration_names_link_and_depth(setup):
    """The base pushed 6 cm past the reach of the right wall: the replay names a right-arm link
    and its depth past the inner face equals coal's penetration of that mesh."""
    _cfg, robot, scene, geom = setup
    model = robot.model
    planes = scene_half_spaces(scene)
    right = next(h for h in planes if h.name == "right_wall")
    geoms = link_geometries(model, geom)
    q = robot.q_nominal.copy()
    D = geometry_distances(model, geom, geoms, q, [right])
    q[1] -= float(D.min()) + 0.06  # the closest geometry 6 cm past the face
    traj = Trajectory("test", np.array([q, q]), np.zeros((2, robot.nv)), None, None, None,
                      np.array([0.0, 0.2]), None, None, robot.mass)
    table = clearance_table(robot, scene, traj, geom, ClearanceSettings(samples=2))
    low, where = worst_clearance(table[table.body == "right_wall"])
    assert low == pytest.approx(-0.06, abs=1e-9)
    assert where.endswith("(right_wall)") and "right" in where.split("@")[0]
    oracle = _coal_depth(model, geom, q, right.normal, right.offset)
    link = where.split("@")[0]
    if link in oracle:  # a mesh (not a primitive): coal's depth past the face
        assert oracle[link] == pytest.approx(0.06, abs=2e-3)
    per_link = table[table.body == "right_wall"].groupby("link").distance_m.min()
    for name, depth in oracle.items():
        if depth > 1e-3:
            assert per_link[name] == pytest.approx(-depth, abs=2e-3), name


def test_deep_link_is_past_the_face_not_the_shortest_way_out(setup):
    """A link 9 cm past a 10 cm wall's face is 9 cm deep (the shortest way out is 1 cm)."""
    _cfg, robot, scene, geom = setup
    planes = scene_half_spaces(scene)
    left = next(h for h in planes if h.name == "left_wall")
    geoms = link_geometries(robot.model, geom)
    q = robot.q_nominal.copy()
    d0 = geometry_distances(robot.model, geom, geoms, q, [left]).min()
    q[1] += float(d0) + 0.09
    d1 = geometry_distances(robot.model, geom, geoms, q, [left]).min()
    assert d1 == pytest.approx(-0.09, abs=1e-9)
    assert scene.geometry.thickness == pytest.approx(0.1)


def test_primitive_support_matches_sampled_surface(setup):
    """Cylinders and boxes: the closed-form support equals the minimum over dense surface
    samples (the wrists' cylinders, the head camera's box)."""
    _cfg, robot, _scene, geom = setup
    model = robot.model
    data, gdata = model.createData(), geom.createData()
    q = robot.q_nominal
    pin.framesForwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    rng = np.random.default_rng(0)
    N = rng.normal(size=(5, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    from cwslib.walls.clearance import HalfSpace

    planes = [HalfSpace(f"n{k}", n, 0.0) for k, n in enumerate(N)]
    geoms = [g for g in link_geometries(model, geom) if g.kind in ("cylinder", "box")]
    assert geoms
    D = geometry_distances(model, geom, geoms, q, planes)
    for g, row in zip(geoms, D, strict=True):
        M = gdata.oMg[g.index]
        if g.kind == "box":
            corners = np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T * g.size
            pts = corners
        else:
            r, h = g.size
            a = np.linspace(0, 2 * np.pi, 3600)
            ring = np.c_[r * np.cos(a), r * np.sin(a)]
            pts = np.vstack([np.c_[ring, np.full(len(a), z)] for z in (-h, h)])
        W = pts @ np.asarray(M.rotation).T + np.asarray(M.translation)
        assert row == pytest.approx((W @ N.T).min(axis=0), abs=1e-6)
