"""The arm grasp's collision avoidance and hold test, against independent oracles: coal (via
pinocchio) distances for the cylinder clearance, the conservative cuts and the committed final
grasp; pinocchio FK for the link points of the maximal-coordinate kinematics; pybullet's
object motion for the hold test."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from conftest import hydra_config

from cwslib.bmi import BMIProblem
from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp_arm.collision import (
    LinkKinematics,
    ball_centres,
    cylinder_clearance,
)
from cwslib.grasp_arm.hold import HoldSettings, hold_test, planned_forces, world_gravity
from cwslib.grasp_arm.verify import fingertip_contacts
from cwslib.ik.models import placement
from cwslib.robots.link_spheres import load_collision_model
from cwslib.robots.models import data_path
from experiments import grasp_arm as ga
from experiments.config import validate

coal = pin.coal if hasattr(pin, "coal") else pytest.importorskip("coal")
TABLES = Path(__file__).resolve().parents[1] / "results" / "grasp_arm" / "tables"
CYL = Cylinder(np.zeros(3), 0.04, 0.2, band=(-0.09, 0.09))


def _coal_distance(geometry, M: pin.SE3, cyl: Cylinder = CYL) -> float:  # noqa: ANN001
    """coal's distance between a geometry at ``M`` and the cylinder (negative: penetration)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.enable_signed_distance = True
    shape = coal.Cylinder(cyl.radius, cyl.height)
    return float(coal.distance(geometry, coal.Transform3s(M.rotation, M.translation), shape,
                               coal.Transform3s(cyl.rotation, np.asarray(cyl.centre)), req,
                               res))


def test_cylinder_clearance_against_coal():
    rng = np.random.default_rng(0)
    X = rng.uniform([-0.12, -0.12, -0.2], [0.12, 0.12, 0.2], (300, 3))
    rad = rng.uniform(0.002, 0.03, 300)
    clear, N, P = cylinder_clearance(CYL, X, rad)
    for x, r, c in zip(X, rad, clear, strict=True):
        d = _coal_distance(coal.Sphere(r), pin.SE3(np.eye(3), x))
        if c > 1e-6:  # apart: the distances agree
            assert d == pytest.approx(c, abs=1e-6)
        else:
            assert d <= 1e-6
    assert np.allclose(np.linalg.norm(N, axis=1), 1.0)


def test_cut_is_conservative():
    """Any ball centre on the cut's side, ``n . (x - p*) >= rho``, is outside (coal)."""
    rng = np.random.default_rng(1)
    X = rng.uniform([-0.1, -0.1, -0.15], [0.1, 0.1, 0.15], (100, 3))
    rad = rng.uniform(0.005, 0.02, 100)
    _, N, P = cylinder_clearance(CYL, X, rad)
    for n, p, r in zip(N, P, rad, strict=True):
        for _ in range(5):
            y = p + n * (r + rng.uniform(0, 0.02)) + rng.normal(0, 0.05, 3)
            y -= n * min(0.0, n @ (y - p) - r)  # onto the cut's side
            assert n @ (y - p) >= r - 1e-12
            assert _coal_distance(coal.Sphere(r), pin.SE3(np.eye(3), y)) >= -1e-7


@pytest.fixture(scope="module")
def setup():
    return ga.build_setup(validate(hydra_config("grasp_arm", "profile=quick",
                                                "move_arm=true")))


def test_link_points_of_the_bmi_equal_fk(setup):
    """Fingertip targets from FK of random angles: at the converged kinematic BMI every ball
    centre written by LinkKinematics equals pinocchio FK of the recovered angles."""
    robot, balls = setup.robot, setup.balls
    rng = np.random.default_rng(7)
    q_t = setup.reference.copy()
    for n in setup.free:
        i = robot.idx_q(n)
        q_t[i] += rng.uniform(-0.2, 0.2)
    q_t = np.clip(q_t, robot.model.lowerPositionLimit, robot.model.upperPositionLimit)
    prob = BMIProblem()
    kin = LinkKinematics(prob, robot, setup.free, setup.reference)
    prob.add_constraints([t == p for t, p in zip(kin.tips, robot.fingertip_centres(q_t),
                                                 strict=True)])
    exprs = {}
    for jid in np.unique(balls.joint_ids):
        fr = kin.link_frame(int(jid))
        if fr is not None:
            exprs[int(jid)] = fr
    res = prob.solve(tol=1e-4, max_iterations=100, seed=0)
    assert res.converged
    q = kin.configuration()
    X = ball_centres(robot.model, q, balls)
    for jid, (a, p, R9) in exprs.items():
        sel = np.flatnonzero(balls.joint_ids == jid)
        C = kin.in_anchor_frame(jid, a, balls.centres[sel])
        pv = np.asarray(p.value if hasattr(p, "value") else p, dtype=float)
        R = np.asarray(R9.value, dtype=float).reshape(3, 3, order="F")
        np.testing.assert_allclose(C @ R.T + pv, X[sel], atol=2e-4)


def _committed(iteration: str) -> tuple[object, np.ndarray]:
    if not (TABLES / "joints.csv").exists():
        pytest.skip("no committed grasp_arm tables")
    cfg = validate(hydra_config("grasp_arm"))
    s = ga.build_setup(cfg)
    J = pd.read_csv(TABLES / "joints.csv")
    it = J["iteration"].min() if iteration == "initial" else J["iteration"].max()
    g = J[J["iteration"] == it]
    return cfg, s.robot.configuration(dict(zip(g["joint"], g["q"], strict=True)))


