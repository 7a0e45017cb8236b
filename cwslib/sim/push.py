"""Push test of posture robustness: push a robot at its CoM in pybullet until a contact fails.

The thesis (Sec. 5.4) optimizes a static posture for the support-region / CWS margin. This module
measures the robustness of a posture in a physics engine instead: the robot is loaded into
pybullet (``DIRECT`` mode) on a terrain made of a ground plane and convex blocks, its joints are
held by stiff position servos (or by torques: :class:`~cwslib.sim.stability.TorqueHold`), and
a horizontal force applied at the whole-body centre of mass is ramped slowly along each of
``N`` directions until one of the designated contacts slips or lifts. The smallest failure
force over the directions is the measured robustness.

Typical use (Solo-12 standing on flat ground, mu 0.5)::

    with PybulletSession() as sim:
        add_ground(sim, friction=0.5)
        robot = SimRobot.from_urdf(sim, "solo12")  # q in pinocchio order
        res = push_test(robot, q, ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"])
        res.min_force, res.weakest.mode, res.normalized_forces

Measured on this 2-core machine with the defaults (1 ms step, refine on): Solo-12 about
0.7-1.1 s of wall time per direction (0.25-0.3 ms per step), TALOS about 3 s (0.9-1 ms per
step; 1.6 s with a 2 ms step, which is too coarse for Solo's 7 g feet). ``refine=False``
divides the cost by about 4 and is accurate for sharp failures (boxes, point feet), not
for TALOS's rounded soles.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike, NDArray

from cwslib.sim.client import GRAVITY_ACCELERATION
from cwslib.sim.failure import FailureDetector, SimContact, make_anchors, run_stage
from cwslib.sim.results import DirectionResult, PushTestResult
from cwslib.sim.robot import SimRobot
from cwslib.sim.settings import PushSettings
from cwslib.sim.stability import TorqueHold, normalize_contacts, settle_and_hold

__all__ = ["push_test"]

#: One refined failure: onset force, detection force, anchor index, mode.
_Failure = tuple[float, float, int, str]


def _refine_profile(
    f_start: float, fmax: float, frate: float, dt: float, s: PushSettings
) -> tuple[NDArray[np.float64], int]:
    """The slow stage's push per step: a half-cosine rise to ``f_start`` over
    ``refine_approach``, ``refine_hold`` at it, then a ramp at ``frate`` to ``fmax``; and the
    step before which an onset counts as early (0.1 s into the ramp)."""
    n_up = max(1, round(s.refine_approach / dt))
    up = f_start * 0.5 * (1.0 - np.cos(np.pi * np.arange(1, n_up + 1) / n_up))
    flat = np.full(round(s.refine_hold / dt), f_start)
    n_ramp = int(math.ceil(max(fmax - f_start, 0.0) / (frate * dt)))
    ramp = f_start + frate * dt * np.arange(1, n_ramp + 1)
    return np.concatenate([up, flat, ramp]), n_up + flat.size + round(0.1 / dt)


def _refine(
    robot: SimRobot,
    detector: FailureDetector,
    state: int,
    direction: NDArray[np.float64],
    coarse: tuple[float, float],
    s: PushSettings,
    hold: TorqueHold | None = None,
) -> tuple[_Failure | None, int]:
    """Slow ramps from below the coarse ``(onset, detection)`` forces (at most 4 attempts).

    Returns the refined failure (``None`` if nothing failed) and the steps simulated.
    """
    dt = robot.sim.time_step
    weight = robot.mass * GRAVITY_ACCELERATION
    fmax = s.max_force * weight
    frate = s.fine_rate * weight
    # start the slow ramp below the coarse onset; with gradual failures (rolling on a rounded
    # sole) the coarse onset can be far too low, so not below half the coarse detection force
    f_start = max((1.0 - s.refine_margin) * coarse[0], 0.5 * coarse[1])
    n_attempts = 4
    steps = 0
    for attempt in range(n_attempts):
        prof, early = _refine_profile(f_start, fmax, frate, dt, s)
        pb.restoreState(state, physicsClientId=robot.sim.client)
        hit = run_stage(robot, detector, prof, direction, s.application, hold)
        steps += len(prof) if hit is None else hit[0] + 1
        if hit is None:  # pragma: no cover - the coarse ramp failed below fmax
            return None, steps
        k_fail, i_anchor, mode, k_on = hit
        if k_on < early and attempt < n_attempts - 1 and f_start > 0.0:
            # moving already before (or right after) the slow ramp began: start below the
            # force at which it started moving this time
            f_start = (1.0 - s.refine_margin) * min(float(prof[k_on]), f_start)
            continue
        return (float(prof[k_on]), float(prof[k_fail]), i_anchor, mode), steps
    return None, steps  # pragma: no cover - the last attempt always returns


def _push_direction(
    robot: SimRobot,
    detector: FailureDetector,
    state: int,
    angle: float,
    coarse_profile: NDArray[np.float64],
    s: PushSettings,
    hold: TorqueHold | None = None,
) -> DirectionResult:
    """Push along ``angle`` from the saved ``state``: the coarse ramp, then (``refine``) the
    slow one."""
    dt = robot.sim.time_step
    t0 = time.perf_counter()
    d = np.array([math.cos(angle), math.sin(angle), 0.0])
    pb.restoreState(state, physicsClientId=robot.sim.client)
    hit = run_stage(robot, detector, coarse_profile, d, s.application, hold)
    if hit is None:
        steps = len(coarse_profile)
        wall = time.perf_counter() - t0
        return DirectionResult(
            float(angle), math.inf, math.inf, None, "none", steps * dt, wall, math.inf
        )
    k_fail, i_anchor, mode, k_on = hit
    steps = k_fail + 1
    f_on, f_det = float(coarse_profile[k_on]), float(coarse_profile[k_fail])
    coarse = f_on
    if s.refine:
        refined, extra = _refine(robot, detector, state, d, (f_on, f_det), s, hold)
        steps += extra
        if refined is not None:
            f_on, f_det, i_anchor, mode = refined
    contact = detector.anchors[i_anchor].contact.name if i_anchor >= 0 else None
    return DirectionResult(
        float(angle),
        f_on,
        f_det,
        contact,
        mode,  # type: ignore[arg-type]
        steps * dt,
        time.perf_counter() - t0,
        coarse,
    )


def push_test(
    robot: SimRobot,
    q: ArrayLike,
    contacts: Sequence[str | SimContact],
    settings: PushSettings | None = None,
    *,
    hold: TorqueHold | None = None,
    **overrides: Any,
) -> PushTestResult:
    """Push the robot horizontally at its CoM along several directions until a contact fails.

    For each direction the simulation is restored to the same settled state (``saveState``
    after one settle + hold), then the push ``F(t) d`` is ramped linearly. A contact *slips*
    when one of its settled contact points (fixed to the link) moved more than
    ``slip_threshold`` tangentially to the settled contact normal, and *lifts* when one moved
    more than ``lift_threshold`` along it (this catches a flat foot tipping over an edge). The
    reported force is the push at slip *onset*: when the failing point's speed last rose
    above ``onset_speed`` before the threshold was reached; after the friction saturates a
    body accelerates as ``(F - F*) / m``, so the force at the threshold overshoots ``F*`` by
    ``(6 m d_thr r^2)^(1/3)`` at ramp rate ``r``, while the onset force overshoots by
    ``sqrt(2 m v_on r)`` only.

    With ``refine`` a fast ramp (``ramp_rate``) first brackets the failure (onset ``F_c``,
    detection ``D_c``); the state is restored, the push is raised smoothly (half-cosine over
    ``refine_approach`` seconds) to ``F_s = max((1 - refine_margin) F_c, D_c / 2)``, held for
    ``refine_hold`` seconds, then ramped at ``fine_rate``; if the failing contact was already
    moving before the slow ramp had run for 0.1 s, the stage is repeated from
    ``(1 - refine_margin)`` times the force at which it started moving (at most 3 times).
    The coarse onset of a *gradual* failure (a foot rolling on a rounded sole: speed
    proportional to the ramp rate) is unreliable; the refined one is measured at a 10x
    slower ramp.

    Parameters
    ----------
    robot
        Robot loaded in a session that contains the terrain.
    q
        Posture (see :class:`SimRobot`): base pose + joints.
    contacts
        Contacts to monitor (link names, or :class:`SimContact` to restrict the terrain body).
    settings
        Directions, ramps and failure criteria (default :class:`PushSettings`).
    hold
        How the joints are held: stiff position servos (``None``, a rigid robot), or torques
        (:class:`~cwslib.sim.stability.TorqueHold`: a feed-forward, e.g. of planned contact
        forces, plus a joint PD), during the settle, the hold and every push.
    **overrides
        Fields of :class:`PushSettings` replacing those of ``settings``
        (``push_test(robot, q, feet, n_directions=8)``).

    Returns
    -------
    PushTestResult
        Per-direction failure forces, their minimum (the measured robustness), and which
        contact failed and how.
    """
    s = replace(settings if settings is not None else PushSettings(), **overrides)
    cts = normalize_contacts(contacts)
    sim = robot.sim
    angs = s.directions()
    record = s.record(sim.time_step, angs.size)

    stability, anchors = settle_and_hold(robot, q, cts, s, hold)
    if not stability.stable:
        fails = tuple(
            DirectionResult(
                float(a), 0.0, 0.0, stability.failed_contact, stability.mode, 0.0, 0.0, 0.0
            )
            for a in angs
        )
        return PushTestResult(fails, robot.mass, stability, record)

    # re-anchor on the held state that every push starts from
    held, _ = make_anchors(robot, cts)
    if [a.contact for a in held] == [a.contact for a in anchors]:
        anchors = held
    detector = FailureDetector(
        robot,
        anchors,
        s.slip_threshold,
        s.lift_threshold,
        s.onset_speed,
        s.loss_steps,
        s.onset_window,
        s.fall_threshold,
    )
    weight = robot.mass * GRAVITY_ACCELERATION
    rate = s.ramp_rate * weight
    fmax = s.max_force * weight
    dt = sim.time_step
    state = pb.saveState(physicsClientId=sim.client)
    try:
        coarse_profile = rate * dt * np.arange(1, int(math.ceil(fmax / (rate * dt))) + 1)
        results = tuple(
            _push_direction(robot, detector, state, float(a), coarse_profile, s, hold)
            for a in angs
        )
    finally:
        pb.removeState(state, physicsClientId=sim.client)
    return PushTestResult(results, robot.mass, stability, record)
