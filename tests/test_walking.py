"""Chapter 4: the CWS and ZMP walking planners, the evaluator and the walking pipeline.

Every number is checked against something computed here without the code under test:
closed-form margins and friction relaxations of a single foot, a brute-force facet
enumeration of the linearized contact wrench cone (every 5-subset of generators), scipy LPs
over the edge multipliers (``oracles.lp_member``), Drake's ``ZmpPlanner`` and pinocchio.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from oracles import cone_edges, lp_member, transform

import cwslib
from cwslib import Contact
from cwslib.contact_sets import rpy_to_rotation
from cwslib.planning import (
    ContactSchedule,
    CWSPlannerWeights,
    Footstep,
    build_schedule,
    cinderblock_course,
    cinderblock_footsteps,
    evaluate_plan,
    flat_footsteps,
    plan_cws,
    plan_zmp,
)
from cwslib.planning.evaluate import cws_margins, friction_violation
from cwslib.planning.zmp_planner import zmp_reference

G = 9.81

# The pipeline's settings (conf/walking/config.yaml) and quick-profile sizes.
SIZES = {"polytope": (0.3, 0.3, 0.1), "ellipsoid": (0.35, 0.35, 0.12)}
WEIGHTS = CWSPlannerWeights(cam=30.0, margin=10.0, acceleration=10.0)
MIN_MARGIN = 5.0
HEIGHT_SMOOTHING = 1.0  # s
FLAT_SCHEDULE = (0.1, 1.0, 0.8, 0.4, 1.0)  # dt, initial_double, single, double, final_double
TERRAIN_SCHEDULE = (0.1, 1.5, 1.2, 0.3, 1.6)
PLANNERS = ("cws_polytope", "cws_ellipsoid", "zmp")
GROUNDS = ("flat", "terrain")
KNOT_COLUMNS = ("knot,t,com_x,com_y,com_z,comd_x,comd_y,comd_z,comdd_x,comdd_y,comdd_z,"
                "kO_x,kO_y,kO_z,kOd_x,kOd_y,kOd_z,pw_x,pw_y,pw_z,margin,friction_violation,"
                "normalized_cam").split(",")
CONTACT_COLUMNS = ("knot,t,contact,px,py,pz,nx,ny,nz,tx,ty,tz,mu,num_edges,"
                   "max_force").split(",")
INFEASIBLE_STEPS = ("flat.footsteps=[{side:left,position:[0,0.085,0]},"
                    "{side:right,position:[0,-0.085,0]},{side:left,position:[3.0,0.085,0]}]")


# ----------------------------------------------------------------------------- oracles
def facet_normals(gens: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Unit facet normals ``a`` (``a . g <= 0`` for every generator) of ``cone(gens)`` in R^6,
    by brute force: the normal of every rank-5 subset of 5 generators (signed 5x5 minors)
    that has all generators on one side."""
    Gn = gens / np.linalg.norm(gens, axis=1, keepdims=True)
    M = Gn[np.array(list(itertools.combinations(range(len(Gn)), 5)))]
    a = np.stack([(-1) ** j * np.linalg.det(np.delete(M, j, axis=2)) for j in range(6)], axis=1)
    norm = np.linalg.norm(a, axis=1)
    a = a[norm > 1e-9] / norm[norm > 1e-9, None]
    side = a @ Gn.T
    A = np.vstack([a[np.all(side <= tol, axis=1)], -a[np.all(side >= -tol, axis=1)]])
    _, first = np.unique(np.round(A, 7), axis=0, return_index=True)
    return A[np.sort(first)]


def generators_of(contacts: list[Contact]) -> np.ndarray:
    """Rows ``[e; p x e]`` with the edges of Eq. (3.2) rebuilt from n, t, mu (oracles)."""
    return np.array([np.r_[e, np.cross(c.position, e)] for c in contacts
                     for e in cone_edges(c.normal, c.mu, c.num_edges, c.tangent)])


def facet_margin(A: np.ndarray, wrench: np.ndarray, pw: np.ndarray,
                 Q_w: np.ndarray | None = None) -> float:
    """Eq. (4.8) from the facets ``A w <= 0``: ``min_i -a_i.w / sqrt(a_i^T T Q^-1 T^T a_i)``."""
    T = transform(pw)
    S = T @ np.linalg.inv(np.eye(6) if Q_w is None else Q_w) @ T.T
    return float(np.min(-(A @ wrench) / np.sqrt(np.einsum("ij,jk,ik->i", A, S, A))))