def _pybullet_depths(cfg, robot, q: np.ndarray) -> dict[str, float]:  # noqa: ANN001
    """pybullet's closest distance of every arm and hand link to the cylinder (its collision
    shapes: boxes, spheres, convex hulls of the meshes), negative inside."""
    import pybullet as pb

    from cwslib.sim.robot import package_search_path

    c = pb.connect(pb.DIRECT)
    try:
        shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=CYL.radius, height=CYL.height,
                                        physicsClientId=c)
        cyl = pb.createMultiBody(0.0, shape, -1, [0.0, 0.0, 0.0], physicsClientId=c)
        out: dict[str, float] = {}
        for urdf, M in ((cfg.robot.arm_urdf, robot.base),
                        (cfg.robot.hand_urdf, robot.frame_placement(q, robot.palm))):
            path = data_path(urdf)
            pb.setAdditionalSearchPath(str(package_search_path(Path(path))), physicsClientId=c)
            quat = pin.Quaternion(M.rotation)
            body = pb.loadURDF(str(path), M.translation.tolist(),
                               [quat.x, quat.y, quat.z, quat.w], useFixedBase=True,
                               physicsClientId=c)
            names = {-1: "base"}
            for j in range(pb.getNumJoints(body, physicsClientId=c)):
                info = pb.getJointInfo(body, j, physicsClientId=c)
                names[j] = info[12].decode()
                jn = info[1].decode()
                if info[2] != pb.JOINT_FIXED and robot.model.existJointName(jn):
                    pb.resetJointState(body, j, float(q[robot.idx_q(jn)]), physicsClientId=c)
            pb.performCollisionDetection(physicsClientId=c)
            for p in pb.getClosestPoints(body, cyl, 0.01, physicsClientId=c):
                key = names[p[3]]
                out[key] = min(out.get(key, np.inf), float(p[8]))
        return out
    finally:
        pb.disconnect(physicsClientId=c)


def test_committed_final_grasp_links_outside_cylinder():
    """At the committed final grasp every arm and hand link is outside the cylinder within
    1 mm by pybullet (the rule of grasp_arm.penetration; the contact fingertip spheres touch
    it), and by coal's signed distance every collision geometry off the contact fingertips'
    joints is outside (on those joints the ball next to the thumb's tip is left out of the
    sphere cover: coal's depth there is reported, not bounded, see docs/grasp_arm.md)."""
    cfg, q = _committed("final")
    robot = ga.build_setup(cfg).robot
    depths = _pybullet_depths(cfg, robot, q)
    assert min(depths.values()) >= -1e-3, sorted(depths.items(), key=lambda kv: kv[1])[:5]
    arm = pin.buildModelFromUrdf(data_path(cfg.robot.arm_urdf))
    hand = pin.buildModelFromUrdf(data_path(cfg.robot.hand_urdf))
    model, geom = pin.appendModel(arm, hand, load_collision_model(data_path(cfg.robot.arm_urdf),
                                                                 arm),
                                  load_collision_model(data_path(cfg.robot.hand_urdf), hand),
                                  arm.getFrameId(cfg.robot.flange),
                                  placement(cfg.robot.mount_xyz, cfg.robot.mount_rpy))
    data, gdata = model.createData(), geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata, q)
    tip_joints = {robot.model.frames[robot.model.getFrameId(t)].parentJoint for t in robot.tips}
    coal_d = {go.name: _coal_distance(go.geometry, robot.base * gdata.oMg[k])
              for k, go in enumerate(geom.geometryObjects) if go.parentJoint not in tip_joints}
    assert min(coal_d.values()) >= 0.0, sorted(coal_d.items(), key=lambda kv: kv[1])[:5]


@pytest.mark.slow
def test_hold_drops_the_object_with_one_finger_removed(setup):
    """The committed start grasp holds the cylinder in pybullet; with the thumb's force off and
    the thumb opened (the finger opposing the other two) it drops it."""
    cfg, q = _committed("initial")
    s = ga.build_setup(cfg)
    st = HoldSettings(settle_s=0.5, s_max=2.0)
    g = world_gravity(s.robot)
    cs = fingertip_contacts(s.robot, q, s.geometry, cfg.object.mu, cfg.object.num_edges)
    F = planned_forces(cs, s.geometry.centre, g, st)
    d = np.zeros((1, 6))
    d[0, 0] = 0.1
    urdf = data_path(cfg.robot.hand_urdf)
    held = hold_test(s.robot, q, urdf, s.geometry, F, g, cfg.object.mu, d, st)
    assert held.settled
    F1 = F.copy()
    F1[0] = 0.0  # the thumb (tips: thumb, index, middle)
    q1 = q.copy()
    for n in ("joint_12.0", "joint_13.0", "joint_14.0", "joint_15.0"):
        q1[s.robot.idx_q(n)] = s.robot.model.lowerPositionLimit[s.robot.idx_q(n)]
    dropped = hold_test(s.robot, q1, urdf, s.geometry, F1, g, cfg.object.mu, d, st)
    assert not dropped.settled and dropped.worst == 0.0
