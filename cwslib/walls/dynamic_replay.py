"""Dynamic replay of a walls trajectory in pybullet: torque control tracking the plan.

Beyond the thesis (a kinematic plan is only as good as a controller can follow it). The robot
starts at the first knot in pybullet (walls as boxes with the hands' friction, the floor with
the feet's), and every simulation step applies to every joint

``tau = [M(q) a + h(q, v) - sum_k J_k(q)^T f_k]_joints`` (pinocchio ``crba``,
``nonLinearEffects``, i.e. RNEA, and contact-point Jacobians at the measured state), where
``(a, f)`` are the accelerations and contact forces closest to ``a_des = a_ref + Kp (q_ref (-)
q) + Kd (v_ref - v)`` and to the planned contact forces (the per-knot force distribution of
the pipeline's force LP, the feed-forward) such that the unactuated free-flyer rows of the
dynamics hold, the contact points do not accelerate and the forces stay in the linearized
friction cones (heavily weighted least squares) and the joint torques within the URDF's
effort limits (hard rows): a QP per step (Clarabel), a contact-consistent whole-body inverse
dynamics with joint-space PD (free-flyer rows of ``a_des`` included). The reference is the
motion as Eq. (5.51) defines it between knots: on
``(t[i], t[i+1]]``, ``q_ref = q[i] (+) s v[i+1] dt[i+1]``, ``v_ref = v[i+1]``, ``a_ref = (v[i+1]
- v[i]) / dt[i+1]`` and the forces of knot ``i+1`` (backward Euler, Eq. 5.52), of the
contacts in contact at both ends of the interval. After the last knot the final posture is
held for :attr:`DynamicReplaySettings.hold`.

The replay reports whether the robot falls (CoM off the plan by more than
:attr:`DynamicReplaySettings.fall_com_error`, or the trunk tilted past
:attr:`DynamicReplaySettings.fall_tilt_deg`), the largest CoM error, and the slip of every
contact point during its stances.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import clarabel
import numpy as np
import pinocchio as pin
import pybullet as pb
from numpy.typing import NDArray
from scipy import sparse
from scipy.optimize import lsq_linear

from cwslib.robots import robot_urdf_path
from cwslib.settings import nonnegative, positive, require
from cwslib.sim import PybulletSession, SimRobot, set_surface
from cwslib.walls.replay import floor_boxes
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import ContactSpec, WallsScene
from cwslib.walls.torques import contact_point_rows, knot_contact_points
from cwslib.walls.trajectory import Trajectory

__all__ = ["DynamicReplay", "DynamicReplaySettings", "dynamic_replay", "reference_state"]


@dataclass(frozen=True, kw_only=True)
class DynamicReplaySettings:
    """The controller and the simulation (config ``dynamic_replay``).

    Attributes
    ----------
    enabled : bool
    time_step : float
        pybullet step (s).
    kp, kd : float
        Joint-space PD gains on the acceleration (1/s^2, 1/s), also on the free flyer.
    hold : float
        Time the final posture is held after the last knot (s).
    fall_com_error : float
        A fall: the CoM this far from the plan (m).
    fall_tilt_deg : float
        A fall: the base's z axis this far from the vertical (deg).
    record_every : int
        Steps between recorded samples.
    effort_limits : bool
        Keep the torques within the URDF's effort limits (rows of the QP; clipped too).
    base_feedback : bool
        Include the free flyer's error in ``a_des`` (else its rows are the reference's).
    force_weight : float
        Weight of the planned forces against ``a_des`` in the contact-consistent inverse
        dynamics ((m/s^2)^2 per N^2).
    contact_damping : float
        Contact points' velocity feedback (1/s).
    friction_scale : float
        The inverse dynamics keeps the forces in the cones of this fraction of the planned
        friction coefficients.
    """

    enabled: bool = True
    time_step: float = 5e-4
    kp: float = 1600.0
    kd: float = 80.0
    hold: float = 0.5
    fall_com_error: float = 0.15
    fall_tilt_deg: float = 45.0
    record_every: int = 20
    effort_limits: bool = True
    base_feedback: bool = True
    force_weight: float = 1e-6
    contact_damping: float = 20.0
    friction_scale: float = 0.8

    def __post_init__(self) -> None:
        require(positive(self, "time_step", "fall_com_error", "fall_tilt_deg", "record_every"),
                nonnegative(self, "kp", "kd", "hold"))


@dataclass
class DynamicReplay:
    """Outcome of :func:`dynamic_replay`.

    Attributes
    ----------
    completed : bool
        No fall until the end of the hold.
    time_to_failure_s : float or None
        Time of the fall.
    max_com_error_m : float
        Largest ``|com - com_ref|`` over the whole replay (after a fall too).
    max_contact_slip_m : float
        Largest displacement of a contact point from where its stance started, during the
        stance (until a fall).
    saturated_frac : float
        Fraction of steps with a torque at its limit.
    slip_by_contact : dict of str to float
        Each contact's largest slip (m).
    t, com, com_ref : ndarray
        Recorded times (s) and CoM of the simulation and of the plan (shape (k, 3)).
    """

    completed: bool
    time_to_failure_s: float | None
    max_com_error_m: float
    max_contact_slip_m: float
    saturated_frac: float
    slip_by_contact: dict[str, float]
    t: NDArray[np.float64] = field(repr=False)
    com: NDArray[np.float64] = field(repr=False)
    com_ref: NDArray[np.float64] = field(repr=False)


def reference_state(model: pin.Model, traj: Trajectory, t: float) -> tuple[
        NDArray, NDArray, NDArray, int]:
    """``(q_ref, v_ref, a_ref, i)`` at time ``t`` (``i``: the knot that ends the interval,
    whose forces apply); the last knot, at rest, after the end."""
    T = traj.t
    if t >= T[-1]:
        n = traj.num_knots - 1
        return traj.q[n], np.zeros(model.nv), np.zeros(model.nv), n
    i = int(np.searchsorted(T, t, side="right"))  # t in [T[i-1], T[i])
    i = min(max(i, 1), traj.num_knots - 1)
    s = (t - T[i - 1]) / traj.dt[i]
    q = pin.integrate(model, traj.q[i - 1], s * traj.v[i] * traj.dt[i])
    return np.asarray(q), traj.v[i].copy(), (traj.v[i] - traj.v[i - 1]) / traj.dt[i], i


def _add_box(sim: PybulletSession, lo: NDArray, hi: NDArray, friction: float) -> int:
    c = sim.client
    half = (0.5 * (hi - lo)).tolist()
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
    body = pb.createMultiBody(0.0, col, -1, (0.5 * (hi + lo)).tolist(), physicsClientId=c)
    set_surface(sim, body, -1, friction)
    return body


def _state(sim_robot: SimRobot, model: pin.Model) -> tuple[NDArray, NDArray]:
    """Measured ``(q, v)`` in pinocchio's convention (free-flyer velocity in the base frame)."""
    q = sim_robot.configuration()
    c = sim_robot.sim.client
    lin, ang = pb.getBaseVelocity(sim_robot.body_id, physicsClientId=c)
    pos, quat = sim_robot.base_pose()
    R = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
    ipos = np.asarray(pb.getBasePositionAndOrientation(sim_robot.body_id,
                                                       physicsClientId=c)[0])
    w = np.asarray(ang)
    v_origin = np.asarray(lin) - np.cross(w, ipos - pos)
    states = pb.getJointStates(sim_robot.body_id, sim_robot.joint_indices, physicsClientId=c)
    v = np.concatenate([R.T @ v_origin, R.T @ w, [s[1] for s in states]])
    return q, v