def contact_wrench(mass: float, r, rdd, kOd) -> np.ndarray:
    """Eq. (4.6) written out: ``[m rdd - m g; kOd - r x m g]`` with g = (0, 0, -9.81)."""
    r, rdd, kOd = (np.asarray(x, dtype=float) for x in (r, rdd, kOd))
    mg = np.array([0.0, 0.0, -mass * G])
    return np.concatenate([mass * rdd - mg, kOd - np.cross(r, mg)], axis=-1)


def nominal_com(schedule: ContactSchedule, com_height: float, smoothing: float) -> np.ndarray:
    """Region centre per knot: the mean of the active soles' centres, raised by
    ``com_height``, its height averaged over the knots within +-smoothing / 2 (the ends
    repeat the first / last value)."""
    c = np.array([np.mean([f.position for f in feet], axis=0) for feet in schedule.stance])
    half = int(round(0.5 * smoothing / np.mean(schedule.dt)))
    n = len(c)
    z = [np.mean([c[min(max(j, 0), n - 1), 2] for j in range(k - half, k + half + 1)])
         for k in range(n)]
    return np.column_stack([c[:, :2], np.asarray(z) + com_height])


def one_stance_schedule(feet: tuple[Footstep, ...], n: int) -> ContactSchedule:
    """``n`` knots 0.1 s apart, all with the same stance."""
    t = 0.1 * np.arange(n)
    return ContactSchedule(t, np.diff(t), [feet] * n, ["single" if len(feet) == 1 else "double"]
                           * n)


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def robot():
    from cwslib.robots.humanoid import humanoid_parameters

    return humanoid_parameters("talos_data/robots/talos_reduced.urdf", "left_sole_link",
                               "right_sole_link", "talos_data/robots/talos_reduced_box.urdf",
                               "leg_left_6_link", "talos_data/srdf/talos.srdf", "half_sitting")


@pytest.fixture(scope="module")
def schedules(robot):
    """The quick profile's walks: 3 flat steps, and the 2-row cinderblock course."""
    flat = flat_footsteps(3, 0.25, robot.step_width, robot.sole_half_length,
                          robot.sole_half_width, 1.0, 4)
    blocks = cinderblock_course(rows_x=[0.4, 0.8], heights=[[0.2, 0.2], [0.2, 0.35]])
    terrain = cinderblock_footsteps(blocks, robot.sole_half_length, robot.sole_half_width,
                                    0.4, 1.0, 4)
    return {"flat": build_schedule(flat, *FLAT_SCHEDULE),
            "terrain": build_schedule(terrain, *TERRAIN_SCHEDULE)}


@pytest.fixture(scope="module")
def plans(robot, schedules):
    """(plan, evaluation) per (ground, region), with the pipeline's planner settings."""
    out = {}
    for ground, region in itertools.product(GROUNDS, SIZES):
        sch = schedules[ground]
        plan = plan_cws(sch, robot.mass, robot.com_height, region, SIZES[region], WEIGHTS,
                        min_margin=MIN_MARGIN, height_smoothing=HEIGHT_SMOOTHING)
        out[ground, region] = plan, evaluate_plan(plan, sch, robot.com_height)
    return out


CASES = list(itertools.product(GROUNDS, SIZES))


# ----------------------------------------------------------------------------- 1. planner
@pytest.mark.parametrize(("ground", "region"), CASES)
def test_cws_plan_is_feasible_with_positive_evaluated_margin(plans, schedules, robot,
                                                             ground, region):
    plan, ev = plans[ground, region]
    sch = schedules[ground]
    assert plan.stats["status"] == "optimal"
    # the evaluator, not the planner's slack: positive everywhere, and at least min_margin
    assert np.all(ev.margin > 0), np.flatnonzero(ev.margin <= 0)
    assert ev.margin.min() >= MIN_MARGIN - 1e-6
    assert np.max(ev.friction_violation) == 0.0
    # the evaluator's margin of the returned arrays, recomputed here from Eq. (4.6)
    W = contact_wrench(robot.mass, plan.r, plan.rdd, plan.kOd)
    np.testing.assert_allclose(plan.wrench(), W, atol=1e-9)
    assert np.all(cws_margins(sch, W, plan.pw) >= MIN_MARGIN - 1e-6)


