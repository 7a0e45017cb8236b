"""Collision avoidance of the walls NLP (cwslib.walls.collision): the lead's link spheres hold
every collision-mesh vertex of TALOS (oracle: coal's raw vertices placed by pinocchio), the NLP's
casadi sphere centres are pinocchio's, and the contact exclusions are the configured links."""

from __future__ import annotations

import casadi as ca
import coal
import numpy as np
import pinocchio as pin
import pytest
from conftest import hydra_config

from cwslib.robots.link_spheres import fit_link_spheres, sphere_centers_world
from cwslib.walls import WholeBody
from cwslib.walls.clearance import collision_model, geometry_distances, link_geometries
from cwslib.walls.collision import scene_collisions
from experiments.config import validate
from experiments.walls import build_scene


@pytest.fixture(scope="module")
def setup():
    cfg = validate(hydra_config("walls"))
    robot = WholeBody.from_spec(cfg.robot)
    scene = build_scene(cfg, robot)
    geom = collision_model(robot.model, cfg.robot.urdf)
    spheres = fit_link_spheres(robot.model, geom, n_spheres=cfg.collision.n_spheres)
    return cfg, robot, scene, geom, spheres


def _random_q(robot: WholeBody, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo, hi = robot.position_bounds()
    q = robot.q_nominal.copy()
    q[7:] = rng.uniform(np.maximum(lo[7:], -3), np.minimum(hi[7:], 3))
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[:3] = rng.uniform(-0.5, 0.5, 3)
    return q


def test_spheres_contain_every_mesh_vertex(setup):
    """Every vertex of every TALOS collision mesh (coal's vertices, placed by pinocchio's
    updateGeometryPlacements) lies in a sphere of its own geometry, at a random posture."""
    _cfg, robot, _scene, geom, spheres = setup
    model = robot.model
    q = _random_q(robot, 0)
    data, gdata = model.createData(), geom.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    meshes = 0
    for k, g in enumerate(geom.geometryObjects):
        if not isinstance(g.geometry, coal.BVHModelBase):
            continue
        meshes += 1
        M = gdata.oMg[k]
        V = np.asarray(g.geometry.vertices()) @ np.asarray(M.rotation).T + M.translation
        s = spheres[k]
        assert s.link == g.name
        C = sphere_centers_world(model, data, [s])
        inside = (np.linalg.norm(V[:, None] - C[None], axis=2) <= s.radii + 1e-9).any(axis=1)
        assert inside.all(), f"{g.name}: {int((~inside).sum())} vertices outside"
    assert meshes >= 40


def test_sphere_clearance_is_below_the_mesh_clearance(setup):
    """Conservative: per geometry and face, the spheres' smallest ``n.c - d - r`` is at most
    the mesh's smallest ``n.x - d`` (the clearance replay's measure)."""
    cfg, robot, scene, geom, spheres = setup
    col = scene_collisions(robot, scene, geom, spheres, cfg.collision)
    q = robot.q_nominal
    D = col.distances(robot, q)
    G = geometry_distances(robot.model, geom, link_geometries(robot.model, geom), q, col.planes)
    owner = np.repeat(np.arange(len(spheres)), [len(s.radii) for s in spheres])
    for k in range(len(spheres)):
        assert (D[owner == k].min(axis=0) <= G[k] + 1e-9).all(), spheres[k].link


def test_casadi_centres_are_pinocchio(setup):
    """The NLP's sphere centres (casadi kinematics) equal pinocchio's at random postures."""
    cfg, robot, scene, geom, spheres = setup
    col = scene_collisions(robot, scene, geom, spheres, cfg.collision)
    F = ca.Function("c", [robot.kinematics.q], [col.centers_expr(robot)])
    data = robot.model.createData()
    for seed in (1, 2):
        q = _random_q(robot, seed)
        pin.forwardKinematics(robot.model, data, q)
        ref = sphere_centers_world(robot.model, data, spheres)
        assert np.asarray(F(q)).T == pytest.approx(ref, abs=1e-9)


def test_contact_exclusions_are_the_configured_links(setup):
    """Hands: the gripper links' spheres; feet: the sole link's; fingertip vertices exist."""
    cfg, robot, scene, geom, spheres = setup
    col = scene_collisions(robot, scene, geom, spheres, cfg.collision)
    links = col.links
    for c in scene.contacts:
        names = {links[k] for k in col.contact_spheres[c.name]}
        side = "left" if "left" in c.name else "right"
        if c.surface == "ground":
            assert names == {f"leg_{side}_6_link"}
        else:
            assert names and all(n.startswith(f"gripper_{side}_") for n in names)
            tips = col.tips[c.name]
            assert len(tips) > 0
            # the tips are the gripper's foremost vertices, behind the contact point
            a = tips @ np.asarray(c.approach)
            assert a.max() <= float(c.points[0] @ np.asarray(c.approach)) + 1e-9
