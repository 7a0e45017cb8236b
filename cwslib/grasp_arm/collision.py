"""Keeping the arm and hand out of the cylinder: link spheres and conservative half-space cuts
in the contact step (beyond the thesis: its code checked the contact points only).

Every collision geometry of the arm and the hand is covered by spheres
(:func:`cwslib.robots.link_spheres.fit_link_spheres`: every triangle of a geometry's mesh lies
inside one of its spheres), flattened into a :class:`BallSet` (centres in their parent joint's
frame). The fingertip spheres that carry the contacts are left out (``exclude``: the geometries
of the contact tip links, e.g. ``link_3.0_tip``; the fingertip sphere is tangent to the
cylinder by the contact constraint itself). A ball ``(x, rho)`` is outside the cylinder ``C``
(a convex body) iff ``dist(x, C) >= rho``.

At the iterate ``q_k`` let ``p*`` be the point of ``C`` closest to the ball's centre ``x_k``
and ``n`` the unit outward direction ``(x_k - p*) / |x_k - p*|`` (the outward face normal
when ``x_k`` is inside). ``C`` lies in ``{y : n . (y - p*) <= 0}`` (a supporting plane), so the
linear constraint

    ``n . (x(q) - p*) >= rho + margin``                                        (cut)

implies ``dist(x(q), C) >= rho + margin``: a conservative convex inner approximation of the
non-convex "outside" set, exact at ``q_k``'s direction. In the contact step ``x(q) = p_j +
R(q_j) c`` is the maximal-coordinate position of the ball's link (Eq. 5.23-5.24: linear in the
link's lifted ``Q_j = q_j q_j^T``, :class:`LinkKinematics`), so each cut is one linear row of the
BMI and the step stays a BMI with the same lifted blocks. Balls farther than ``activation``
from the cylinder are not cut; every accepted posture is re-checked by forward kinematics for
all balls (:func:`cylinder_clearance`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import cvxpy as cp
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import BMIProblem
from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp_arm.model import ArmHand
from cwslib.ik.kinematics import TipRobot, TreeKinematics

__all__ = ["BallSet", "LinkKinematics", "arm_hand_balls", "ball_centres", "ball_set",
           "balls_below", "collision_cuts", "cylinder_clearance", "push_out"]


class _LinkSpheres(Protocol):
    link: str
    joint_id: int
    centers_joint: Any
    radii: Any


@dataclass(frozen=True)
class BallSet:
    """Spheres on the robot's links, flattened.

    Attributes
    ----------
    names : tuple of str
        Geometry (link) name per ball.
    joint_ids : ndarray of int, shape (m,)
        Parent joint of each ball (pinocchio joint index).
    centres : ndarray, shape (m, 3)
        Centres in the parent joint's frame.
    radii : ndarray, shape (m,)
    """

    names: tuple[str, ...]
    joint_ids: NDArray[np.int64]
    centres: NDArray[np.float64]
    radii: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.radii)


def _excluded(name: str, exclude: Sequence[str]) -> bool:
    """Whether geometry ``name`` is one of ``exclude`` (pinocchio names a link's geometries
    ``<link>_<k>``)."""
    return any(name == e or (name.startswith(e + "_") and name[len(e) + 1:].isdigit())
               for e in exclude)


def ball_set(spheres: Sequence[_LinkSpheres], exclude: Sequence[str] = ()) -> BallSet:
    """Flatten :class:`cwslib.robots.link_spheres.LinkSpheres` into a :class:`BallSet`,
    leaving out the geometries named in ``exclude`` (or ``<name>_<k>``)."""
    names, jids, cs, rs = [], [], [], []
    for s in spheres:
        if _excluded(s.link, exclude):
            continue
        c = np.asarray(s.centers_joint, dtype=float).reshape(-1, 3)
        names += [s.link] * len(c)
        jids += [int(s.joint_id)] * len(c)
        cs.append(c)
        rs.append(np.asarray(s.radii, dtype=float).reshape(-1))
    return BallSet(tuple(names), np.asarray(jids, dtype=np.int64),
                   np.concatenate(cs) if cs else np.zeros((0, 3)),
                   np.concatenate(rs) if rs else np.zeros(0))


def arm_hand_balls(robot: ArmHand, arm_urdf: str | Path, hand_urdf: str | Path, flange: str,
                   mount: pin.SE3, n_spheres: int | Mapping[str, int],
                   exclude: Sequence[str], tip_exclusion_m: float = 0.0) -> BallSet:
    """The :class:`BallSet` of the composed arm + hand (``robot``, placed): the collision models
    of both URDFs composed as the kinematics are (``appendModel`` at ``flange``), spheres by
    :func:`cwslib.robots.link_spheres.fit_link_spheres`, the base link's spheres moved by the
    robot's placement, the geometries ``exclude`` left out, and the balls on a contact tip's
    joint whose centre is closer than ``tip_exclusion_m`` to that tip's sphere centre (a box
    cover wider than the fingertip sphere next to it would keep the tip from ever touching).
    """
    from cwslib.robots.link_spheres import fit_link_spheres, load_collision_model

    arm = pin.buildModelFromUrdf(str(arm_urdf))
    hand = pin.buildModelFromUrdf(str(hand_urdf))
    model, geom = pin.appendModel(arm, hand, load_collision_model(arm_urdf, arm),
                                  load_collision_model(hand_urdf, hand),
                                  arm.getFrameId(flange), mount)
    if list(model.names) != list(robot.model.names):
        raise ValueError("the collision model's joints differ from the robot's")
    balls = ball_set(fit_link_spheres(model, geom, n_spheres=n_spheres), exclude)
    base = balls.joint_ids == 0  # the universe: the unplaced world
    centres = balls.centres.copy()
    centres[base] = centres[base] @ robot.base.rotation.T + robot.base.translation
    keep = np.ones(len(balls), dtype=bool)
    for tip, pt in zip(robot.tips, robot.tip_points, strict=True):
        fr = robot.model.frames[robot.model.getFrameId(tip)]
        c = fr.placement.rotation @ pt + fr.placement.translation  # in the joint frame
        keep &= ~((balls.joint_ids == fr.parentJoint)
                  & (np.linalg.norm(centres - c, axis=1) < tip_exclusion_m))
    return BallSet(tuple(n for n, k in zip(balls.names, keep, strict=True) if k),
                   balls.joint_ids[keep], centres[keep], balls.radii[keep])


def ball_centres(model: pin.Model, q: ArrayLike, balls: BallSet) -> NDArray[np.float64]:
    """World centres of the balls at ``q`` (pinocchio forward kinematics), shape (m, 3)."""
    data = model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    out = np.empty((len(balls), 3))
    for jid in np.unique(balls.joint_ids):
        sel = balls.joint_ids == jid
        M = data.oMi[int(jid)]
        out[sel] = balls.centres[sel] @ M.rotation.T + M.translation
    return out


def cylinder_clearance(geometry: Cylinder, centres: ArrayLike, radii: ArrayLike
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Signed clearance of balls from the solid cylinder, with the supporting planes.

    Returns
    -------
    clearance : ndarray, shape (m,)
        ``dist(x, C) - rho`` (``dist`` negative inside: minus the depth to the nearest face).
    normal : ndarray, shape (m, 3)
        Unit outward direction ``n`` of the cut (world frame).
    closest : ndarray, shape (m, 3)
        The point ``p*`` of ``C``'s boundary on the supporting plane.
    """
    X = np.atleast_2d(np.asarray(centres, dtype=float))
    R, c0 = geometry.rotation, np.asarray(geometry.centre, dtype=float)
    r, h = geometry.radius, 0.5 * geometry.height
    y = (X - c0) @ R
    rho = np.hypot(y[:, 0], y[:, 1])
    radial = np.where(rho[:, None] > 1e-12, y[:, :2] / np.maximum(rho, 1e-12)[:, None],
                      np.array([1.0, 0.0]))
    inside = (rho <= r) & (np.abs(y[:, 2]) <= h)
    zs = np.where(y[:, 2] >= 0, 1.0, -1.0)
    # outside: the clamped point; inside: the nearest face's projection
    p = np.column_stack([radial * np.minimum(rho, r)[:, None], np.clip(y[:, 2], -h, h)])
    side_first = (r - rho) <= (h - np.abs(y[:, 2]))
    p_in = np.where(side_first[:, None], np.column_stack([radial * r, y[:, 2]]),
                    np.column_stack([y[:, :2], zs * h]))
    n_in = np.where(side_first[:, None], np.column_stack([radial, np.zeros(len(y))]),
                    np.column_stack([np.zeros((len(y), 2)), zs]))
    d = y - p
    dist = np.linalg.norm(d, axis=1)
    n_out = d / np.maximum(dist, 1e-12)[:, None]
    depth = np.minimum(r - rho, h - np.abs(y[:, 2]))
    signed = np.where(inside, -depth, dist)
    P = np.where(inside[:, None], p_in, p)
    N = np.where(inside[:, None], n_in, n_out)
    return (signed - np.asarray(radii, dtype=float), N @ R.T, P @ R.T + c0)


