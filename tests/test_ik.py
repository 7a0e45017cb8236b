"""IK as BMIs (thesis Sec. 5.2.2, 5.3.5): quaternion algebra, the lifted formulation, the three
outcomes against closed-form reachability, UR5 targets from pinocchio FK, bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cwslib.bmi import solve_bmi
from cwslib.ik import (
    REACHABLE,
    UNREACHABLE,
    IKFormulation,
    IKSettings,
    IKSolver,
    JointSpec,
    KinematicsError,
    half_angle_bounds,
    kinematic_chain,
    place_base,
    serial_model,
)
from cwslib.ik.quaternion import (
    axis_quaternion,
    hamilton,
    quaternion_from_matrix,
    rotation_forms,
    rotation_matrix,
)
from cwslib.robots import robot_data_dir

UR5 = "ur_description/urdf/ur5_joint_limited_robot.urdf"


@pytest.fixture(scope="module")
def ur5():
    model = pin.buildModelFromUrdf(str(robot_data_dir() / UR5))
    return kinematic_chain(model, "tool0")


def planar(lengths, lower=-np.pi, upper=np.pi):
    """A planar arm in the x-y plane: joints about z, links of ``lengths`` along x."""
    xs = [0.0, *lengths[:-1]]
    joints = [JointSpec(f"j{k}", (x, 0.0, 0.0), (0.0, 0.0, 1.0), lower, upper)
              for k, x in enumerate(xs)]
    return kinematic_chain(serial_model(joints, tip_xyz=(lengths[-1], 0.0, 0.0)), "flange")


# ----------------------------------------------------------------------------- algebra
def test_quaternion_algebra_matches_rotations(rng):
    for _ in range(5):
        a, b = rng.normal(size=3), rng.normal(size=3)
        qa, qb = axis_quaternion(a, rng.uniform(-3, 3)), axis_quaternion(b, rng.uniform(-3, 3))
        Ra, Rb = rotation_matrix(qa), rotation_matrix(qb)
        assert np.allclose(rotation_matrix(hamilton(qa, qb)), Ra @ Rb, atol=1e-12)
        assert np.allclose(Ra @ Ra.T, np.eye(3), atol=1e-12)
        q = quaternion_from_matrix(Ra)
        assert np.allclose(rotation_matrix(q), Ra, atol=1e-12)
        v = rng.normal(size=3)
        T = rotation_forms(v)
        assert np.allclose(np.einsum("ajk,j,k->a", T, qa, qa), Ra @ v, atol=1e-12)
        R_pin = pin.Quaternion(qa[0], *qa[1:]).toRotationMatrix()  # (w, x, y, z) ctor
        assert np.allclose(R_pin, Ra, atol=1e-12)


def test_half_angle_bounds_cut_the_circle_at_the_limits():
    j = planar([1.0], -1.0, 2.0).joints[0]
    lo, hi, n, b = half_angle_bounds(j)
    for th in np.linspace(-np.pi, np.pi, 721):
        cs = np.array([np.cos(th / 2), np.sin(th / 2)])
        inside = -1.0 <= th <= 2.0
        ok = bool(np.all(cs >= lo - 1e-12) and np.all(cs <= hi + 1e-12) and n @ cs >= b - 1e-12)
        assert ok == inside or abs(th + 1.0) < 1e-2 or abs(th - 2.0) < 1e-2
    full = planar([1.0]).joints[0]
    lo, hi, n, b = half_angle_bounds(full)
    assert lo[0] == pytest.approx(0.0, abs=1e-12) and b == pytest.approx(0.0, abs=1e-12)


def test_rank_one_point_of_true_angles_satisfies_every_constraint(ur5, rng):
    """Eq. 5.23-5.26 (and the axis equalities) hold exactly at the lifted true posture."""
    form = IKFormulation(ur5, axis_cuts=True)
    th = ur5.random_angles(rng)
    form.set_target(ur5.point_position(th))
    q = np.array([1.0, 0.0, 0.0, 0.0])
    for i, j in enumerate(ur5.joints):
        half = np.array([np.cos(th[i] / 2), np.sin(th[i] / 2)])
        x = half if i == 0 else np.concatenate([q, half])
        c = form.sdp.components[i]
        c.matrix.save_value(np.outer(np.append(x, 1.0), np.append(x, 1.0)))
        q = hamilton(hamilton(q, quaternion_from_matrix(j.rotation)),
                     axis_quaternion(j.axis, th[i]))
    residual, _ = form.sdp.rank_one_check()
    assert residual < 1e-10
    assert np.allclose(form.angles(), [j.wrap(t) for j, t in zip(ur5.joints, th, strict=True)])


def test_block_sdp_step0_matches_cvxpy(ur5, rng):
    import cvxpy as cp

    form = IKFormulation(ur5, axis_cuts=True)
    form.set_target(ur5.point_position(ur5.random_angles(rng)))
    form.sdp.canonicalize()
    assert form.sdp.solve_relaxation() == cp.OPTIMAL
    ours = sum(np.trace(c.split()[0]) for c in form.sdp.components)
    prob, _ = form.sdp.to_cvxpy()
    prob.solve(solver="CLARABEL")
    assert ours == pytest.approx(prob.value, rel=1e-6)
    assert [c.block_size for c in form.sdp.components] == [3, 7, 7, 7, 7, 7]


# ----------------------------------------------------------------------------- outcomes
@pytest.mark.parametrize("lengths", [(1.0, 0.7), (0.6, 0.5, 0.4)])
@pytest.mark.parametrize("axis_cuts", [False, True])
def test_planar_arm_against_closed_form_reachability(lengths, axis_cuts, rng):
    """Inside the annulus |L1 - L2 - ...| < r < sum L: reachable; beyond the outer radius:
    certified unreachable (the relaxation is infeasible), with or without the axis cuts.

    Algorithm 4 is a randomized local method: one seed may stall ("unknown") where another
    converges, and which one does depends on the last bits of floating point (seed 1 stalls at
    r = 0.8167, phi = 3.1408 on one machine and not on another). So a reachable target is
    asserted for what holds for every seed (never certified unreachable) and for the Las Vegas
    property: some seed among the first five converges (measured: 11 of 12 seeds there, 60 of
    60 at other angles)."""
    chain = planar(list(lengths))
    solver = IKSolver(chain, IKSettings(axis_cuts=axis_cuts, stall_iterations=20))
    outer = sum(lengths)
    inner = max(0.0, 2 * max(lengths) - outer)
    for r in np.linspace(inner + 0.1, outer - 0.05, 4):
        phi = rng.uniform(-np.pi, np.pi)
        target = [r * np.cos(phi), r * np.sin(phi), 0.0]
        outcomes = []
        for seed in range(5):
            res = solver.solve(target, seed=seed)
            outcomes.append(res.status)
            assert res.status != UNREACHABLE, (r, phi, seed)
            if res.status == REACHABLE:
                break
        assert res.status == REACHABLE, (r, phi, outcomes, res.bmi.message)
        assert res.fk_error_m <= 1e-3
        assert np.all(res.angles >= chain.lower - 1e-9)
        assert np.all(res.angles <= chain.upper + 1e-9)
    for r in (outer + 0.01, outer + 0.2, 3 * outer):
        phi = rng.uniform(-np.pi, np.pi)
        res = solver.solve([r * np.cos(phi), r * np.sin(phi), 0.0])
        assert res.status == UNREACHABLE and res.sdp_calls == 1
    off_plane = solver.solve([0.5 * outer, 0.0, 0.3]).status
    # the thesis formulation's relaxation lets a link's lifted Q tilt out of the plane; the
    # axis equalities pin every joint axis to z and certify it
    assert off_plane == UNREACHABLE or not axis_cuts


def test_ur5_targets_from_fk_are_reachable(ur5):
    solver = IKSolver(ur5, IKSettings(axis_cuts=True, stall_iterations=20))
    rng = np.random.default_rng(7)
    for k in range(6):
        target = ur5.point_position(ur5.random_angles(rng))
        for seed in range(k, k + 5):  # Las Vegas: some seed converges, none certifies
            res = solver.solve(target, seed=seed)
            assert res.status != UNREACHABLE
            if res.status == REACHABLE:
                break
        assert res.status == REACHABLE, res.bmi.message
        assert res.fk_error_m <= 1e-3
        assert res.sdp_calls == res.bmi.num_sdp >= 1


@pytest.mark.parametrize("axis_cuts", [False, True])
def test_ur5_far_target_certified_unreachable(ur5, axis_cuts):
    solver = IKSolver(ur5, IKSettings(axis_cuts=axis_cuts))
    res = solver.solve([2.0, 0.0, 0.089])
    assert res.status == UNREACHABLE and res.sdp_calls == 1
    assert not solver.relaxation_feasible([0.0, -2.0, 0.5])
    assert np.all(np.isnan(res.angles))


def test_block_sdp_runs_algorithm4_like_a_bmi_problem(ur5):
    """The same solve_bmi call on the BlockSDP; histories per SDP, rank-one residual small."""
    form = IKFormulation(ur5)
    form.set_target(ur5.point_position(np.array([0.3, -1.0, 1.2, -0.5, 0.8, 0.1])))
    res = solve_bmi(form.sdp, seed=1)
    assert res.converged and res.num_sdp == len(res.gap_history) == len(res.sdp_times_s)
    assert res.residual < 1e-3 and res.psd_sizes == [3, 7, 7, 7, 7, 7]
    with pytest.raises(ValueError, match="Clarabel only"):
        solve_bmi(form.sdp, solver="SCS")


# ----------------------------------------------------------------------------- models
def test_irb140_chain_from_joint_offsets():
    spec = [JointSpec("joint1", (0, -0.1095, 0), (0, -1, 0), -np.pi, np.pi),
            JointSpec("joint2", (0.07, -0.2425, 0), (0, 0, 1), -1.571, 1.920),
            JointSpec("joint3", (0, -0.360, 0), (0, 0, 1), -4.014, 0.873),
            JointSpec("joint4", (0.2185, 0, 0), (1, 0, 0), -3.491, 3.491),
            JointSpec("joint5", (0.1615, 0, 0), (0, 0, -1), -2.094, 2.094),
            JointSpec("joint6", (0.065, 0, 0), (1, 0, 0), -6.981, 6.981)]
    chain = kinematic_chain(serial_model(spec, base_rpy=(-np.pi / 2, 0, 0)), "flange")
    assert chain.base_position() == pytest.approx([0, 0, 0.1095])
    assert chain.point_position(np.zeros(6)) == pytest.approx([0.515, 0, 0.712], abs=1e-12)
    assert chain.joints[5].full_turn and not chain.joints[1].full_turn


def test_place_base_moves_the_chain(ur5):
    moved = kinematic_chain(place_base(ur5.model, (0.1, -0.2, 0.3), (0.0, 0.0, np.pi / 2)),
                            "tool0")
    th = np.array([0.1, -0.5, 0.7, 0.2, -0.3, 0.4])
    Rz = pin.rpy.rpyToMatrix(0.0, 0.0, np.pi / 2)
    assert moved.point_position(th) == pytest.approx(Rz @ ur5.point_position(th)
                                                     + [0.1, -0.2, 0.3], abs=1e-12)


def test_unknown_frame_and_prismatic_joint_are_named(ur5):
    with pytest.raises(KinematicsError, match="unknown frame 'palm'") as exc:
        kinematic_chain(ur5.model, "palm")
    assert exc.value.key == "palm"
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "turn")
    j = model.addJoint(j, pin.JointModelPX(), pin.SE3.Identity(), "slide")
    model.addFrame(pin.Frame("tip", j, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    with pytest.raises(KinematicsError, match="'slide' is prismatic") as exc:
        kinematic_chain(model, "tip")
    assert exc.value.key == "slide"
    with pytest.raises(KinematicsError, match="fixed to the base"):
        kinematic_chain(ur5.model, "base_link")
