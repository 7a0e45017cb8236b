"""A pybullet hold test of a fingertip grasp: how large a slowly growing disturbance wrench the
hand holds before the object slips (beyond the thesis, Sec. 5.3.5).

The epsilon metric (Eq. 5.37-5.39) is the radius of the largest ``Q_w`` ball of wrenches the
contacts can resist with unit total force: a worst-direction promise. Here physics judges it.

* :func:`planned_forces`: the fingertip forces of the grasp, the least-norm forces inside the
  friction cones (Coulomb, shrunk by ``plan_mu_fraction``) with every normal component at least
  ``grip_force_n`` that balance the object's weight (force and torque about the centre); a
  small SOCP.
* :func:`hold_test`: the Allegro hand alone in pybullet, its base fixed at the palm's placement
  (the arm stiff: the arm's joints do not move in the test), the cylinder a free body of
  ``mass_kg`` under gravity (the world's gravity expressed in the object frame), friction
  ``mu`` at the fingertips. The fingers are torque controlled,
  ``tau = J_i^T f_i + g(q) + K_p (q* - q) - K_d qd`` (``J_i`` the fingertip sphere centre's
  Jacobian, ``f_i`` its planned force on the object, ``g`` pybullet's gravity torques, ``q*``
  the grasp's joint angles). After ``settle_s`` the object's pose is the reference; then, per
  direction, a disturbance ``s(t) d`` (``d`` a wrench of unit ``Q_w`` norm, ``sqrt(d^T Q_w d) =
  1``, applied at the object's centre) grows at ``ramp_rate`` per second until the object has
  moved more than ``slip_m`` or turned more than ``slip_deg`` from the reference; the held
  magnitude is the last ``s`` before that (0 when the object slips while settling, ``s_max``
  when it never slips: censored).
* :func:`wrench_directions`: the 12 directions ``+-e_k / sqrt(Q_kk)`` (k = fx ... tz).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cvxpy as cp
import numpy as np
import pinocchio as pin
import pybullet as pb
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp_arm.model import ArmHand
from cwslib.settings import nonnegative, positive, require
from cwslib.sim.client import GRAVITY_ACCELERATION, PybulletSession, native_output, set_surface
from cwslib.sim.robot import SimRobot, package_search_path

__all__ = ["DIRECTION_NAMES", "HoldResult", "HoldSettings", "hold_test", "planned_forces",
           "wrench_directions", "world_gravity"]

DIRECTION_NAMES = tuple(f"{s}{a}" for a in ("fx", "fy", "fz", "tx", "ty", "tz")
                        for s in ("+", "-"))


@dataclass(frozen=True)
class HoldSettings:
    """Settings of :func:`hold_test` and :func:`planned_forces` (module docstring), with their
    range checks.

    Attributes
    ----------
    mass_kg : float
        Object mass.
    grip_force_n : float
        Smallest planned normal force per fingertip (N).
    plan_mu_fraction : float
        The planned forces stay inside cones of ``plan_mu_fraction * mu``.
    kp, kd : float
        Finger joint PD gains (N m/rad, N m s/rad).
    time_step : float
        pybullet step (s).
    settle_s : float
        Time with the planned forces and no disturbance before the reference pose.
    settle_drop_m : float
        The object is dropped when it moves more than this while settling.
    ramp_rate : float
        Growth of the disturbance's ``Q_w`` norm per second.
    s_max : float
        Largest disturbance tried (the run stops there: censored).
    slip_m, slip_deg : float
        The object has slipped when it moved or turned more than these.
    """

    mass_kg: float = 0.2
    grip_force_n: float = 4.0
    plan_mu_fraction: float = 0.5
    kp: float = 10.0
    kd: float = 0.01
    time_step: float = 5e-4
    settle_s: float = 1.0
    settle_drop_m: float = 0.02
    ramp_rate: float = 20.0
    s_max: float = 40.0
    slip_m: float = 5e-3
    slip_deg: float = 5.0

    def __post_init__(self) -> None:
        require(positive(self, "mass_kg", "grip_force_n", "time_step", "ramp_rate", "s_max",
                         "slip_m", "slip_deg", "settle_drop_m"),
                nonnegative(self, "kp", "kd", "settle_s"),
                [("plan_mu_fraction", 0 < self.plan_mu_fraction <= 1,
                  f"must be in (0, 1], got {self.plan_mu_fraction}")])


@dataclass
class HoldResult:
    """Per direction the held disturbance (``Q_w`` norm) and whether it was censored."""

    directions: NDArray[np.float64]
    held: NDArray[np.float64]
    censored: NDArray[np.bool_]
    settled: bool = True
    forces: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def worst(self) -> float:
        """The smallest held disturbance over the directions."""
        return float(np.min(self.held))


def wrench_directions(Q_w: ArrayLike) -> NDArray[np.float64]:
    """The 12 disturbance directions ``+-e_k / sqrt(Q_kk)``, shape (12, 6), in the order of
    :data:`DIRECTION_NAMES` (unit ``Q_w`` norm for a diagonal ``Q_w``)."""
    Q = np.asarray(Q_w, dtype=float)
    out = []
    for k in range(6):
        e = np.zeros(6)
        e[k] = 1.0 / np.sqrt(Q[k, k])
        out += [e, -e]
    return np.array(out)


def planned_forces(contacts: Sequence[Contact], centre: ArrayLike, gravity: ArrayLike,
                   settings: HoldSettings) -> NDArray[np.float64]:
    """The least-norm fingertip forces on the object (rows, object frame) balancing its weight
    with Coulomb friction ``plan_mu_fraction * mu`` and normal components >= ``grip_force_n``.

    Raises
    ------
    ValueError
        If no such forces exist (the contacts cannot squeeze the object).
    """
    n = len(contacts)
    F = cp.Variable((n, 3))
    c0 = np.asarray(centre, dtype=float)
    weight = settings.mass_kg * np.asarray(gravity, dtype=float)
    cons, torque = [cp.sum(F, axis=0) + weight == 0], 0
    for i, c in enumerate(contacts):
        nrm = np.asarray(c.normal, dtype=float) / np.linalg.norm(c.normal)
        fn = F[i] @ nrm
        cons += [fn >= settings.grip_force_n,
                 cp.norm(F[i] - fn * nrm, 2) <= settings.plan_mu_fraction * c.mu * fn]
        torque = torque + cp.hstack(_cross_rows(np.asarray(c.position) - c0) @ F[i])
    cons.append(torque == 0)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(F)), cons)
    prob.solve(solver="CLARABEL")
    if F.value is None or prob.status not in ("optimal", "optimal_inaccurate"):
        raise ValueError(f"no squeezing forces balance the weight ({prob.status})")
    return np.asarray(F.value, dtype=float)


def _cross_rows(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """The matrix of ``f -> r x f``."""
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


@dataclass
class _Scene:
    sim: PybulletSession
    hand: SimRobot
    obj: int
    dofs: list[int]
    q_star: NDArray[np.float64]
    tip_links: list[int]
    forces: NDArray[np.float64]


def _xyzw(R: NDArray[np.float64]) -> list[float]:
    q = pin.Quaternion(R)
    return [q.x, q.y, q.z, q.w]


def _scene(robot: ArmHand, q: NDArray[np.float64], hand_urdf: str | Path, geometry: Cylinder,
           forces: NDArray[np.float64], gravity: NDArray[np.float64], mu: float,
           settings: HoldSettings) -> _Scene:
    sim = PybulletSession(settings.time_step, gravity)
    c = sim.client
    search = package_search_path(Path(hand_urdf))
    if search is not None:
        pb.setAdditionalSearchPath(str(search), physicsClientId=c)
    with native_output(f"loading {Path(hand_urdf).name}"):  # pybullet's inertias from the
        # collision shapes: several of the URDF's are not positive (pybullet zeroes them)
        body = pb.loadURDF(str(hand_urdf), useFixedBase=True, physicsClientId=c)
    hand = SimRobot(sim, body, floating_base=False,
                    joint_names=[n for n in robot.hand_joints])
    palm = robot.frame_placement(q, robot.palm)
    hand.set_base_pose(palm.translation, _xyzw(palm.rotation))
    q_hand = np.array([q[robot.idx_q(n)] for n in hand.joint_names])
    hand.reset(q_hand, hold=False)
    nj = pb.getNumJoints(hand.body_id, physicsClientId=c)
    dofs = [j for j in range(nj)
            if pb.getJointInfo(hand.body_id, j, physicsClientId=c)[2] != pb.JOINT_FIXED]
    for j in dofs:  # the URDF's joint damping (3 N m s/rad on links of ~1e-6 kg m^2) is
        # integrated explicitly by pybullet and oscillates: the PD's damping replaces it
        pb.changeDynamics(hand.body_id, j, jointDamping=0.0, linearDamping=0.0,
                          angularDamping=0.0, physicsClientId=c)
    pb.setJointMotorControlArray(hand.body_id, dofs, pb.VELOCITY_CONTROL,
                                 forces=[0.0] * len(dofs), physicsClientId=c)
    q_star = np.array([pb.getJointState(hand.body_id, j, physicsClientId=c)[0] for j in dofs])
    shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=geometry.radius,
                                    height=geometry.height, physicsClientId=c)
    obj = pb.createMultiBody(settings.mass_kg, shape, -1, list(map(float, geometry.centre)),
                             _xyzw(geometry.rotation), physicsClientId=c)
    set_surface(sim, obj, -1, mu)  # pybullet multiplies the two frictions: the tips are 1
    tips = [hand.link_index[t] for t in robot.tips]
    return _Scene(sim, hand, obj, dofs, q_star, tips, np.asarray(forces, dtype=float))


def _control(s: _Scene, kp: float, kd: float) -> None:
    """One step of ``tau = sum_i J_i^T f_i + g(q) + K_p (q* - q) - K_d qd``."""
    c, body = s.sim.client, s.hand.body_id
    states = pb.getJointStates(body, s.dofs, physicsClientId=c)
    q = np.array([st[0] for st in states])
    qd = np.array([st[1] for st in states])
    zero = [0.0] * len(q)
    tau = np.asarray(pb.calculateInverseDynamics(body, q.tolist(), zero, zero,
                                                 physicsClientId=c))
    tau += kp * (s.q_star - q) - kd * qd
    for link, f in zip(s.tip_links, s.forces, strict=True):
        if not np.any(f):
            continue
        Jt, _ = pb.calculateJacobian(body, link, [0.0, 0.0, 0.0], q.tolist(), zero, zero,
                                     physicsClientId=c)
        tau += np.asarray(Jt).T @ f
    pb.setJointMotorControlArray(body, s.dofs, pb.TORQUE_CONTROL, forces=tau.tolist(),
                                 physicsClientId=c)


def _pose(s: _Scene) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    p, q = pb.getBasePositionAndOrientation(s.obj, physicsClientId=s.sim.client)
    return np.asarray(p), np.asarray(q)


def _moved(s: _Scene, ref: tuple[NDArray, NDArray], metres: float, degrees: float) -> bool:
    p, q = _pose(s)
    dq = pb.getDifferenceQuaternion(ref[1].tolist(), q.tolist())
    ang = 2.0 * np.degrees(np.arccos(np.clip(abs(dq[3]), 0.0, 1.0)))
    return bool(np.linalg.norm(p - ref[0]) > metres or ang > degrees)


def _ramp(s: _Scene, d: NDArray[np.float64], ref: tuple[NDArray, NDArray],
          settings: HoldSettings) -> tuple[float, bool]:
    """Grow ``s(t) d`` until the object slips; (held magnitude, censored)."""
    c, dt = s.sim.client, settings.time_step
    steps = int(np.ceil(settings.s_max / (settings.ramp_rate * dt)))
    held = 0.0
    for k in range(1, steps + 1):
        mag = min(settings.s_max, settings.ramp_rate * dt * k)
        pos = _pose(s)[0].tolist()
        pb.applyExternalForce(s.obj, -1, (mag * d[:3]).tolist(), pos, pb.WORLD_FRAME,
                              physicsClientId=c)
        pb.applyExternalTorque(s.obj, -1, (mag * d[3:]).tolist(), pb.WORLD_FRAME,
                               physicsClientId=c)
        _control(s, settings.kp, settings.kd)
        pb.stepSimulation(physicsClientId=c)
        if _moved(s, ref, settings.slip_m, settings.slip_deg):
            return held, False
        held = mag
    return held, True


def hold_test(robot: ArmHand, q: ArrayLike, hand_urdf: str | Path, geometry: Cylinder,
              forces: ArrayLike, gravity: ArrayLike, mu: float, directions: ArrayLike,
              settings: HoldSettings | None = None) -> HoldResult:
    """The held disturbance per direction (module docstring).

    Parameters
    ----------
    robot : ArmHand
        Placed in the object frame (the pybullet world).
    q : array_like
        The grasp posture (pinocchio configuration).
    hand_urdf : str or Path
    geometry : Cylinder
    forces : array_like, shape (len(robot.tips), 3)
        Planned fingertip forces on the object (a zero row: that finger pushes nothing).
    gravity : array_like, shape (3,)
        Gravity in the object frame (m/s^2).
    mu : float
        Friction coefficient at the fingertips.
    directions : array_like, shape (m, 6)
        Disturbance wrench directions ``(fx, fy, fz, tx, ty, tz)``.
    """
    st = settings or HoldSettings()
    q = np.asarray(q, dtype=float)
    D = np.atleast_2d(np.asarray(directions, dtype=float))
    s = _scene(robot, q, hand_urdf, geometry, np.asarray(forces, dtype=float),
               np.asarray(gravity, dtype=float), mu, st)
    c = s.sim.client
    try:
        start = _pose(s)
        settled = True
        for _ in range(int(round(st.settle_s / st.time_step))):
            _control(s, st.kp, st.kd)
            pb.stepSimulation(physicsClientId=c)
            if _moved(s, start, st.settle_drop_m, 4.0 * st.slip_deg):
                settled = False
                break
        if not settled:
            return HoldResult(D, np.zeros(len(D)), np.zeros(len(D), dtype=bool), False,
                              s.forces)
        ref = _pose(s)
        snapshot = pb.saveState(physicsClientId=c)
        held, cens = [], []
        for d in D:
            pb.restoreState(stateId=snapshot, physicsClientId=c)
            h, k = _ramp(s, d, ref, st)
            held.append(h)
            cens.append(k)
        return HoldResult(D, np.array(held), np.array(cens), True, s.forces)
    finally:
        s.sim.close()


def world_gravity(robot: ArmHand) -> NDArray[np.float64]:
    """Gravity ``(0, 0, -g)`` of the arm's world expressed in the object frame."""
    return robot.base.rotation @ np.array([0.0, 0.0, -GRAVITY_ACCELERATION])