class LinkKinematics(TreeKinematics):
    """:class:`cwslib.ik.TreeKinematics` that also writes points of any link (the tree's
    link positions and lifted rotations, Eq. 5.23-5.24) for the collision cuts.

    Same parameters as :class:`~cwslib.ik.TreeKinematics`.
    """

    def __init__(self, prob: BMIProblem, robot: TipRobot, free: Sequence[str],
                 reference: ArrayLike, joint_trust: float | None = None) -> None:
        super().__init__(prob, robot, free, reference, joint_trust)
        self._data = robot.model.createData()
        pin.forwardKinematics(robot.model, self._data, self.reference)

    def _anchor(self, jid: int) -> int:
        """The nearest joint at or above ``jid`` whose link is a BMI variable (0: none)."""
        a = int(jid)
        while a != 0 and not self._tree.is_variable(a):
            a = int(self.robot.model.parents[a])
        return a

    def link_frame(self, jid: int) -> tuple[int, Any, Any] | None:
        """``(anchor, p, R9)`` of joint ``jid``'s nearest variable ancestor link: its position
        and its rotation matrix flattened column-major (``R9[3 b + a] = R_ab``), both affine in
        the BMI's variables; ``None`` when no ancestor moves."""
        a = self._anchor(jid)
        if a == 0:
            return None
        n_before = len(self._backend.constraints)
        Q = self._backend.gram(a)
        self.prob.add_constraints(self._backend.constraints[n_before:])  # trace(Q) = 1
        cols = [self._backend.rotate(Q, e) for e in np.eye(3)]
        return a, self._tree.link_position(a), cp.hstack(cols)

    def in_anchor_frame(self, jid: int, anchor: int, points: ArrayLike) -> NDArray[np.float64]:
        """Points of joint ``jid``'s frame in its anchor's frame (the joints between them fixed
        at the reference)."""
        M = self._data.oMi[anchor].inverse() * self._data.oMi[int(jid)]
        return np.asarray(points, dtype=float) @ M.rotation.T + M.translation