@pytest.mark.parametrize(("ground", "region"), CASES)
def test_cws_plan_obeys_integration_and_boundary_conditions(plans, schedules, robot,
                                                            ground, region):
    plan, _ = plans[ground, region]
    dt = np.diff(schedules[ground].t)[:, None]
    r, rd, rdd, kO, kOd = plan.r, plan.rd, plan.rdd, plan.kO, plan.kOd
    np.testing.assert_allclose(rd[1:] - rd[:-1], rdd[1:] * dt, atol=1e-6)  # (4.1a)
    np.testing.assert_allclose(r[1:] - r[:-1], 0.5 * (rd[1:] + rd[:-1]) * dt, atol=1e-6)  # (4.1b)
    np.testing.assert_allclose(kO[1:] - kO[:-1], kOd[1:] * dt, atol=1e-6)  # (4.1c)
    for x in (rd[0], rd[-1], rdd[0], kO[0], kO[-1], kOd[0]):
        np.testing.assert_allclose(x, 0.0, atol=1e-6)
    # starts and ends at the region centre (the default initial CoM, the final condition)
    centre = nominal_com(schedules[ground], robot.com_height, HEIGHT_SMOOTHING)
    np.testing.assert_allclose(r[[0, -1]], centre[[0, -1]], atol=1e-6)


@pytest.mark.parametrize(("ground", "region"), CASES)
def test_cws_plan_com_stays_in_region(plans, schedules, robot, ground, region):
    plan, _ = plans[ground, region]
    sch = schedules[ground]
    centre = nominal_com(sch, robot.com_height, HEIGHT_SMOOTHING)
    if ground == "terrain":  # the smoothing matters on the blocks
        raw = nominal_com(sch, robot.com_height, 0.0)
        assert np.max(np.abs(raw[:, 2] - centre[:, 2])) > 0.01
    size = np.asarray(SIZES[region])
    if region == "polytope":
        assert np.all(np.abs(plan.r - centre) <= size + 1e-6)
    else:
        assert np.all(np.linalg.norm((plan.r - centre) / size, axis=1) <= 1 + 1e-6)


@pytest.mark.parametrize("smoothing", [0.0, 0.35, HEIGHT_SMOOTHING])
def test_region_centres_are_the_smoothed_nominal_com(schedules, robot, smoothing):
    sch = schedules["terrain"]
    np.testing.assert_allclose(sch.region_centers(robot.com_height, smoothing),
                               nominal_com(sch, robot.com_height, smoothing), atol=1e-12)


# ----------------------------------------------------------------------------- 2. evaluator
@pytest.mark.parametrize(("position", "yaw"), [((0.0, 0.0, 0.0), 0.0), ((0.3, 0.2, 0.1), 0.7)])
def test_margin_of_static_single_foot_matches_closed_form(robot, position, yaw):
    """Flat foot, CoM at height 0.8 above the sole centre shifted by dx along the foot's x,
    static. With p_w the sole centre and Q_w = I the binding facets are the CoP rows
    ``|tau_x| <= Y f_z`` and ``|tau_y| <= X f_z`` (in the sole frame), so
    ``margin = m g min((X - |dx|) / sqrt(1 + X^2), Y / sqrt(1 + Y^2))``; a translated, yawed
    foot gives the same value."""
    X, Y, m = robot.sole_half_length, robot.sole_half_width, robot.mass
    R = rpy_to_rotation(0.0, 0.0, yaw)
    foot = Footstep("left", np.array(position), R, X, Y, 1.0)
    dxs = np.array([0.0, 0.04, 0.08, -0.09, 0.1])
    coms = foot.position + dxs[:, None] * R[:, 0] + [0.0, 0.0, 0.8]
    W = contact_wrench(m, coms, np.zeros((len(dxs), 3)), np.zeros((len(dxs), 3)))
    pw = np.tile(foot.position, (len(dxs), 1))
    got = cws_margins(one_stance_schedule((foot,), len(dxs)), W, pw)
    hand = m * G * np.minimum((X - np.abs(dxs)) / np.hypot(1, X), Y / np.hypot(1, Y))
    np.testing.assert_allclose(got, hand, rtol=1e-7)
    # the same from the brute-force facets of the foot's cone
    A = facet_normals(generators_of(foot.contacts()))
    np.testing.assert_allclose([facet_margin(A, w, p) for w, p in zip(W, pw, strict=True)],
                               hand, rtol=1e-7)


