"""A force-closure "tip" grasp reachable by the hand: the start of Algorithm 1 (Fig. 5-21).

The thesis starts the arm grasp from a posture grasping the tip of the cylinder. Here it is
found by nonlinear least squares (scipy) over the hand joints with the arm fixed: each
fingertip sphere tangent to the cylinder side (weight 100 on the distance error) at a target
angle about the axis and a target height (weight ``target_weight``), joints kept off their
limits by a small pull to mid-range. Several random starts, the best that touches
(:func:`tip_start`); whether it is in force closure is the exact metric's verdict, checked by
the caller. (The thesis code solves this first posture as a BMI; least squares is simpler and
the BMI of the contact step then starts from a rank-one point.)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares

from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp_arm.model import ArmHand

__all__ = ["StartResult", "tip_start"]


@dataclass(frozen=True)
class StartResult:
    """The start posture, its fingertip distance error (m) and the least-squares cost."""

    q: NDArray[np.float64]
    distance_error_m: float
    cost: float


def tip_start(robot: ArmHand, reference: ArrayLike, joints: Sequence[str], geometry: Cylinder,
              angles_deg: ArrayLike, heights_m: ArrayLike, *, starts: int = 12,
              target_weight: float = 1.0, seed: int = 0) -> StartResult:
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

    def residual(x: NDArray[np.float64]) -> NDArray[np.float64]:
        q = q0.copy()
        q[idx] = x
        y = (robot.fingertip_centres(q) - c0) @ Rc
        r = np.hypot(y[:, 0], y[:, 1]) - rr
        a = np.angle(np.exp(1j * (np.arctan2(y[:, 1], y[:, 0]) - th)))
        return np.concatenate([100.0 * r, target_weight * 0.05 * a,
                               target_weight * (y[:, 2] - zt), 0.003 * (x - mid)])

    rng = np.random.default_rng(seed)
    best = None
    for _ in range(starts):
        sol = least_squares(residual, rng.uniform(lo, hi), bounds=(lo, hi))
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    q = q0.copy()
    q[idx] = best.x
    y = (robot.fingertip_centres(q) - c0) @ Rc
    err = float(np.max(np.abs(np.hypot(y[:, 0], y[:, 1]) - rr)))
    return StartResult(q, err, float(best.cost))