def _planned_forces(
    scene: WallsScene, knot_forces: Sequence[NDArray], i: int
) -> list[tuple[ContactSpec, int, NDArray]]:
    """``(contact, point index, world force)`` of knot ``i``'s distribution
    (:func:`~cwslib.walls.torques.knot_contact_points`) for the contacts also in contact at
    knot ``i - 1``."""
    return [(c, j, f) for c, j, f in knot_contact_points(scene, i, knot_forces[i])
            if (i == 0 or c.stance_at(i - 1) == c.stance_at(i)) and np.all(np.isfinite(f))]


def _bounded_least_squares(C: NDArray, d: NDArray, A: NDArray, b: NDArray) -> NDArray | None:
    """``min |C x - d|^2`` s.t. ``A x <= b`` (Clarabel, in residual form ``r = C x - d`` so
    that the heavily weighted rows keep the KKT system well conditioned); ``None`` when it
    does not solve."""
    m, n = C.shape
    P = sparse.block_diag([sparse.csc_matrix((n, n)), 2.0 * sparse.eye(m)], format="csc")
    A_all = sparse.vstack([sparse.hstack([sparse.csc_matrix(C), -sparse.eye(m)]),
                           sparse.hstack([sparse.csc_matrix(A), sparse.csc_matrix((len(b), m))])],
                          format="csc")
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    cones = [clarabel.ZeroConeT(m)] + ([clarabel.NonnegativeConeT(len(b))] if len(b) else [])
    sol = clarabel.DefaultSolver(P, np.zeros(n + m), A_all, np.concatenate([d, b]), cones,
                                 settings).solve()
    if str(sol.status) not in ("Solved", "AlmostSolved"):
        return None
    return np.asarray(sol.x)[:n]