def test_margin_of_tilted_stances_matches_facet_enumeration(robot):
    """Dynamic wrenches, tilted feet, a non-identity Q_w: cws_margins against the facet
    oracle, and the sign against an LP over the edge multipliers."""
    X, Y, m = robot.sole_half_length, robot.sole_half_width, robot.mass
    left = Footstep("left", np.array([0.4, 0.0, 0.2]), rpy_to_rotation(0.0, -0.26, 1.57),
                    X, Y, 0.4)
    right = Footstep("right", np.array([0.4, -0.4, 0.35]), rpy_to_rotation(0.1, -0.26, 0.0),
                     X, Y, 0.4)
    Q_w = np.diag([1.0, 2.0, 1.0, 10.0, 10.0, 30.0])
    rng = np.random.default_rng(4)
    for feet in ((left,), (left, right)):
        n = 6
        centre = np.mean([f.position for f in feet], axis=0)
        r = centre + [0.0, 0.0, 0.85] + rng.uniform(-0.15, 0.15, (n, 3))
        rdd = rng.uniform(-2.0, 2.0, (n, 3))
        kOd = m * np.cross(r, rdd) + rng.uniform(-20.0, 20.0, (n, 3))
        W = contact_wrench(m, r, rdd, kOd)
        pw = np.tile(np.mean([c.position for f in feet for c in f.contacts()], axis=0), (n, 1))
        contacts = [c for f in feet for c in f.contacts()]
        A = facet_normals(generators_of(contacts))
        for Q in (None, Q_w):
            got = cws_margins(one_stance_schedule(feet, n), W, pw, Q)
            want = [facet_margin(A, w, p, Q) for w, p in zip(W, pw, strict=True)]
            np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-7)
        for w, eps in zip(W, got, strict=True):
            if abs(eps) > 1e-3:
                assert lp_member(contacts, w) == (eps > 0)
        assert np.any(got > 0) and np.any(got < 0)  # both sides exercised


@pytest.mark.parametrize(("position", "rpy", "mu"), [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.0),
    ((0.3, -0.2, 0.25), (0.1, -0.26, 2.0), 0.4),
])
def test_friction_violation_matches_hand_relaxation(robot, position, rpy, mu):
    """A foot whose four corners share the normal n, pushed with an aggregate force
    ``f = f_n n + f_t`` through its centre (zero torque about it). Relaxed cones
    ``|f_t,i| <= mu f_n,i + t`` give ``|f_t| <= sum |f_t,i| <= mu f_n + 4 t``, and equal
    shares ``f / 4`` per corner (zero torque since the corners sum to the centre) attain it,
    so ``t* = max(0, (|f_t| - mu f_n) / 4)``."""
    R = rpy_to_rotation(*rpy)
    foot = Footstep("left", np.array(position), R, robot.sole_half_length,
                    robot.sole_half_width, mu)
    fn = robot.mass * G
    tangential = [(0.0, 0.0), (0.5 * mu * fn, 0.0), (1.2 * mu * fn, 0.0),
                  (0.7 * mu * fn, 0.9 * mu * fn), (-2.0 * mu * fn, 0.5 * mu * fn),
                  (0.0, -0.99 * mu * fn)]
    f = np.array([fn * R[:, 2] + a * R[:, 0] + b * R[:, 1] for a, b in tangential])
    W = np.hstack([f, np.cross(foot.position, f)])
    hand = np.maximum(0.0, (np.hypot(*np.array(tangential).T) - mu * fn) / 4)
    viol, forces = friction_violation(one_stance_schedule((foot,), len(W)), W)
    np.testing.assert_allclose(viol, hand, rtol=1e-5, atol=1e-5 * fn)
    assert np.all(viol[hand == 0] == 0.0)
    assert np.all(viol[hand > 0] > 0)
    # the forces behind it produce the wrench and sit in the relaxed cones
    P = foot.corners()
    for w, F, t in zip(W, forces, viol, strict=True):
        np.testing.assert_allclose(np.r_[F.sum(0), np.cross(P, F).sum(0)], w,
                                   atol=1e-6 * fn)
        fnorm = F @ R[:, 2]
        ft = np.linalg.norm(F - fnorm[:, None] * R[:, 2], axis=1)
        assert np.all(ft <= mu * fnorm + t + 1e-5 * fn)


# ----------------------------------------------------------------------------- 3. ZMP
def drake_com(schedule: ContactSchedule, x0_xy: np.ndarray, height: float,
              r_over_q: float) -> np.ndarray:
    """Drake's ZmpPlanner on the zero-order-hold reference of ``zmp_reference`` at the knots,
    Q_y = I, R = r_over_q I, x0 = (CoM xy, zero velocity); CoM xy at the knots."""
    from pydrake.planning import ZmpPlanner
    from pydrake.trajectories import PiecewisePolynomial

    zmp_d = PiecewisePolynomial.ZeroOrderHold(schedule.t, zmp_reference(schedule).T)
    planner = ZmpPlanner()
    planner.Plan(zmp_d, np.r_[x0_xy, 0.0, 0.0], height, G, np.eye(2), r_over_q * np.eye(2))
    com = planner.get_nominal_com()
    return np.array([com.value(t).ravel() for t in schedule.t])


