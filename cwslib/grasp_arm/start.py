"""A force-closure "tip" grasp reachable by the hand: the start of Algorithm 1 (Fig. 5-21).

The thesis starts the arm grasp from a posture grasping the tip of the cylinder. Here it is
found by nonlinear least squares (scipy) over the hand joints with the arm fixed: each
fingertip sphere tangent to the cylinder side (weight 1000 on the distance error, 100 on the
height outside the grasp band) at a target
angle about the axis and a target height (weight ``target_weight``), joints kept off their
limits by a small pull to mid-range and, with link spheres (``balls``), every sphere pushed
out of the cylinder by a clearance of ``margin`` (weight 100 on the shortfall; the best
:data:`POLISHED` solutions without it are polished with it, the best then by
:func:`cwslib.grasp_arm.collision.push_out`). Several random starts, the best
that touches (:func:`tip_start`); whether it is in force closure is the
exact metric's verdict, checked by the caller. (The thesis code solves this first posture as
a BMI; least squares is simpler and the BMI of the contact step then starts from a rank-one
point.)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp_arm.collision import BallSet, ball_centres, cylinder_clearance, push_out
from cwslib.grasp_arm.model import ArmHand

__all__ = ["POLISHED", "POLISH_EVALUATIONS", "StartResult", "tip_start"]

#: least-squares solutions (best first) polished with the link spheres pushed out, and the
#: residual evaluations each polish may take
POLISHED = 2
POLISH_EVALUATIONS = 300


@dataclass(frozen=True)
class StartResult:
    """The start posture, its fingertip distance error (m), the least-squares cost and the
    smallest link-sphere clearance (m, ``inf`` without spheres)."""

    q: NDArray[np.float64]
    distance_error_m: float
    cost: float
    clearance_m: float = float("inf")


def tip_start(robot: ArmHand, reference: ArrayLike, joints: Sequence[str], geometry: Cylinder,
              angles_deg: ArrayLike, heights_m: ArrayLike, *, starts: int = 12,
              target_weight: float = 1.0, seed: int = 0, balls: BallSet | None = None,
              margin: float = 0.0) -> StartResult:
    """Hand joint angles putting the fingertips on the cylinder near the targets.

    Parameters
    ----------
    robot : ArmHand
    reference : array_like
        Configuration of the other joints (the fixed arm).
    joints : sequence of str
        Joints to solve for (the hand's).
    geometry : Cylinder
    angles_deg, heights_m : array_like, shape (n,)
        Target angle about the axis (object frame, from +x) and height of each fingertip.
    starts : int
        Random starts within the joint limits.
    balls : BallSet, optional
        Link spheres to keep out of the cylinder (clearance >= ``margin``).
    """
    q0 = np.asarray(reference, dtype=float).copy()
    idx = [robot.idx_q(n) for n in joints]
    lo = robot.model.lowerPositionLimit[idx]
    hi = robot.model.upperPositionLimit[idx]
    mid = 0.5 * (lo + hi)
    th = np.radians(np.asarray(angles_deg, dtype=float))
    zt = np.asarray(heights_m, dtype=float)
    Rc, c0 = geometry.rotation, geometry.centre
    rr = geometry.radius + robot.tip_radius
    zlo, zhi = geometry.band

    moving = None
    if balls is not None:  # the balls below the solved joints (the others do not move)
        ids = {robot.model.getJointId(n) for n in joints}
        sub = [j for j in range(robot.model.njoints) if _below(robot.model, j, ids)]
        keep = np.isin(balls.joint_ids, sub)
        moving = BallSet(tuple(n for n, k in zip(balls.names, keep, strict=True) if k),
                         balls.joint_ids[keep], balls.centres[keep], balls.radii[keep])

    def residual(x: NDArray[np.float64], with_balls: bool) -> NDArray[np.float64]:
        q = q0.copy()
        q[idx] = x
        y = (robot.fingertip_centres(q) - c0) @ Rc
        r = np.hypot(y[:, 0], y[:, 1]) - rr
        a = np.angle(np.exp(1j * (np.arctan2(y[:, 1], y[:, 0]) - th)))
        band = np.maximum(0.0, np.maximum(zlo - y[:, 2], y[:, 2] - zhi))
        out = [1000.0 * r, 100.0 * band, target_weight * 0.05 * a,
               target_weight * (y[:, 2] - zt), 0.003 * (x - mid)]
        if with_balls and moving is not None:
            clear = cylinder_clearance(geometry, ball_centres(robot.model, q, moving),
                                       moving.radii)[0]
            out.append(100.0 * np.minimum(clear - margin, 0.0))
        return np.concatenate(out)

    rng = np.random.default_rng(seed)
    sols = sorted((least_squares(residual, rng.uniform(lo, hi), bounds=(lo, hi),
                                 args=(False,)) for _ in range(starts)), key=lambda s: s.cost)
    if moving is not None:  # polish the best few with the balls pushed out
        sols = sorted((least_squares(residual, s.x, bounds=(lo, hi), args=(True,),
                                     max_nfev=POLISH_EVALUATIONS)
                       for s in sols[:POLISHED]), key=lambda s: s.cost)
    best = sols[0]
    q = q0.copy()
    q[idx] = best.x
    if balls is not None:  # the remaining shortfall (touching and clearance both weigh 1000)
        q = push_out(robot, q, joints, geometry, balls, margin, max_nfev=300)
    y = (robot.fingertip_centres(q) - c0) @ Rc
    err = float(np.max(np.abs(np.hypot(y[:, 0], y[:, 1]) - rr)))
    clear = float("inf")
    if balls is not None:
        clear = float(np.min(cylinder_clearance(geometry, ball_centres(robot.model, q, balls),
                                                balls.radii)[0]))
    return StartResult(q, err, float(best.cost), clear)


def _below(model: object, j: int, ids: set[int]) -> bool:
    """Whether joint ``j`` is one of ``ids`` or below one of them."""
    while j != 0:
        if j in ids:
            return True
        j = int(model.parents[j])  # type: ignore[attr-defined]
    return False
