"""Static stability of a posture in pybullet: settle from ``q``, then hold with no push.

:func:`settle_and_hold` is the first stage of every push test; :func:`check_static_stability`
runs it alone. The joints are held by stiff position servos (:meth:`SimRobot.hold`), or by
torques (:class:`TorqueHold`: a feed-forward plus a joint PD, pybullet's torque control).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike, NDArray

from cwslib.sim.failure import (
    Anchor,
    FailureDetector,
    FailureMode,
    SimContact,
    make_anchors,
    run_stage,
)
from cwslib.sim.results import StabilityResult
from cwslib.sim.robot import SimRobot
from cwslib.sim.settings import PushSettings

__all__ = [
    "TorqueHold",
    "check_static_stability",
    "normalize_contacts",
    "settle_and_hold",
    "step_held",
]


class TorqueHold:
    """Hold the joints with torques ``tau = tau_ff + Kp (q* - q) - Kd qdot``.

    pybullet's ``TORQUE_CONTROL``, the torques recomputed before every step; ``q*`` are the
    joint values the robot was last reset to (:meth:`engage`). With ``tau_ff`` the static
    torques of planned contact forces (``g(q*) - J(q*)^T f``,
    :func:`cwslib.posture.hold.feedforward_hold`) the contacts carry those forces, squeezing
    ones included, which stiff position servos (a rigid robot) do not choose.

    Parameters
    ----------
    feedforward, kp, kd
        Per entry of :attr:`SimRobot.joint_names` (N m, N m / rad, N m s / rad).
    residual
        Free-flyer rows of the static torques (their norm), for the record: 0 when the
        feed-forward balances gravity exactly.
    max_torque
        Symmetric torque limit of every joint (N m).
    """

    def __init__(self, feedforward: ArrayLike, kp: ArrayLike, kd: ArrayLike, *,
                 residual: float = 0.0, max_torque: float = math.inf) -> None:
        self.feedforward = np.asarray(feedforward, dtype=float).ravel()
        self.kp = np.broadcast_to(np.asarray(kp, dtype=float), self.feedforward.shape).copy()
        self.kd = np.broadcast_to(np.asarray(kd, dtype=float), self.feedforward.shape).copy()
        self.residual = float(residual)
        self.max_torque = float(max_torque)
        self.target = np.zeros_like(self.feedforward)

    def engage(self, robot: SimRobot) -> None:
        """Take the current joint values as ``q*`` and switch the joints to torque control
        (their position motors off; joints absent from ``q`` stay servoed)."""
        if len(robot.joint_indices) != self.feedforward.size:
            raise ValueError(f"TorqueHold has {self.feedforward.size} joints, the robot "
                             f"{len(robot.joint_indices)}")
        c = robot.sim.client
        states = pb.getJointStates(robot.body_id, robot.joint_indices, physicsClientId=c)
        self.target = np.array([s[0] for s in states], dtype=float)
        pb.setJointMotorControlArray(robot.body_id, robot.joint_indices, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * len(robot.joint_indices),
                                     physicsClientId=c)

    def torques(self, q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """``clip(tau_ff + Kp (q* - q) - Kd qdot)``."""
        tau = self.feedforward + self.kp * (self.target - q) - self.kd * qd
        return np.clip(tau, -self.max_torque, self.max_torque)

    def apply(self, robot: SimRobot) -> None:
        """Set this step's joint torques (call before every ``stepSimulation``)."""
        c = robot.sim.client
        states = pb.getJointStates(robot.body_id, robot.joint_indices, physicsClientId=c)
        q = np.fromiter((s[0] for s in states), float, len(states))
        qd = np.fromiter((s[1] for s in states), float, len(states))
        pb.setJointMotorControlArray(robot.body_id, robot.joint_indices, pb.TORQUE_CONTROL,
                                     forces=self.torques(q, qd).tolist(), physicsClientId=c)


def _reset(robot: SimRobot, q: ArrayLike, hold: TorqueHold | None) -> None:
    """:meth:`SimRobot.reset`, then engage ``hold`` (if any)."""
    robot.reset(q)
    if hold is not None:
        hold.engage(robot)


def step_held(robot: SimRobot, n: int, hold: TorqueHold | None) -> None:
    """``n`` steps with no push, the joint torques of ``hold`` set before each."""
    if hold is None:
        robot.sim.step(n)
        return
    for _ in range(int(n)):
        hold.apply(robot)
        pb.stepSimulation(physicsClientId=robot.sim.client)


def normalize_contacts(contacts: Sequence[str | SimContact]) -> list[SimContact]:
    """Link names as :class:`SimContact` (at least one contact)."""
    out = [c if isinstance(c, SimContact) else SimContact(str(c)) for c in contacts]
    if not out:
        raise ValueError("at least one contact must be monitored")
    return out