def zmp_vs_drake(robot, num_steps: int, schedule: tuple) -> float:
    """Largest CoM xy distance at the knots between plan_zmp and Drake (our weights:
    zmp_weight 1, acceleration_weight 1e-3, so R = 1e-3 I)."""
    steps = flat_footsteps(num_steps, 0.25, robot.step_width, robot.sole_half_length,
                           robot.sole_half_width, 1.0, 4)
    sch = build_schedule(steps, *schedule)
    plan = plan_zmp(sch, robot.mass, robot.com_height, zmp_weight=1.0,
                    acceleration_weight=1e-3)
    com = drake_com(sch, plan.r[0, :2], robot.com_height, 1e-3 / 1.0)
    return float(np.max(np.linalg.norm(com - plan.r[:, :2], axis=1)))


@pytest.mark.parametrize(("num_steps", "schedule"), [
    (3, (0.02, 1.0, 0.8, 0.4, 1.0)),   # the quick-profile walk, knots every 20 ms
    (14, (0.05, 1.5, 0.8, 0.4, 1.5)),  # the full profile's flat walk (397 knots)
])
def test_zmp_planner_matches_drake_within_1cm(robot, num_steps, schedule):
    """Acceptance criterion: within 1 cm of Drake's continuous-time ZMP planner. The gap is
    the O(dt) discretization of plan_zmp (piecewise-constant CoM acceleration, ZMP cost
    sampled at the knots), see the next test: about 1.9 cm at the quick profile's dt = 0.1 s,
    so the quick walk is compared at dt = 0.02 s."""
    assert zmp_vs_drake(robot, num_steps, schedule) < 0.01


def test_zmp_drake_gap_is_first_order_discretization(robot):
    gaps = [zmp_vs_drake(robot, 3, (dt, 1.0, 0.8, 0.4, 1.0)) for dt in (0.04, 0.02)]
    assert 1.6 < gaps[0] / gaps[1] < 2.4, gaps  # halving dt halves the gap
    # the terminal condition is not the cause: a longer final stand changes nothing
    longer = zmp_vs_drake(robot, 3, (0.04, 1.0, 0.8, 0.4, 3.0))
    assert abs(longer - gaps[0]) < 1e-4, (longer, gaps[0])


# ----------------------------------------------------------------------------- 4. CAM bound
@pytest.mark.parametrize(("ground", "region"), CASES)
def test_cam_bound_dominates_centroidal_angular_momentum(plans, schedules, robot,
                                                         ground, region):
    """s >= |k_G|_1 with k_G = k_O - m r x rd (Eq. 4.13); and s is the robust bound over the
    whole CoM region, recomputed here: box vertices (Eq. 4.17) or the ellipsoid's closed
    form ``max_r w.(kO - m r x rd) = w.kO - m r*.(rd x w) + m |a o (rd x w)|``."""
    plan, _ = plans[ground, region]
    m = robot.mass
    s = plan.slack["cam_bound"]
    kG = plan.kO - m * np.cross(plan.r, plan.rd)
    l1 = np.abs(kG).sum(axis=1)
    assert np.all(s >= l1 - 1e-6 * (1 + np.abs(s))), np.min(s - l1)
    sch = schedules[ground]
    centre = nominal_com(sch, robot.com_height, HEIGHT_SMOOTHING)
    size = np.asarray(SIZES[region])
    signs = np.array(list(itertools.product((1.0, -1.0), repeat=3)))
    if region == "polytope":
        V = centre[:, None, :] + (signs * size)[None]  # (N, 8, 3)
        k = plan.kO[:, None, :] - m * np.cross(V, plan.rd[:, None, :])  # (N, 8 vertices, 3)
        robust = np.max(k @ signs.T, axis=(1, 2))
    else:
        c = np.cross(plan.rd[:, None, :], signs[None])  # rd x w, (N, 8, 3)
        robust = np.max(plan.kO @ signs.T - m * np.einsum("nk,nik->ni", centre, c)
                        + m * np.linalg.norm(c * size, axis=2), axis=1)
    assert np.all(robust >= l1 - 1e-6 * (1 + l1))
    np.testing.assert_allclose(s, robust, rtol=1e-5, atol=1e-5)  # s is minimized onto it


