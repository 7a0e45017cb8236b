"""Maximal-coordinate kinematics of a kinematic tree as BMI constraints (Eq. 5.23-5.26).

The contact step of the arm grasp (Sec. 5.3.4-5.3.5) adds the robot's kinematics to the
certificate BMI of :func:`cwslib.grasp.certificate_bmi.build_certificate_bmi`. This module
writes it in a :class:`cwslib.bmi.BMIProblem` for every joint on the paths from the base to the
fingertip frames (the tree the fingers share with the arm), as :mod:`cwslib.ik.formulation`
does for one chain:

* per free joint ``j`` the half-angle pair ``cs_j = (cos theta_j/2, sin theta_j/2)`` with
  ``c^2 + s^2 = 1`` (Eq. 5.26a) and the half-angle bounds of Eq. (5.26b)
  (:func:`cwslib.ik.formulation.half_angle_bounds`);
* the child link's unit quaternion ``q_j = q_P ⊗ z_{P,j} ⊗ (c_j + s_j a_j)`` (Eq. 5.23b, 5.25),
  linear in the lifted products ``q_P cs_j^T``;
* the joint origin ``p_j = R(q_P) p_{P,j} + p_P`` (Eq. 5.23a), linear in the lifted
  ``Q_P = q_P q_P^T`` with ``trace(Q_P) = 1`` (Eq. 5.23c);
* the fingertip point ``R(q_j) t + p_j`` of each tip frame.

A joint whose parent is not free (the base, or the fixed arm of the quick profile) takes the
parent's placement as a constant. The variables that multiply are ``(q_P, cs_children)``, so
the lifted blocks (Eq. A.21) are one per link with free children. :meth:`TreeKinematics.angles`
recovers the joint angles ``2 atan2(s, c)`` from the solved ``cs`` (wrapped into the limits).
"""

from __future__ import annotations

from collections.abc import Sequence

import cvxpy as cp
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import BMIProblem
from cwslib.grasp_arm.model import ArmHand
from cwslib.ik.chain import RevoluteJoint, kinematic_chain
from cwslib.ik.formulation import half_angle_bounds
from cwslib.ik.quaternion import (
    quaternion_from_matrix,
    right_matrix,
    rotation_forms,
    rotation_matrix,
)

__all__ = ["TreeKinematics"]

_LIMIT_SLACK = 1e-6  # recovered angles this close outside a limit (the SDP's feasibility
# tolerance on the half-angle bounds of Eq. 5.26b) are put on it


def _rotate(Q: cp.Expression, v: NDArray[np.float64]) -> cp.Expression:
    """``R(q) v`` (Eq. 5.24) from the lifted ``Q = q q^T``."""
    F = rotation_forms(v)  # (3, 4, 4): (R(q) v)_a = q^T F_a q
    return cp.hstack([cp.sum(cp.multiply(F[a], Q)) for a in range(3)])