def _torques(model: pin.Model, data: pin.Data, scene: WallsScene, q: NDArray, v: NDArray,
             a_des: NDArray, forces: list[tuple[ContactSpec, int, NDArray]],
             st: DynamicReplaySettings, limit: NDArray) -> NDArray:
    """Joint torques of a contact-consistent inverse dynamics (a QP): the accelerations ``a``
    and contact forces ``f = G lambda`` (``lambda >= 0``: in the linearized friction cones, at
    ``friction_scale`` of the planned friction) closest to ``a_des`` and to the plan's forces
    (weight ``force_weight``) such that the free flyer's rows of ``M a + h = S^T tau + J^T f``
    hold and the contact points do not accelerate (``J a + Jdot v = -contact_damping J v``),
    both as heavily weighted least squares, and the joint torques
    ``tau = M a + h - J^T f`` stay within ``limit`` (hard rows; ``inf``: none)."""
    pin.computeJointJacobians(model, data, q)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    Mq = pin.crba(model, data, q)
    Mq = np.triu(Mq) + np.triu(Mq, 1).T
    h = np.asarray(pin.nonLinearEffects(model, data, q, v))
    nv = model.nv
    if forces:
        J, drift, G, f0 = contact_point_rows(model, data, scene, v, forces,
                                             st.friction_scale, st.contact_damping)
        JG = J.T @ G
    else:
        J, drift, G, f0 = (np.zeros((0, nv)), np.zeros(0), np.zeros((0, 0)), np.zeros(0))
        JG = np.zeros((nv, 0))
    nl = G.shape[1]
    rho, wf = 1e3, np.sqrt(st.force_weight)
    C = np.vstack([
        rho * np.hstack([Mq[:6], -JG[:6]]),
        rho * np.hstack([J, np.zeros((J.shape[0], nl))]),
        np.hstack([np.eye(nv), np.zeros((nv, nl))]),
        wf * np.hstack([np.zeros((len(f0), nv)), G]),
        1e-6 * np.hstack([np.zeros((nl, nv)), np.eye(nl)]),
    ])
    d = np.concatenate([-rho * h[:6], -rho * drift, a_des, wf * f0, np.zeros(nl)])
    T = np.hstack([Mq[6:], -JG[6:]])  # joint torques = T x + h[6:]
    lim = np.asarray(limit, float)
    fin = np.isfinite(lim)
    A = np.vstack([np.hstack([np.zeros((nl, nv)), -np.eye(nl)]), T[fin], -T[fin]])
    b = np.concatenate([np.zeros(nl), lim[fin] - h[6:][fin], lim[fin] + h[6:][fin]])
    x = _bounded_least_squares(C, d, A, b)
    if x is None:  # numerical trouble: the same least squares without the torque rows
        lo = np.concatenate([np.full(nv, -np.inf), np.zeros(nl)])
        x = lsq_linear(C, d, bounds=(lo, np.full(nv + nl, np.inf)), method="bvls").x
    a, lam = x[:nv], x[nv:]
    return Mq @ a + h - JG @ lam


def _contact_positions(model: pin.Model, data: pin.Data, scene: WallsScene,
                       q: NDArray) -> dict[tuple[str, int], NDArray]:
    pin.framesForwardKinematics(model, data, q)
    out = {}
    for c in scene.contacts:
        M = data.oMf[model.getFrameId(c.frame)]
        for j, p in enumerate(c.points):
            out[(c.name, j)] = M.act(np.asarray(p, float))
    return out