def collision_cuts(kin: LinkKinematics, balls: BallSet, q_k: ArrayLike, geometry: Cylinder,
                   margin: float, activation: float, slack: Any = 0.0) -> list[cp.Constraint]:
    """The cuts ``n . (x(q) - p*) >= rho + margin - slack`` (module docstring) of the balls
    within ``activation`` of the cylinder at ``q_k``, one vectorized row block per anchor link
    (``slack``: an optional nonnegative BMI variable, penalized in the objective)."""
    X = ball_centres(kin.robot.model, q_k, balls)
    clear, N, P = cylinder_clearance(geometry, X, balls.radii)
    active = clear < activation
    anchors: dict[int, list[int]] = {}
    frames: dict[int, tuple[int, Any, Any] | None] = {}
    for i in np.flatnonzero(active):
        jid = int(balls.joint_ids[i])
        if jid not in frames:
            frames[jid] = kin.link_frame(jid)
        if frames[jid] is not None:
            anchors.setdefault(jid, []).append(int(i))
    out = []
    for jid, idx in anchors.items():
        a, p, R9 = frames[jid]  # type: ignore[misc]
        C = kin.in_anchor_frame(jid, a, balls.centres[idx])
        n = N[idx]
        W = (C[:, :, None] * n[:, None, :]).reshape(len(idx), 9)  # n^T R c = W . vec(R)
        rhs = balls.radii[idx] + margin + np.einsum("ij,ij->i", n, P[idx])
        out.append(W @ R9 + n @ p + slack >= rhs)
    return out