class TreeKinematics:
    """The kinematics of the free joints on the paths to the fingertips, in a BMIProblem.

    Parameters
    ----------
    prob : BMIProblem
    robot : ArmHand
    free : sequence of str
        Joints that are BMI variables; the others stay at ``reference``.
    reference : array_like
        Pinocchio configuration: the fixed joints' angles and the trust-region centre.
    joint_trust : float, optional
        ``|cs_j - cs_j^ref|_2 <= joint_trust`` per free joint (half-angle space).

    Attributes
    ----------
    tips : list of cvxpy Expression
        World positions of the fingertip sphere centres (affine in the BMI variables).
    cs : dict of str to cvxpy Variable
        The half-angle pairs of the free joints.
    """

    def __init__(self, prob: BMIProblem, robot: ArmHand, free: Sequence[str],
                 reference: ArrayLike, joint_trust: float | None = None) -> None:
        self.prob, self.robot = prob, robot
        self.reference = np.asarray(reference, dtype=float).copy()
        model = robot.model
        self._data = model.createData()
        pin.forwardKinematics(model, self._data, self.reference)
        self.free = set(free)
        chains = [kinematic_chain(model, f, pt) for f, pt in zip(robot.tips, robot.tip_points,
                                                                  strict=True)]
        self.joints: dict[int, RevoluteJoint] = {}
        for ch in chains:
            for j in ch.joints:
                self.joints[j.joint_id] = j
        self.cs: dict[str, cp.Variable] = {}
        self._quat: dict[int, cp.Expression] = {}  # free links' quaternions
        self._pos: dict[int, cp.Expression] = {}
        self._Q: dict[int, cp.Expression] = {}
        self.constraints: list[cp.Constraint] = []
        for jid in sorted(self.joints):
            if self.joints[jid].name in self.free:
                self._add_joint(jid, joint_trust)
        self.tips = [self._point(ch.joints[-1].joint_id, ch.tip) for ch in chains]
        prob.add_constraints(self.constraints)

    # ------------------------------------------------------------------ pieces
    def _const_placement(self, jid: int) -> tuple[NDArray, NDArray]:
        M = self._data.oMi[jid]
        return quaternion_from_matrix(M.rotation), np.array(M.translation)

    def _parent(self, jid: int) -> tuple[cp.Expression | NDArray, cp.Expression | NDArray,
                                         bool]:
        """Quaternion and origin of joint ``jid``'s parent link; whether they are variables."""
        parent = int(self.robot.model.parents[jid])
        if parent in self._quat:
            return self._quat[parent], self._pos[parent], True
        q, p = self._const_placement(parent)
        return q, p, False

    def _lifted_Q(self, jid: int) -> cp.Expression:
        if jid not in self._Q:
            q = self._quat[jid]
            Q = self.prob.bilinear(q, q)
            self.constraints.append(cp.trace(Q) == 1)  # Eq. (5.23c)
            self._Q[jid] = Q
        return self._Q[jid]

    def _add_joint(self, jid: int, trust: float | None) -> None:
        j = self.joints[jid]
        prob = self.prob
        cs = prob.variable(f"cs[{j.name}]", 2)
        self.cs[j.name] = cs
        lo, hi, nvec, b = half_angle_bounds(j)
        self.constraints += [cp.sum(prob.product(cs, cs)) == 1,  # Eq. (5.26a)
                             cs >= lo, cs <= hi, nvec @ cs >= b]  # Eq. (5.26b)
        th = float(self.reference[j.idx_q])
        if trust is not None:
            self.constraints.append(cp.norm(cs - [np.cos(th / 2), np.sin(th / 2)], 2) <= trust)
        Rz = right_matrix(quaternion_from_matrix(j.rotation))
        G = right_matrix(np.concatenate([[0.0], j.axis])) @ Rz
        qP, pP, var = self._parent(jid)
        parent = int(self.robot.model.parents[jid])
        if var:
            X = prob.bilinear(qP, cs)  # q_P cs^T, Eq. (5.23b)
            q_child = Rz @ X[:, 0] + G @ X[:, 1]
            p = pP + _rotate(self._lifted_Q(parent), j.translation)  # Eq. (5.23a)
        else:
            q_child = np.column_stack([Rz @ qP, G @ qP]) @ cs
            p = pP + rotation_matrix(qP) @ j.translation
        q = prob.variable(f"q[{j.name}]", 4)
        self.constraints.append(q == q_child)
        self._quat[jid], self._pos[jid] = q, p

    def _point(self, jid: int, t: NDArray[np.float64]) -> cp.Expression:
        if jid in self._quat:
            return self._pos[jid] + _rotate(self._lifted_Q(jid), t)
        M = self._data.oMi[jid]
        return cp.Constant(M.rotation @ t + M.translation)

    # ------------------------------------------------------------------ recovery
    def angles(self) -> dict[str, float]:
        """Joint angles ``2 atan2(s, c)`` of the free joints at the solved ``cs`` (wrapped into
        the limits; within ``1e-6`` rad outside a limit, put on it)."""
        out = {}
        for j in self.joints.values():
            if j.name in self.cs:
                c, s = np.asarray(self.cs[j.name].value, dtype=float)
                th = j.wrap(2.0 * np.arctan2(s, c))
                if j.lower - _LIMIT_SLACK <= th <= j.upper + _LIMIT_SLACK:
                    th = float(np.clip(th, j.lower, j.upper))
                out[j.name] = th
        return out

    def configuration(self) -> NDArray[np.float64]:
        """The reference configuration with the recovered free angles."""
        q = self.reference.copy()
        angles = self.angles()
        for j in self.joints.values():
            if j.name in angles:
                q[j.idx_q] = angles[j.name]
        return q