def _stance_slip(scene: WallsScene, traj: Trajectory, t: float, pos: Mapping,
                 start: dict, per_contact: dict) -> float:
    """Largest distance of a contact point from its stance start, for the contacts whose
    stance spans ``t``; ``start`` holds the stance starts and ``per_contact`` each contact's
    largest slip (both filled here)."""
    worst = 0.0
    T = traj.t
    for c in scene.contacts:
        for s, (a, b) in enumerate(c.stances):
            if not T[a] <= t <= T[b] + (1e9 if b == traj.num_knots - 1 else 0.0):
                continue
            for j in range(len(c.points)):
                key = (c.name, s, j)
                start.setdefault(key, pos[(c.name, j)])
                d = float(np.linalg.norm(pos[(c.name, j)] - start[key]))
                per_contact[c.name] = max(per_contact.get(c.name, 0.0), d)
                worst = max(worst, d)
    return worst


def _world(sim: PybulletSession, scene: WallsScene) -> None:
    """Walls and floor boxes with the contacts' friction."""
    mu = {c.surface: c.mu for c in scene.contacts}
    for name, (lo, hi) in scene.geometry.boxes().items():
        _add_box(sim, lo, hi, mu.get(name, 1.0))
    for lo, hi in floor_boxes(scene.geometry):
        _add_box(sim, lo, hi, mu.get("ground", 1.0))


def dynamic_replay(
    robot: WholeBody,
    scene: WallsScene,
    traj: Trajectory,
    knot_forces: Sequence[NDArray],
    urdf: str,
    settings: DynamicReplaySettings,
) -> DynamicReplay:
    """Track ``traj`` in pybullet with the law of the module docstring.

    Parameters
    ----------
    robot, scene, traj
    knot_forces : sequence of ndarray, shape (k_i, 3)
        Per knot, a contact force (N, world) per active contact point in the order of
        :meth:`~cwslib.walls.WallsScene.contact_set` (the pipeline's ``forces`` table).
    urdf : str
        Registry name or path of the robot (pybullet loads its inertias and meshes).
    settings : DynamicReplaySettings
    """
    st = settings
    model = robot.model
    data = model.createData()
    limit = np.asarray(model.effortLimit, float)[6:]
    if not st.effort_limits:
        limit = np.full_like(limit, np.inf)
    with PybulletSession(time_step=st.time_step) as sim:
        sim_robot = SimRobot.from_urdf(sim, Path(robot_urdf_path(urdf)), model=model)
        _world(sim, scene)
        sim_robot.reset(traj.q[0], hold=False)
        joints = sim_robot.joint_indices
        steps = int(round((traj.t[-1] + st.hold) / st.time_step))
        rec_t, rec_c, rec_r = [], [], []
        start: dict = {}
        per_contact: dict[str, float] = {}
        fall, slip, err, sat = None, 0.0, 0.0, 0
        cos_tilt = np.cos(np.deg2rad(st.fall_tilt_deg))
        for k in range(steps + 1):
            t = k * st.time_step
            q, v = _state(sim_robot, model)
            q_ref, v_ref, a_ref, i = reference_state(model, traj, t)
            fb = st.kp * pin.difference(model, q, q_ref) + st.kd * (v_ref - v)
            if not st.base_feedback:
                fb[:6] = 0.0
            a = a_ref + fb
            tau = _torques(model, data, scene, q, v, a,
                           _planned_forces(scene, knot_forces, i), st, limit)[6:]
            clipped = np.clip(tau, -limit, limit)
            sat += int(np.any(np.abs(clipped) >= (1.0 - 1e-4) * limit))
            com = np.asarray(pin.centerOfMass(model, data, q))
            com_ref = np.asarray(pin.centerOfMass(model, data, q_ref))
            e = float(np.linalg.norm(com - com_ref))
            err = max(err, e)
            tilt = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()[2, 2]
            if fall is None and (e > st.fall_com_error or tilt < cos_tilt):
                fall = t
            if fall is None:
                pos = _contact_positions(model, data, scene, q)
                slip = max(slip, _stance_slip(scene, traj, t, pos, start, per_contact))
            if k % st.record_every == 0:
                rec_t.append(t)
                rec_c.append(com)
                rec_r.append(com_ref)
            pb.setJointMotorControlArray(sim_robot.body_id, joints, pb.TORQUE_CONTROL,
                                         forces=clipped.tolist(), physicsClientId=sim.client)
            pb.stepSimulation(physicsClientId=sim.client)
    return DynamicReplay(completed=fall is None, time_to_failure_s=fall, max_com_error_m=err,
                         max_contact_slip_m=slip, saturated_frac=sat / (steps + 1),
                         slip_by_contact=per_contact,
                         t=np.array(rec_t), com=np.array(rec_c), com_ref=np.array(rec_r))
