"""Static stability of a posture in pybullet: settle from ``q``, then hold with no push.

:func:`settle_and_hold` is the first stage of every push test; :func:`check_static_stability`
runs it alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike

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

__all__ = ["check_static_stability", "normalize_contacts", "settle_and_hold"]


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
    robot: SimRobot, q: ArrayLike, contacts: Sequence[SimContact], settings: PushSettings
) -> float:
    """Reset to ``q`` (snapped), simulate ``settle_time``; return the base's vertical shift."""
    robot.reset(q)
    offset = 0.0
    if settings.snap and robot.floating_base:
        dist = _snap_offset(robot, contacts)
        if math.isfinite(dist):
            offset = settings.snap_clearance - dist
            qq = np.asarray(q, dtype=float).copy()
            qq[2] += offset
            robot.reset(qq)
    robot.sim.step(max(1, round(settings.settle_time / robot.sim.time_step)))
    return offset


def settle_and_hold(
    robot: SimRobot, q: ArrayLike, contacts: Sequence[SimContact], settings: PushSettings
) -> tuple[StabilityResult, list[Anchor]]:
    """Settle from ``q``, anchor the contact points, hold ``hold_time`` with no push.

    Uses ``settle_time``, ``hold_time``, ``snap``, ``snap_clearance`` and the failure criteria
    of ``settings`` (the onset window is the detector's default: it does not affect a hold).

    Returns
    -------
    stability : StabilityResult
    anchors : list of Anchor
        The settled contact points (before the hold).
    """
    base_offset = _settle(robot, q, contacts, settings)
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
    hit = run_stage(robot, det, np.zeros(n), np.zeros(3), "base") if n else None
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
    res, _ = settle_and_hold(robot, q, normalize_contacts(contacts), settings)
    return res