# ----------------------------------------------------------------------------- 5. infeasible
def three_metre_step(robot) -> ContactSchedule:
    R = np.eye(3)
    hl, hw = robot.sole_half_length, robot.sole_half_width
    steps = [Footstep("left", np.array([0.0, 0.085, 0.0]), R, hl, hw, 1.0),
             Footstep("right", np.array([0.0, -0.085, 0.0]), R, hl, hw, 1.0),
             Footstep("left", np.array([3.0, 0.085, 0.0]), R, hl, hw, 1.0)]
    return build_schedule(steps, *FLAT_SCHEDULE)


def named_knot(message: str, sch: ContactSchedule) -> int:
    """The knot number in the message; it must lie around the 3 m step (from the swing's
    first knot to the landing's first knot) and come with its time."""
    match = re.search(r"knot\D*?(\d+) \(t = ([0-9.]+) s\)", message)
    assert match, message
    k = int(match.group(1))
    swing = [i for i, p in enumerate(sch.phase) if p == "single"]
    assert swing[0] <= k <= swing[-1] + 1, (k, message)
    assert float(match.group(2)) == pytest.approx(sch.t[k], abs=0.006)
    return k


@pytest.mark.parametrize("region", SIZES)
def test_infeasible_step_raises_solver_error_naming_the_knot(robot, region):
    sch = three_metre_step(robot)
    with pytest.raises(cwslib.SolverError, match="knot") as info:
        plan_cws(sch, robot.mass, robot.com_height, region, SIZES[region], WEIGHTS,
                 min_margin=MIN_MARGIN)
    named_knot(str(info.value), sch)


def tree_digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_pipeline_infeasible_step_fails_and_writes_nothing(run_pipeline, robot, quick_run,
                                                            tmp_path):
    sch = three_metre_step(robot)
    fresh = tmp_path / "results" / "fresh"
    proc = run_pipeline("walking", "profile=quick", f"out_dir={fresh}", "grounds=[flat]",
                        INFEASIBLE_STEPS, cwd=tmp_path, timeout=300)
    assert proc.returncode != 0
    named_knot(proc.stderr, sch)
    assert not fresh.exists()
    assert not list(fresh.parent.glob(".fresh.staging-*"))
    status = json.loads((fresh.parent / ".status" / "fresh.json").read_text())
    assert status["status"] == "failed" and "knot" in status["message"]
    # earlier results are left as they were
    earlier = tmp_path / "results" / "earlier"
    shutil.copytree(quick_run, earlier)
    before = tree_digest(earlier)
    proc = run_pipeline("walking", "profile=quick", f"out_dir={earlier}", "grounds=[flat]",
                        INFEASIBLE_STEPS, cwd=tmp_path, timeout=300)
    assert proc.returncode != 0 and "knot" in proc.stderr
    assert tree_digest(earlier) == before
    assert not list(earlier.parent.glob(".earlier.staging-*"))


# ----------------------------------------------------------------------------- 6. pipeline
@pytest.fixture(scope="module")
def quick_run(quick_pipeline) -> Path:
    return quick_pipeline("walking")


@pytest.fixture(scope="module")
def pinocchio_mass() -> float:
    import pinocchio as pin

    from cwslib.robots.models import robot_data_dir

    urdf = robot_data_dir() / "talos_data" / "robots" / "talos_reduced.urdf"
    return float(pin.computeTotalMass(pin.buildModelFromUrdf(str(urdf),
                                                             pin.JointModelFreeFlyer())))


def read_tables(out: Path, ground: str) -> tuple[dict[str, pd.DataFrame], pd.DataFrame]:
    tables = out / "tables"
    return ({p: pd.read_csv(tables / f"{ground}_{p}.csv") for p in PLANNERS},
            pd.read_csv(tables / f"{ground}_contacts.csv"))


def xyz(row: pd.Series, name: str) -> np.ndarray:
    """The ``<name>_x, <name>_y, <name>_z`` entries of a table row."""
    return row[[f"{name}_{a}" for a in "xyz"]].to_numpy(float)


