"""Joint torques a walls motion asks of the robot, against its effort limits.

Beyond the thesis (whose walls NLP, like this workspace's, has centroidal dynamics and
kinematics but no joint torques). At knot ``i`` of a trajectory the whole-body inverse
dynamics is ``tau = RNEA(q_i, v_i, a_i) - sum_k J_k(q_i)^T f_k`` with the backward-Euler
acceleration ``a_i = (v_i - v_{i-1}) / dt_i`` (Eq. 5.52) and ``J_k`` the Jacobian of contact
point ``k``. Two numbers per knot, as fractions of the URDF's effort limits:

- ``plan_ratio``: with the planned forces (the pipeline's per-knot force distribution);
- ``best_ratio``: the smallest over every force distribution in the linearized friction
  cones (the hands' forces bounded as in the plan) for which the free-flyer rows of the
  dynamics hold (an LP, Clarabel): above 1, no force distribution within the limits produces
  the knot's motion, so no controller can track it on that robot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import cvxpy as cp
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cwslib.contacts import Contact
from cwslib.geometry import GRAVITY
from cwslib.solvers import solve_sdp
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import ContactSpec, WallsScene
from cwslib.walls.trajectory import Trajectory

__all__ = ["KnotTorques", "contact_point_rows", "knot_contact_points", "knot_torques",
           "static_torque_function"]


@dataclass(frozen=True)
class KnotTorques:
    """Torque demand of one knot (:func:`knot_torques`).

    Attributes
    ----------
    knot : int
    plan_ratio : float
        ``max_j |tau_j| / limit_j`` with the planned forces.
    plan_joint : str
        The joint where it is reached.
    best_ratio : float
        The smallest such ratio over the admissible force distributions (``nan`` if the LP
        fails).
    best_joint : str
    base_residual : float
        ``max |tau_base|`` of the planned forces (N or N m): how far they are from the
        free-flyer rows of the inverse dynamics.
    """

    knot: int
    plan_ratio: float
    plan_joint: str
    best_ratio: float
    best_joint: str
    base_residual: float


def knot_contact_points(scene: WallsScene, knot: int,
                        forces: NDArray | None = None) -> list[tuple[ContactSpec, int, NDArray]]:
    """``(contact, point index, force)`` of every active contact point of ``knot`` in the
    certificate's order (unbounded contacts first, then bounded: the rows of the forces
    table); ``forces`` (k, 3) or zeros."""
    out, k = [], 0
    for bounded in (False, True):
        for c in scene.active(knot):
            if c.is_bounded != bounded:
                continue
            for j in range(len(c.points)):
                f = np.zeros(3) if forces is None else np.asarray(forces[k], float)
                out.append((c, j, f))
                k += 1
    return out


def contact_point_rows(model: pin.Model, data: pin.Data, scene: WallsScene, v: NDArray,
                       points: Sequence[tuple[ContactSpec, int, NDArray]],
                       friction_scale: float = 1.0,
                       contact_damping: float = 0.0) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Point Jacobians ``J`` (3k x nv, world-aligned), ``Jdot v + contact_damping J v``, the
    cone edges ``G`` (3k x edges, block diagonal, friction ``friction_scale mu``) and the
    given forces (3k,), after ``forwardKinematics(q, v, 0)``, ``updateFramePlacements`` and
    ``computeJointJacobians``."""
    Js, drift, f0, blocks = [], [], [], []
    for c, j, f in points:
        fid = model.getFrameId(c.frame)
        M = data.oMf[fid]
        r = M.rotation @ np.asarray(c.points[j], float)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        Jp = J[:3] - pin.skew(r) @ J[3:]
        acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        w = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).angular
        drift.append(acc.linear + np.cross(acc.angular, r) + np.cross(w, np.cross(w, r))
                     + contact_damping * (Jp @ v))
        Js.append(Jp)
        f0.append(np.asarray(f, float))
        plane = scene.plane(c)
        cone = Contact(M.translation + r, plane.normal, friction_scale * c.mu, c.num_edges,
                       None, plane.tangent)
        blocks.append(cone.edges.T)
    G = np.zeros((3 * len(blocks), sum(b.shape[1] for b in blocks)))
    col = 0
    for k, B in enumerate(blocks):
        G[3 * k:3 * k + 3, col:col + B.shape[1]] = B
        col += B.shape[1]
    if not Js:
        return np.zeros((0, model.nv)), np.zeros(0), G, np.zeros(0)
    return np.vstack(Js), np.concatenate(drift), G, np.concatenate(f0)