def _snap_offset(robot: SimRobot, contacts: Sequence[SimContact], search: float = 0.1) -> float:
    """Smallest signed distance (m) from the contact links to their terrain (or nan)."""
    best = math.inf
    c = robot.sim.client
    for ct in contacts:
        for link in robot.rigid_group(ct.link):
            for b in ct.terrain_bodies(robot.sim):
                pts = pb.getClosestPoints(
                    robot.body_id, b, search, linkIndexA=link, physicsClientId=c
                )
                for p in pts:
                    best = min(best, p[8])
    return best if math.isfinite(best) else math.nan


def _settle(
    robot: SimRobot, q: ArrayLike, contacts: Sequence[SimContact], settings: PushSettings,
    hold: TorqueHold | None = None,
) -> float:
    """Reset to ``q`` (snapped), simulate ``settle_time``; return the base's vertical shift."""
    _reset(robot, q, hold)
    offset = 0.0
    if settings.snap and robot.floating_base:
        dist = _snap_offset(robot, contacts)
        if math.isfinite(dist):
            offset = settings.snap_clearance - dist
            qq = np.asarray(q, dtype=float).copy()
            qq[2] += offset
            _reset(robot, qq, hold)
    step_held(robot, max(1, round(settings.settle_time / robot.sim.time_step)), hold)
    return offset


def settle_and_hold(
    robot: SimRobot, q: ArrayLike, contacts: Sequence[SimContact], settings: PushSettings,
    hold: TorqueHold | None = None,
) -> tuple[StabilityResult, list[Anchor]]:
    """Settle from ``q``, anchor the contact points, hold ``hold_time`` with no push.

    Uses ``settle_time``, ``hold_time``, ``snap``, ``snap_clearance`` and the failure criteria
    of ``settings`` (the onset window is the detector's default: it does not affect a hold).
    The joints are held by stiff position servos, or by ``hold`` (:class:`TorqueHold`).

    Returns
    -------
    stability : StabilityResult
    anchors : list of Anchor
        The settled contact points (before the hold).
    """
    base_offset = _settle(robot, q, contacts, settings, hold)
    anchors, missing = make_anchors(robot, contacts)
    com = robot.com()
    normal_forces = {a.contact.name: a.normal_force for a in anchors}
    if not anchors:
        res = StabilityResult(
            False, tuple(missing), None, "no_contact", {}, {}, {}, com, base_offset
        )
        return res, anchors
    det = FailureDetector(
        robot,
        anchors,
        settings.slip_threshold,
        settings.lift_threshold,
        settings.onset_speed,
        settings.loss_steps,
        fall_threshold=settings.fall_threshold,
    )
    n = max(0, round(settings.hold_time / robot.sim.time_step))
    hit = run_stage(robot, det, np.zeros(n), np.zeros(3), "base", hold) if n else None
    names = [a.contact.name for a in anchors]
    max_slip = {nm: float(det.max_disp[i, 0]) for i, nm in enumerate(names)}
    max_lift = {nm: float(det.max_disp[i, 1]) for i, nm in enumerate(names)}
    failed = None if hit is None or hit[1] < 0 else names[hit[1]]
    mode: FailureMode = "none" if hit is None else hit[2]  # type: ignore[assignment]
    if hit is None and missing:
        mode = "no_contact"
    stable = hit is None and not missing
    res = StabilityResult(
        stable, tuple(missing), failed, mode, max_slip, max_lift, normal_forces, com, base_offset
    )
    return res, anchors


def check_static_stability(
    robot: SimRobot,
    q: ArrayLike,
    contacts: Sequence[str | SimContact],
    *,
    settle_time: float = 0.5,
    hold_time: float = 1.0,
    slip_threshold: float = 5e-3,
    lift_threshold: float = 5e-3,
    loss_steps: int | None = None,
    fall_threshold: float = 0.02,
    snap: bool = True,
    snap_clearance: float = 0.0,
    hold: TorqueHold | None = None,
) -> StabilityResult:
    """Put the robot in ``q``, settle, then hold with no push and watch the contacts.

    Parameters
    ----------
    robot
        The robot (its session holds the terrain).
    q
        Configuration (see :class:`SimRobot`).
    contacts
        Contacts that must hold (link names or :class:`SimContact`).
    settle_time
        Seconds simulated before the contact points are recorded.
    hold_time
        Seconds of holding during which no contact may slip or lift.
    slip_threshold, lift_threshold, loss_steps, fall_threshold
        Failure criteria, see :class:`PushSettings`.
    snap, snap_clearance
        Shift the base vertically so that the closest contact link is ``snap_clearance``
        above its terrain before settling (absorbs collision-geometry offsets, e.g. the
        radius of Solo's spherical feet, or penetration of an optimized posture).
    hold
        Torque-controlled hold (:class:`TorqueHold`); stiff position servos if ``None``.

    Returns
    -------
    StabilityResult
    """
    settings = PushSettings(
        settle_time=settle_time,
        hold_time=hold_time,
        slip_threshold=slip_threshold,
        lift_threshold=lift_threshold,
        onset_speed=1e-3,
        loss_steps=loss_steps,
        fall_threshold=fall_threshold,
        snap=snap,
        snap_clearance=snap_clearance,
    )
    res, _ = settle_and_hold(robot, q, normalize_contacts(contacts), settings, hold)
    return res
