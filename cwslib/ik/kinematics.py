"""Maximal-coordinate kinematics of a kinematic tree, Eq. (5.23)-(5.26), written once.

Per link a unit quaternion ``q`` and a position ``p``; per free revolute joint ``j`` the
half-angle pair ``cs_j = (cos theta_j/2, sin theta_j/2)``. With the fixed axis frame
``(z_{P,j}, p_{P,j})`` of :class:`cwslib.ik.chain.RevoluteJoint` and the axis ``a_j``:

* ``p_j = R(q_P) p_{P,j} + p_P`` (Eq. 5.23a), linear in the lifted ``Q_P = q_P q_P^T`` with
  ``trace(Q_P) = 1`` (Eq. 5.23c) (:func:`cwslib.ik.quaternion.rotation_forms`);
* ``q_j = q_P ⊗ z_{P,j} ⊗ (c_j + s_j a_j)`` (Eq. 5.23b, 5.25), linear in the lifted products
  ``q_P cs_j^T`` (:func:`child_quaternion_maps`);
* ``c_j^2 + s_j^2 = 1`` (Eq. 5.26a) and the half-angle bounds of Eq. (5.26b)
  (:func:`half_angle_bounds`);
* optionally the joint-axis equalities ``R(q_P) z_{P,j} a_j = R(q_j) a_j`` (``axis_cuts``,
  see :mod:`cwslib.ik.formulation`);
* the point ``R(q_j) t + p_j`` of each chain's tip.

:class:`KinematicTree` walks the joints of one or more chains of a pinocchio model (the tree
they share) in joint order and writes these relations through a :class:`KinematicsBackend`,
which says where the variables live: the per-joint blocks of a :class:`cwslib.ik.BlockSDP`
(:class:`cwslib.ik.IKFormulation`, reachability) or the variables and lifted products of a
:class:`cwslib.bmi.BMIProblem` (:class:`TreeKinematics`, the arm grasp of Sec. 5.3.4-5.3.5).
A joint that is not free (or whose parent is not) takes the parent's placement at the
reference configuration as a constant.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import cvxpy as cp
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import BMIProblem
from cwslib.ik.chain import KinematicChain, RevoluteJoint, kinematic_chain
from cwslib.ik.quaternion import (
    quaternion_from_matrix,
    right_matrix,
    rotation_forms,
    rotation_matrix,
)

__all__ = [
    "HalfAngleBounds",
    "KinematicTree",
    "KinematicsBackend",
    "TipRobot",
    "TreeKinematics",
    "child_quaternion_maps",
    "half_angle_bounds",
    "tip_on_axis",
]

HalfAngleBounds = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]

_LIMIT_SLACK = 1e-6  # recovered angles this close outside a limit (the SDP's feasibility
# tolerance on the half-angle bounds of Eq. 5.26b) are put on it


def half_angle_bounds(joint: RevoluteJoint) -> HalfAngleBounds:
    """Eq. (5.26b) for one joint: box ``lo <= (c, s) <= hi`` and chord ``n . (c, s) >= b``.

    The box holds the ranges of ``cos phi`` and ``sin phi`` over the half angle
    ``phi = theta/2`` in ``[theta_lo/2, theta_hi/2]`` (the thesis code's bounds); the chord of
    that arc (``n`` its mid direction, ``b`` the cosine of its half width) cuts the unit circle
    exactly at the limits. A joint with a whole turn (or unbounded) takes ``phi`` in
    ``[-pi/2, pi/2]``, i.e. ``c >= 0``, which also breaks the sign symmetry ``q ~ -q``.

    Returns
    -------
    (lo, hi, n, b)
    """
    if joint.full_turn or not np.isfinite(joint.lower) or not np.isfinite(joint.upper):
        a, b = -np.pi / 2, np.pi / 2
    else:
        a, b = joint.lower / 2, joint.upper / 2
    crit = [x for x in (-np.pi, -np.pi / 2, 0.0, np.pi / 2, np.pi) if a <= x <= b]
    phi = np.array([a, b, *crit])
    lo = np.array([np.cos(phi).min(), np.sin(phi).min()])
    hi = np.array([np.cos(phi).max(), np.sin(phi).max()])
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    return lo, hi, np.array([np.cos(mid), np.sin(mid)]), float(np.cos(half))


def child_quaternion_maps(joint: RevoluteJoint) -> tuple[NDArray[np.float64],
                                                         NDArray[np.float64]]:
    """``(Rz, G)`` with ``q_child = Rz q_P c + G q_P s`` (Eq. 5.23b, 5.25).

    ``q_P ⊗ z ⊗ (c + s a) = c (q_P ⊗ z) + s (q_P ⊗ z ⊗ a)``: ``Rz`` is the right Hamilton
    matrix of the joint frame's quaternion ``z``, ``G`` that of ``z ⊗ (0, a)``.
    """
    Rz = right_matrix(quaternion_from_matrix(joint.rotation))
    G = right_matrix(np.concatenate([[0.0], joint.axis])) @ Rz
    return Rz, G


def tip_on_axis(chain: KinematicChain) -> bool:
    """Whether the chain's tip point lies on its last joint's axis."""
    return bool(np.linalg.norm(np.cross(chain.tip, chain.joints[-1].axis)) < 1e-12)


class KinematicsBackend(Protocol):
    """Where :class:`KinematicTree` puts the variables and relations of Eq. (5.23)-(5.26).

    Expressions are whatever the backend adds and multiplies by numpy matrices (cvxpy
    expressions, or numpy rows of linear forms); numeric vectors enter through
    :meth:`constant`.
    """

    def half_angles(self, joint: RevoluteJoint) -> Any:
        """The pair ``(c_j, s_j)`` of a free joint."""

    def unit_circle(self, joint: RevoluteJoint, cs: Any) -> None:
        """``c^2 + s^2 = 1`` (Eq. 5.26a) in the lifted entries."""

    def bounds(self, joint: RevoluteJoint, cs: Any, bounds: HalfAngleBounds) -> None:
        """The half-angle bounds of Eq. (5.26b) (and any trust region on ``cs``)."""

    def products(self, joint: RevoluteJoint, parent_quaternion: Any, cs: Any) -> Any:
        """The lifted ``q_P cs_j^T`` (4 x 2) of joint ``j`` and its free parent link."""

    def gram(self, joint_id: int, unit: bool = True) -> Any:
        """The lifted ``Q = q q^T`` (4 x 4) of joint ``joint_id``'s link, ``None`` if it has
        none; ``unit`` adds ``trace(Q) = 1`` (Eq. 5.23c) once."""

    def link_quaternion(self, joint: RevoluteJoint) -> Any:
        """The quaternion of joint ``j``'s link, ``None`` if nothing needs it."""

    def rotate(self, Q: Any, v: NDArray[np.float64]) -> Any:
        """``R(q) v`` (Eq. 5.24) from the lifted ``Q``."""

    def constant(self, value: Any) -> Any:
        """An expression of a numeric vector (expressions pass through)."""

    def equal(self, lhs: Any, rhs: Any) -> None:
        """Impose ``lhs == rhs``."""


class KinematicTree:
    """The walk of Eq. (5.23)-(5.26) over the free joints on the paths to the chains' tips.

    Parameters
    ----------
    chains : sequence of KinematicChain
        Chains of one pinocchio model (:func:`cwslib.ik.kinematic_chain`); shared joints are
        written once.
    backend : KinematicsBackend
    free : sequence of str, optional
        Joints that are variables (default: all); the others stay at ``reference``.
    reference : array_like, optional
        Pinocchio configuration of the fixed joints (default: the neutral one).
    axis_cuts : bool
        Add the joint-axis equalities.
    tip_shortcut : bool
        For a tip on its last joint's axis write ``R(q_P) z t`` (no quaternion of the last
        link).

    Attributes
    ----------
    tips : list
        The tip points (backend expressions), one per chain.
    """

    def __init__(self, chains: Sequence[KinematicChain], backend: KinematicsBackend,
                 free: Sequence[str] | None = None, reference: ArrayLike | None = None,
                 axis_cuts: bool = False, tip_shortcut: bool = False) -> None:
        self.model = model = chains[0].model
        self.backend = backend
        self.joints: dict[int, RevoluteJoint] = {}
        for ch in chains:
            for j in ch.joints:
                self.joints[j.joint_id] = j
        self.free = ({j.name for j in self.joints.values()} if free is None else set(free))
        q_ref = pin.neutral(model) if reference is None else np.asarray(reference, dtype=float)
        self._data = model.createData()
        pin.forwardKinematics(model, self._data, q_ref)
        self.axis_cuts, self.tip_shortcut = axis_cuts, tip_shortcut
        self._quat: dict[int, Any] = {}  # free links' quaternions
        self._pos: dict[int, Any] = {}
        for jid in sorted(self.joints):
            if self.joints[jid].name in self.free:
                self._add_joint(self.joints[jid])
        self.tips = [self._tip(ch) for ch in chains]

    def is_variable(self, joint_id: int) -> bool:
        """Whether joint ``joint_id``'s link pose is a variable of the program (a free joint)."""
        return int(joint_id) in self._quat

    def link_position(self, joint_id: int) -> Any:
        """The position (backend expression) of a variable link's joint origin."""
        return self._pos[int(joint_id)]

    def _placement(self, jid: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Quaternion and origin of a link at the reference configuration."""
        M = self._data.oMi[jid]
        return quaternion_from_matrix(M.rotation), np.array(M.translation)

    def _add_joint(self, j: RevoluteJoint) -> None:
        b = self.backend
        cs = b.half_angles(j)
        b.unit_circle(j, cs)  # Eq. (5.26a)
        b.bounds(j, cs, half_angle_bounds(j))  # Eq. (5.26b)
        Rz, G = child_quaternion_maps(j)
        parent = int(self.model.parents[j.joint_id])
        if parent in self._quat:
            X = b.products(j, self._quat[parent], cs)  # q_P cs^T, Eq. (5.23b)
            q_child = Rz @ X[:, 0] + G @ X[:, 1]
            p = b.constant(self._pos[parent]) + b.rotate(b.gram(parent), j.translation)
        else:
            qP, pP = self._placement(parent)
            q_child = np.column_stack([Rz @ qP, G @ qP]) @ cs
            p = pP + rotation_matrix(qP) @ j.translation  # Eq. (5.23a)
        if self.axis_cuts:
            self._axis_cut(j, parent)
        q = b.link_quaternion(j)
        if q is not None:
            b.equal(q, q_child)
        self._quat[j.joint_id], self._pos[j.joint_id] = q, p

    def _axis_cut(self, j: RevoluteJoint, parent: int) -> None:
        """Joint ``j``'s world axis from its parent link, ``R(q_P) z a``, equals the one from
        its own link, ``R(q_j) a`` (the child frame turns about ``a``)."""
        b = self.backend
        Qc = b.gram(j.joint_id, unit=False)
        if Qc is None:
            return
        v = j.rotation @ j.axis
        if parent in self._quat:
            world_p = b.rotate(b.gram(parent, unit=False), v)
        else:
            world_p = b.constant(rotation_matrix(self._placement(parent)[0]) @ v)
        b.equal(b.rotate(Qc, j.axis), world_p)

    def _tip(self, chain: KinematicChain) -> Any:
        b = self.backend
        last = chain.joints[-1]
        jid = last.joint_id
        if jid not in self._quat:
            M = self._data.oMi[jid]
            return b.constant(M.rotation @ chain.tip + M.translation)
        if self.tip_shortcut and tip_on_axis(chain):  # R(q_j) t = R(q_P) z t
            parent = int(self.model.parents[jid])
            v = last.rotation @ chain.tip
            if parent in self._quat:
                return b.constant(self._pos[jid]) + b.rotate(b.gram(parent), v)
            qP, _ = self._placement(parent)
            return b.constant(self._pos[jid] + rotation_matrix(qP) @ v)
        return b.constant(self._pos[jid]) + b.rotate(b.gram(jid), chain.tip)


class TipRobot(Protocol):
    """A model with contact tip frames (e.g. :class:`cwslib.grasp_arm.model.ArmHand`)."""

    model: pin.Model
    tips: Sequence[str]
    tip_points: Any


class _BMIBackend:
    """:class:`KinematicsBackend` on a :class:`cwslib.bmi.BMIProblem` (cvxpy)."""

    def __init__(self, prob: BMIProblem, reference: NDArray[np.float64],
                 joint_trust: float | None) -> None:
        self.prob, self.reference, self.joint_trust = prob, reference, joint_trust
        self.cs: dict[str, cp.Variable] = {}
        self.quat: dict[int, cp.Variable] = {}
        self._Q: dict[int, cp.Expression] = {}
        self._unit: set[int] = set()
        self.constraints: list[cp.Constraint] = []

    def half_angles(self, joint: RevoluteJoint) -> cp.Variable:
        cs = self.prob.variable(f"cs[{joint.name}]", 2)
        self.cs[joint.name] = cs
        return cs

    def unit_circle(self, joint: RevoluteJoint, cs: cp.Variable) -> None:
        self.constraints.append(cp.sum(self.prob.product(cs, cs)) == 1)

    def bounds(self, joint: RevoluteJoint, cs: cp.Variable, bounds: HalfAngleBounds) -> None:
        lo, hi, nvec, b = bounds
        self.constraints += [cs >= lo, cs <= hi, nvec @ cs >= b]
        th = float(self.reference[joint.idx_q])
        if self.joint_trust is not None:
            self.constraints.append(
                cp.norm(cs - [np.cos(th / 2), np.sin(th / 2)], 2) <= self.joint_trust)

    def products(self, joint: RevoluteJoint, parent_quaternion: Any, cs: Any) -> cp.Expression:
        return self.prob.bilinear(parent_quaternion, cs)

    def gram(self, joint_id: int, unit: bool = True) -> cp.Expression:
        if joint_id not in self._Q:
            q = self.quat[joint_id]
            self._Q[joint_id] = self.prob.bilinear(q, q)
        if unit and joint_id not in self._unit:
            self._unit.add(joint_id)
            self.constraints.append(cp.trace(self._Q[joint_id]) == 1)  # Eq. (5.23c)
        return self._Q[joint_id]

    def link_quaternion(self, joint: RevoluteJoint) -> cp.Variable:
        q = self.prob.variable(f"q[{joint.name}]", 4)
        self.quat[joint.joint_id] = q
        return q

    def rotate(self, Q: cp.Expression, v: NDArray[np.float64]) -> cp.Expression:
        F = rotation_forms(v)  # (3, 4, 4): (R(q) v)_a = q^T F_a q
        return cp.hstack([cp.sum(cp.multiply(F[a], Q)) for a in range(3)])

    def constant(self, value: Any) -> Any:
        return value

    def equal(self, lhs: Any, rhs: Any) -> None:
        self.constraints.append(lhs == rhs)


class TreeKinematics:
    """The kinematics of the free joints on the paths to a robot's tips, in a BMIProblem.

    The contact step of the arm grasp (Sec. 5.3.4-5.3.5) adds the robot's kinematics to the
    certificate BMI of :func:`cwslib.grasp.certificate_bmi.build_certificate_bmi`: the
    :class:`KinematicTree` of the chains to the tip frames with cvxpy variables ``cs_j`` and
    ``q_j`` and the lifted products of :class:`cwslib.bmi.BMIProblem` (one lifted block per
    link with free children, Eq. A.21).

    Parameters
    ----------
    prob : BMIProblem
    robot : TipRobot
        Its ``model``, tip frames ``tips`` and points ``tip_points`` (in those frames).
    free : sequence of str
        Joints that are BMI variables; the others stay at ``reference``.
    reference : array_like
        Pinocchio configuration: the fixed joints' angles and the trust-region centre.
    joint_trust : float, optional
        ``|cs_j - cs_j^ref|_2 <= joint_trust`` per free joint (half-angle space).

    Attributes
    ----------
    tips : list of cvxpy Expression
        World positions of the tip points (affine in the BMI variables).
    cs : dict of str to cvxpy Variable
        The half-angle pairs of the free joints.
    """

    def __init__(self, prob: BMIProblem, robot: TipRobot, free: Sequence[str],
                 reference: ArrayLike, joint_trust: float | None = None) -> None:
        self.prob, self.robot = prob, robot
        self.reference = np.asarray(reference, dtype=float).copy()
        chains = [kinematic_chain(robot.model, f, pt)
                  for f, pt in zip(robot.tips, robot.tip_points, strict=True)]
        backend = _BMIBackend(prob, self.reference, joint_trust)
        tree = KinematicTree(chains, backend, free, self.reference)
        self.free = tree.free
        self.joints = tree.joints
        self.cs = backend.cs
        self.constraints = backend.constraints
        self.tips = [t if isinstance(t, cp.Expression) else cp.Constant(t) for t in tree.tips]
        prob.add_constraints(self.constraints)
        self._tree, self._backend = tree, backend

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
