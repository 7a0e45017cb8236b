"""Joint-torque demand of a walls motion (cwslib.walls.torques) against an independent LP.

The oracle rebuilds the knot's LP with scipy's HiGHS: contact-point Jacobians by central
finite differences of the forward kinematics (``pin.integrate`` along each tangent direction),
gravity and inertial torques from ``pin.rnea`` at the knot, the cone edges from the contact
normals and friction coefficients, and minimizes the largest torque-to-limit ratio."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from conftest import hydra_config
from scipy.optimize import linprog

from cwslib.walls import WholeBody
from cwslib.walls.torques import knot_contact_points, knot_torques
from experiments.config import validate
from experiments.walls import build_scene
from experiments.walls_dynamic import knot_forces, trajectory_from_tables

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "results" / "walls" / "tables"


@pytest.fixture(scope="module")
def setup():
    cfg = validate(hydra_config("walls"))
    robot = WholeBody.from_spec(cfg.robot)
    scene = build_scene(cfg, robot)
    traj = trajectory_from_tables(robot, TABLES, "initial")
    forces = knot_forces(pd.read_csv(TABLES / "forces_initial.csv"), traj.num_knots)
    return robot, scene, traj, forces


def _fd_point_jacobian(model, q, frame, point, h=1e-6):
    data = model.createData()

    def pos(qq):
        pin.framesForwardKinematics(model, data, qq)
        return data.oMf[model.getFrameId(frame)].act(np.asarray(point, float))

    J = np.zeros((3, model.nv))
    for k in range(model.nv):
        e = np.zeros(model.nv)
        e[k] = h
        J[:, k] = (pos(pin.integrate(model, q, e)) - pos(pin.integrate(model, q, -e))) / (2 * h)
    return J


def _edges(n, t, mu, m):
    b = np.cross(n, t)
    ang = 2 * np.pi * np.arange(m) / m
    E = n[:, None] + mu * (np.outer(t, np.cos(ang)) + np.outer(b, np.sin(ang)))
    return E / np.linalg.norm(E, axis=0)


@pytest.mark.parametrize("knot", [0, 2])
def test_best_ratio_matches_an_independent_lp(setup, knot):
    robot, scene, traj, forces = setup
    model = robot.model
    res = knot_torques(robot, scene, traj, forces)[knot]
    q, v = traj.q[knot], traj.v[knot]
    a = (traj.v[knot] - traj.v[knot - 1]) / traj.dt[knot] if knot else np.zeros(model.nv)
    tau_id = pin.rnea(model, model.createData(), q, v, a)
    cols, bounded = [], []
    pts = knot_contact_points(scene, knot, forces[knot])
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    for c, j, _ in pts:
        plane = scene.plane(c)
        J = _fd_point_jacobian(model, q, c.frame, c.points[j])
        E = _edges(np.asarray(plane.normal, float), np.asarray(plane.tangent, float), c.mu,
                   c.num_edges)
        cols.append(J.T @ E)
        bounded.append(c.max_force if c.is_bounded else None)
    JG = np.hstack(cols)
    nl = JG.shape[1]
    limit = np.asarray(model.effortLimit, float)[6:]
    # x = [lambda, s]; min s; JG_base lambda = tau_base; |tau_j - JG_j lambda| <= s limit_j
    c_obj = np.zeros(nl + 1)
    c_obj[-1] = 1.0
    A_eq = np.hstack([JG[:6], np.zeros((6, 1))])
    A_ub = np.vstack([np.hstack([-JG[6:], -limit[:, None]]), np.hstack([JG[6:], -limit[:, None]])])
    b_ub = np.concatenate([-tau_id[6:], tau_id[6:]])
    rows, col = [], 0
    for (c, _, _), bound in zip(pts, bounded, strict=True):
        if bound is not None:
            r = np.zeros(nl + 1)
            r[col:col + c.num_edges] = 1.0
            rows.append((r, bound))
        col += c.num_edges
    if rows:
        A_ub = np.vstack([A_ub] + [r for r, _ in rows])
        b_ub = np.concatenate([b_ub, [b for _, b in rows]])
    lp = linprog(c_obj, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=tau_id[:6],
                 bounds=[(0, None)] * nl + [(None, None)], method="highs")
    assert lp.status == 0
    assert res.best_ratio == pytest.approx(lp.fun, rel=2e-3, abs=1e-4)
    # the planned forces: their torque ratio from the finite-difference Jacobians
    f = np.concatenate([np.asarray(f, float) for _, _, f in pts])
    Jall = np.vstack([_fd_point_jacobian(model, q, c.frame, c.points[j]) for c, j, _ in pts])
    tau = tau_id - Jall.T @ f
    assert res.plan_ratio == pytest.approx(np.max(np.abs(tau[6:]) / limit), rel=1e-4)
    assert res.best_ratio <= res.plan_ratio + 1e-6 or res.base_residual > 1e-3


def test_static_torque_function_against_pinocchio(setup):
    """The NLP's quasi-static torque rows (``nlp.torque_limit``) at a knot's configuration and
    random cone weights: ``rnea(q, 0, 0) - sum_k J_k^T f_k`` by pinocchio, over m g."""
    import casadi as ca

    from cwslib.walls.torques import static_torque_function

    robot, scene, traj, _ = setup
    model = robot.model
    mg = robot.mass * 9.81
    rng = np.random.default_rng(0)
    contacts = []
    for c in scene.active(0):
        E = c.contacts(np.zeros((1, 3)), scene.plane(c))[0].edges.T
        contacts.append((c, (c.max_force / mg if c.is_bounded else 1.0) * E))
    F = static_torque_function(robot, contacts, mg)
    q = traj.q[0]
    lams = [rng.uniform(0, 0.3, c.num_edges) for c, _ in contacts for _ in c.points]
    tau = np.asarray(F(q, *lams)).ravel() * mg
    data = model.createData()
    ref = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv)).copy()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    k = 0
    for c, SE in contacts:
        fid = model.getFrameId(c.frame)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        for j in range(len(c.points)):
            r = data.oMf[fid].rotation @ np.asarray(c.points[j], float)
            Jp = J[:3] - pin.skew(r) @ J[3:]
            ref -= Jp.T @ (SE @ lams[k]) * mg
            k += 1
    assert np.abs(tau - ref[6:]).max() < 1e-7 * max(1.0, np.abs(ref).max())
    assert isinstance(F, ca.Function)