def balls_below(model: pin.Model, balls: BallSet, joints: Sequence[str]) -> BallSet:
    """The balls on the links at or below ``joints`` (the ones those joints move)."""
    ids = {model.getJointId(n) for n in joints}

    def below(j: int) -> bool:
        while j != 0:
            if j in ids:
                return True
            j = int(model.parents[j])
        return False

    keep = np.array([below(int(j)) for j in balls.joint_ids], dtype=bool)
    return BallSet(tuple(n for n, k in zip(balls.names, keep, strict=True) if k),
                   balls.joint_ids[keep], balls.centres[keep], balls.radii[keep])


def push_out(robot: ArmHand, q: ArrayLike, joints: Sequence[str], geometry: Cylinder,
             balls: BallSet, margin: float, max_nfev: int = 100) -> NDArray[np.float64]:
    """Move ``joints`` the least so that every ball has ``margin`` of clearance while the
    fingertip spheres stay tangent to the cylinder side and near where they were.

    Nonlinear least squares (scipy, within the joint limits) on pinocchio FK: weight 1000 on
    the fingertips' distance error ``dist(c, axis) - (r + r_t)``, on their height outside the
    grasp band and on each ball's clearance shortfall ``min(0, clearance - margin)``, 1 on the
    fingertip displacement (m), 0.01 on the joint displacement (rad). Returns ``q`` unchanged
    when no ball is short of ``margin``. The caller re-verifies the result (the contacts, the
    metric and the clearance by FK).
    """
    from scipy.optimize import least_squares

    q = np.asarray(q, dtype=float)
    moving = balls_below(robot.model, balls, joints)
    if not len(moving):
        return q
    if cylinder_clearance(geometry, ball_centres(robot.model, q, moving),
                          moving.radii)[0].min() >= margin:
        return q
    idx = [robot.idx_q(n) for n in joints]
    lo, hi = robot.model.lowerPositionLimit[idx], robot.model.upperPositionLimit[idx]
    x0 = np.clip(q[idx], lo, hi)
    tips0 = robot.fingertip_centres(q)
    R, c0 = geometry.rotation, np.asarray(geometry.centre, dtype=float)
    rr = geometry.radius + robot.tip_radius
    zlo, zhi = geometry.band

    def residual(x: NDArray[np.float64]) -> NDArray[np.float64]:
        qq = q.copy()
        qq[idx] = x
        T = robot.fingertip_centres(qq)
        y = (T - c0) @ R
        clear = cylinder_clearance(geometry, ball_centres(robot.model, qq, moving),
                                   moving.radii)[0]
        band = np.maximum(0.0, np.maximum(zlo - y[:, 2], y[:, 2] - zhi))
        return np.concatenate([1000.0 * (np.hypot(y[:, 0], y[:, 1]) - rr), 1000.0 * band,
                               1000.0 * np.minimum(clear - margin, 0.0),
                               1.0 * (T - tips0).ravel(), 0.01 * (x - x0)])

    sol = least_squares(residual, x0, bounds=(lo, hi), max_nfev=max_nfev)
    out = q.copy()
    out[idx] = sol.x
    return out
