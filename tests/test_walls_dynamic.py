"""The walls dynamic replay (cwslib.walls.dynamic_replay): pybullet's physics is the oracle.

A static stance (the committed optimized motion's first knot, hands and feet in contact, its
planned forces) held for a second under torque control stays put; the reference follows the
motion as Eq. (5.51) defines it between knots."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from conftest import hydra_config

from cwslib.walls import Trajectory, WallsScene, WholeBody
from cwslib.walls.dynamic_replay import dynamic_replay, reference_state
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
    traj = trajectory_from_tables(robot, TABLES, "optimized")
    return cfg, robot, scene, traj


def test_reference_is_the_backward_euler_motion(setup):
    """At a knot time the reference is the knot; inside an interval, q[i] (+) s v[i+1] dt."""
    _cfg, robot, _scene, traj = setup
    model = robot.model
    for i in range(1, traj.num_knots):
        q, v, a, k = reference_state(model, traj, traj.t[i] - 1e-12)
        assert k == i
        assert np.abs(pin.difference(model, q, traj.q[i])).max() < 1e-6
        assert v == pytest.approx(traj.v[i])
    t = 0.5 * (traj.t[3] + traj.t[4])
    q, _, _, _ = reference_state(model, traj, t)
    ref = pin.integrate(model, traj.q[3], 0.5 * traj.v[4] * traj.dt[4])
    assert np.abs(pin.difference(model, q, ref)).max() < 1e-9


@pytest.mark.slow
def test_static_stance_holds(setup):
    """The first knot (static, hands and feet in contact, their planned forces) held 1 s with
    the torques within the effort limits: no fall, the CoM within 5 mm and every contact point
    within 1 cm of where it started (the committed motion keeps its fingertips out of the walls:
    measured 2.3 mm and 5.7 mm; the motion committed before the collision rows had them 2-3 cm
    inside, and pybullet pushed them out: 4.5 cm, 7.8 cm without limits, a fall with them)."""
    cfg, robot, scene, traj = setup
    forces = knot_forces(pd.read_csv(TABLES / "forces_optimized.csv"),
                         traj.num_knots)
    N = 3
    still = Trajectory("still", np.repeat(traj.q[:1], N, 0), np.zeros((N, robot.nv)),
                       None, None, None, np.array([0.0, 0.4, 0.4]), None, None, robot.mass)
    contacts = tuple(replace(c, stances=((0, N - 1),), regions=(None,)) for c in scene.active(0))
    static = WallsScene(N, scene.surfaces, contacts, scene.geometry)
    res = dynamic_replay(robot, static, still, [forces[0]] * N, cfg.robot.urdf,
                         replace(cfg.dynamic_replay, hold=0.2, effort_limits=True))
    assert res.completed
    assert res.max_com_error_m < 0.005
    assert res.max_contact_slip_m < 0.01


def test_inverse_dynamics_keeps_torques_within_limits(setup):
    """The per-step QP: at a knot whose planned forces ask 1.3-4.7x the arms' effort limits
    (torques_initial.csv), the torques it returns stay within the limits while the free-flyer
    rows of M a + h = S^T tau + J^T f still hold (a force distribution within the limits
    exists there: best ratio < 1)."""
    from cwslib.walls.dynamic_replay import _planned_forces, _torques

    cfg, robot, scene, _ = setup
    traj = trajectory_from_tables(robot, TABLES, "initial")
    forces = knot_forces(pd.read_csv(TABLES / "forces_initial.csv"), traj.num_knots)
    model = robot.model
    data = model.createData()
    limit = np.asarray(model.effortLimit, float)[6:]
    q = traj.q[0]
    pts = _planned_forces(scene, forces, 0)
    tau = _torques(model, data, scene, q, np.zeros(model.nv), np.zeros(model.nv), pts,
                   cfg.dynamic_replay, limit)
    assert np.all(np.abs(tau[6:]) <= limit * (1 + 1e-6))
    assert np.abs(tau[:6]).max() < 1e-2
    free = _torques(model, data, scene, q, np.zeros(model.nv), np.zeros(model.nv), pts,
                    cfg.dynamic_replay, np.full_like(limit, np.inf))
    assert np.max(np.abs(free[6:]) / limit) > 1.0


def test_bounded_least_squares_against_scipy():
    """The residual-form QP of the replay against scipy's bounded least squares on a random
    problem (bounds as rows), and without any inequality row against numpy's lstsq."""
    from scipy.optimize import lsq_linear

    from cwslib.walls.dynamic_replay import _bounded_least_squares

    rng = np.random.default_rng(3)
    C = rng.normal(size=(12, 5)) * np.array([1e3, 1, 1, 1e-2, 1])
    d = rng.normal(size=12)
    x = _bounded_least_squares(C, d, -np.eye(5), np.zeros(5))  # x >= 0
    ref = lsq_linear(C, d, bounds=(0, np.inf), method="bvls").x
    assert np.allclose(x, ref, atol=1e-6)
    x = _bounded_least_squares(C, d, np.zeros((0, 5)), np.zeros(0))
    assert np.allclose(x, np.linalg.lstsq(C, d, rcond=None)[0], atol=1e-6)