def knot_torques(robot: WholeBody, scene: WallsScene, traj: Trajectory,
                 knot_forces: Sequence[NDArray]) -> list[KnotTorques]:
    """The torque demand of every knot of ``traj`` (module docstring).

    Parameters
    ----------
    robot, scene, traj
    knot_forces : sequence of ndarray, shape (k_i, 3)
        Per knot, the planned force (N, world) of every active contact point
        (:func:`knot_contact_points` order).
    """
    model = robot.model
    data = model.createData()
    limit = np.asarray(model.effortLimit, float)[6:]
    names = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv == 1]
    out = []
    for i in range(traj.num_knots):
        q, v = traj.q[i], traj.v[i]
        a = (traj.v[i] - traj.v[i - 1]) / traj.dt[i] if i else np.zeros(model.nv)
        pin.computeJointJacobians(model, data, q)
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        pts = knot_contact_points(scene, i, knot_forces[i])
        J, _, G, f0 = contact_point_rows(model, data, scene, v, pts)
        tau_id = np.asarray(pin.rnea(model, data, q, v, a))
        tau = tau_id - J.T @ f0
        r = np.abs(tau[6:]) / limit
        lam, s = cp.Variable(G.shape[1], nonneg=True), cp.Variable()
        JG = J.T @ G
        cons = [JG[:6] @ lam == tau_id[:6],
                cp.abs(tau_id[6:] - JG[6:] @ lam) <= s * limit]
        col = 0
        for c, _, _ in pts:
            n = c.num_edges
            if c.is_bounded:
                cons.append(cp.sum(lam[col:col + n]) <= c.max_force)
            col += n
        status, _ = solve_sdp(cp.Problem(cp.Minimize(s), cons))
        if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            rb = np.abs(tau_id[6:] - JG[6:] @ lam.value) / limit
            best, best_joint = float(s.value), names[int(np.argmax(rb))]
        else:
            best, best_joint = float("nan"), ""
        out.append(KnotTorques(i, float(r.max()), names[int(np.argmax(r))], best, best_joint,
                               float(np.abs(tau[:6]).max())))
    return out


def static_torque_function(robot: WholeBody, contacts: Sequence[tuple[ContactSpec, NDArray]],
                           mg: float) -> ca.Function:
    """``(q, lambda_1, ..., lambda_K) -> tau / (m g)``: the quasi-static joint torques
    ``dU/dq - sum_k J_k(q)^T f_k`` of the actuated joints (``U = m g z_com``, pinocchio's
    ``rnea(q, 0, 0)`` minus the contact forces' ``J^T f``), ``f_k = SE lambda_k`` per contact
    point in contact order (``contacts``: each with its map ``SE`` (3 x edges) from cone
    weights to force over ``m g``), as one casadi Function of the robot's casadi kinematics."""
    kin = robot.kinematics
    q = kin.q
    tau = ca.jacobian(kin.com()(q)[2], q)[:, 7:].T * (robot.mass * -float(GRAVITY[2]) / mg)
    syms = []
    for c, SE in contacts:
        R, p = kin.frame_placement_expr(c.frame)
        P = ca.repmat(p, 1, len(c.points)) + ca.mtimes(R, ca.DM(c.points.T))
        for k in range(len(c.points)):
            lam = ca.SX.sym(f"lam_{c.name}_{k}", c.num_edges)
            tau = tau - ca.mtimes(ca.jacobian(P[:, k], q)[:, 7:].T,
                                  ca.mtimes(ca.DM(np.asarray(SE, float)), lam))
            syms.append(lam)
    return ca.Function(f"torques_{'_'.join(c.name for c, _ in contacts)}", [q, *syms], [tau])