@pytest.mark.slow
def test_metrics_contract(quick_run, pinocchio_mass):
    metrics = json.loads((quick_run / "metrics.json").read_text())
    assert all(isinstance(v, int | float | str | bool) for k, v in metrics.items()
               if k != "run.overrides")
    assert metrics["robot_mass_kg"] == pytest.approx(pinocchio_mass, rel=1e-12)
    keys = ("min_margin", "negative_margin_knots", "max_friction_violation",
            "max_normalized_cam", "solve_time_s", "build_time_s", "n_knots", "n_vars")
    for ground in GROUNDS:
        knots, _ = read_tables(quick_run, ground)
        for planner in PLANNERS:
            for key in keys:
                assert f"{ground}.{planner}.{key}" in metrics, f"{ground}.{planner}.{key}"
            get = {k: metrics[f"{ground}.{planner}.{k}"] for k in keys}
            table = knots[planner]
            assert get["n_knots"] == len(table)
            assert get["min_margin"] == pytest.approx(table["margin"].min(), rel=1e-8)
            assert get["negative_margin_knots"] == int((table["margin"] < 0).sum())
            assert get["max_friction_violation"] == pytest.approx(
                table["friction_violation"].max(), rel=1e-8, abs=1e-12)
            assert get["max_normalized_cam"] == pytest.approx(table["normalized_cam"].max(),
                                                              rel=1e-8, abs=1e-12)
            assert get["solve_time_s"] > 0 and get["build_time_s"] > 0 and get["n_vars"] > 0
    # flat: the larger RMS CoM distance of the two CWS plans to the ZMP plan, from the tables
    knots, _ = read_tables(quick_run, "flat")
    com = {p: knots[p][["com_x", "com_y", "com_z"]].to_numpy() for p in PLANNERS}
    rms = max(np.sqrt(np.mean(np.sum((com[p] - com["zmp"]) ** 2, axis=1)))
              for p in ("cws_polytope", "cws_ellipsoid"))
    assert metrics["flat.cws_vs_zmp_rms_com_m"] == pytest.approx(rms, rel=1e-6)


@pytest.mark.slow
def test_table_columns(quick_run):
    for ground in GROUNDS:
        knots, contacts = read_tables(quick_run, ground)
        for planner in PLANNERS:
            assert list(knots[planner].columns) == KNOT_COLUMNS, (ground, planner)
            assert knots[planner]["knot"].tolist() == list(range(len(knots[planner])))
        assert list(contacts.columns) == CONTACT_COLUMNS, ground
        assert sorted(contacts["knot"].unique()) == list(range(len(knots["zmp"])))
        assert set(contacts.groupby("knot").size()) <= {4, 8}


@pytest.mark.slow
@pytest.mark.parametrize("ground", GROUNDS)
def test_published_margins_recomputed_from_tables(quick_run, pinocchio_mass, ground):
    """Rebuild each sampled knot's cones from the contacts table, the planned wrench from the
    knot table, and the margin from the brute-force facets; the sign also by an LP."""
    knots, contacts = read_tables(quick_run, ground)
    n = len(knots["zmp"])
    rng = np.random.default_rng(7)
    sample = {int(knots[p]["margin"].idxmin()) for p in PLANNERS}
    sample |= {int(k) for k in rng.choice(n, 3, replace=False)}
    facets: dict[tuple, np.ndarray] = {}
    negative_seen = False
    for k in sorted(sample):
        rows = contacts[contacts["knot"] == k]
        cs = [Contact(r[["px", "py", "pz"]].to_numpy(float), r[["nx", "ny", "nz"]].to_numpy(float),
                      r["mu"], int(r["num_edges"]), tangent=r[["tx", "ty", "tz"]].to_numpy(float))
              for _, r in rows.iterrows()]
        for c in cs:
            np.testing.assert_allclose(c.edges, cone_edges(c.normal, c.mu, c.num_edges,
                                                           c.tangent), atol=1e-12)
        key = tuple(np.round(rows[["px", "py", "pz", "nx", "ny", "nz"]].to_numpy(), 9).ravel())
        if key not in facets:
            facets[key] = facet_normals(generators_of(cs))
        pw_expected = np.mean([c.position for c in cs], axis=0)
        for planner in PLANNERS:
            row = knots[planner].iloc[k]
            pw = xyz(row, "pw")
            np.testing.assert_allclose(pw, pw_expected, atol=1e-9)
            w = contact_wrench(pinocchio_mass, xyz(row, "com"), xyz(row, "comdd"),
                               xyz(row, "kOd"))
            eps = facet_margin(facets[key], w, pw)
            assert row["margin"] == pytest.approx(eps, rel=1e-6, abs=1e-5), (k, planner)
            if abs(eps) > 1e-3:
                assert lp_member(cs, w) == (eps > 0), (k, planner)
            negative_seen |= eps < 0
    if ground == "terrain":
        assert negative_seen  # the ZMP plan's worst knot leaves the cone on the blocks


@pytest.mark.slow
@pytest.mark.parametrize("ground", GROUNDS)
def test_positive_margin_implies_no_friction_violation(quick_run, ground):
    """The linearized cones are inscribed in the second-order ones: margin > 0 at a knot
    means the wrench is feasible with the true cones, i.e. a zero friction violation."""
    knots, _ = read_tables(quick_run, ground)
    for planner in PLANNERS:
        t = knots[planner]
        assert np.all(t.loc[t["margin"] > 1e-6, "friction_violation"] == 0), planner
        assert np.all(t["friction_violation"] >= 0), planner


@pytest.mark.slow
def test_terrain_zmp_friction_violation_bracketed_by_lps(quick_run, pinocchio_mass):
    """Where the ZMP plan leaves the cones on the blocks: the second-order cones lie between
    32-edge cones with mu (inscribed) and mu / cos(pi / 32) (circumscribed), so an LP over
    the inscribed edges succeeding means zero violation, and one over the circumscribed
    edges failing means a positive violation."""
    knots, contacts = read_tables(quick_run, "terrain")
    table = knots["zmp"]
    sure_zero = sure_positive = 0
    for k in np.flatnonzero(table["margin"].to_numpy() < 20.0):
        rows = contacts[contacts["knot"] == k]
        row = table.iloc[k]
        w = contact_wrench(pinocchio_mass, xyz(row, "com"), xyz(row, "comdd"), xyz(row, "kOd"))

        def cone(scale: float, rows=rows) -> list[Contact]:
            return [Contact(r[["px", "py", "pz"]].to_numpy(float),
                            r[["nx", "ny", "nz"]].to_numpy(float), r["mu"] * scale, 32,
                            tangent=r[["tx", "ty", "tz"]].to_numpy(float))
                    for _, r in rows.iterrows()]

        v = row["friction_violation"]
        if lp_member(cone(1.0), w):
            assert v == 0.0, k
            sure_zero += 1
        elif not lp_member(cone(1.0 / np.cos(np.pi / 32)), w):
            assert v > 0.0, k
            sure_positive += 1
    assert sure_zero > 0 and sure_positive > 0, (sure_zero, sure_positive)


@pytest.mark.slow
def test_normalized_cam_column(quick_run, pinocchio_mass):
    """``|k_G| / (M V H)`` with k_G = kO - m r x rd, H the robot's nominal CoM height and V
    the walking speed: the CoM's horizontal travel over the time from the first lift-off to
    the last touchdown (single-support knots: 4 contacts in the contacts table)."""
    metrics = json.loads((quick_run / "metrics.json").read_text())
    H = metrics["robot_com_height_m"]
    for ground in GROUNDS:
        knots, contacts = read_tables(quick_run, ground)
        single = np.flatnonzero(contacts.groupby("knot").size().to_numpy() == 4)
        tk = knots["zmp"]["t"].to_numpy()
        stepping = tk[single[-1]] + (tk[1] - tk[0]) - tk[single[0]]
        for planner in PLANNERS:
            t = knots[planner]
            r, rd, kO = (t[[f"{n}_{a}" for a in "xyz"]].to_numpy() for n in ("com", "comd", "kO"))
            kG = kO - pinocchio_mass * np.cross(r, rd)
            V = np.linalg.norm(r[-1, :2] - r[0, :2]) / stepping
            np.testing.assert_allclose(t["normalized_cam"],
                                       np.linalg.norm(kG, axis=1) / (pinocchio_mass * V * H),
                                       rtol=1e-6, atol=1e-8, err_msg=f"{ground} {planner}")


# ----------------------------------------------------------------------------- 7. config
@pytest.mark.parametrize(("override", "key"), [("planner.num_edges=2", "planner.num_edges"),
                                               ("terrain.mu_blocks=-1", "terrain.mu_blocks")])
def test_config_errors_name_the_key_before_solving(run_pipeline, tmp_path, override, key):
    out = tmp_path / "results" / "walking"
    proc = run_pipeline("walking", "profile=quick", f"out_dir={out}", override, cwd=tmp_path,
                        timeout=300)
    assert proc.returncode != 0
    # "<key>: <what is wrong>", not just Hydra echoing the override, and no traceback
    assert re.search(re.escape(key) + r"\s*:", proc.stderr), proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-2000:]
    # rejected before run_guarded: no results, no staging folder, no run status
    assert not out.exists()
    assert not (out.parent / ".status").exists()
    assert not list(out.parent.glob(".walking.staging-*"))
