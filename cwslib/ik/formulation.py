"""Inverse kinematics in maximal coordinates as a BMI (thesis Sec. 5.2.2, Eq. 5.23-5.26).

Per link ``i`` a unit quaternion ``q_i`` and a position ``p_i``; per revolute joint the
half-angle pair ``(c_i, s_i) = (cos theta_i/2, sin theta_i/2)``. With the fixed axis frame
``(z_{i-1,i}, p_{i-1,i})`` of :class:`cwslib.ik.chain.RevoluteJoint` and the axis ``a_i``:

* ``p_i = R(q_{i-1}) p_{i-1,i} + p_{i-1}`` (Eq. 5.23a), linear in ``Q_{i-1} = q_{i-1} q_{i-1}^T``
  (:func:`cwslib.ik.quaternion.rotation_forms`);
* ``q_i = q_{i-1} ⊗ z_{i-1,i} ⊗ (c_i + s_i a_i)`` (Eq. 5.23b, 5.25), linear in the lifted
  products ``q_{i-1} c_i`` and ``q_{i-1} s_i``;
* ``trace(Q_{i-1}) = 1`` (Eq. 5.23c) and ``c_i^2 + s_i^2 = 1`` (Eq. 5.26a), i.e.
  ``trace(Theta_i) = 1``;
* the half-angle bounds of Eq. (5.26b) (:func:`cwslib.ik.kinematics.half_angle_bounds`);
* optionally (``axis_cuts``, not in the thesis code) the joint-axis equalities
  ``R(q_{i-1}) z_{i-1,i} a_i = R(q_i) a_i``: joint ``i``'s axis in the world seen from both
  links it joins. They hold at every posture and are linear in the lifted ``Q`` of two
  consecutive blocks, which Eq. 5.23 ties only through ``q``; without them the relaxation
  lets a lifted ``Q`` with a short ``q`` point its link anywhere, so it reaches as far as the
  sum of the link lengths and certifies nothing near the true reach boundary.

The variables that multiply each other are ``(q_{i-1}, c_i, s_i)`` of one joint, so the lifted
problem (Eq. A.21) has one block per joint: ``M = [[Quat, QuatTheta, q], [., Theta, cs],
[., ., 1]]``, 7 x 7 (the thesis code's 6 x 6 lifted matrix plus the row of Eq. A.21); the
first joint, whose parent is the fixed base, has only ``(c_1, s_1)``. The end-effector point
needs one more 5 x 5 block for the last link's quaternion unless it lies on the last joint's
axis. Everything is linear in the block entries, so the problem is a :class:`BlockSDP`
with the target as its parameter: assembled once, re-solved per target. The relations are
written by the one walk of :class:`cwslib.ik.kinematics.KinematicTree` (shared with the arm
grasp's :class:`cwslib.ik.kinematics.TreeKinematics`); this module places its variables in the
per-joint blocks (a chain: every link but the tip has one child).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.ik.chain import KinematicChain, RevoluteJoint
from cwslib.ik.kinematics import HalfAngleBounds, KinematicTree, tip_on_axis
from cwslib.ik.lifted import BlockSDP
from cwslib.ik.quaternion import rotation_forms

__all__ = ["IKFormulation"]

Rows = NDArray[np.float64]  # linear forms over the block entries, constant last


class _BlockBackend:
    """:class:`cwslib.ik.kinematics.KinematicsBackend` on the blocks of a chain's BlockSDP.

    Block ``i`` holds ``(q_{i-1}, c_i, s_i)`` (the first joint's only ``(c_1, s_1)``), block
    ``n`` (when the tip is off the last axis) the last link's quaternion: the quaternion of
    joint ``i``'s link is the first four entries of block ``i + 1``.
    """

    def __init__(self, sdp: BlockSDP, chain: KinematicChain, tip_block: bool, box: bool,
                 chord: bool) -> None:
        self.sdp, self.box, self.chord = sdp, box, chord
        self._index = {j.joint_id: i for i, j in enumerate(chain.joints)}
        self._blocks = chain.dof + (1 if tip_block else 0)
        self._unit: set[int] = set()

    def _off(self, i: int) -> int:
        return 0 if i == 0 else 4

    def _link_block(self, joint_id: int) -> int | None:
        k = self._index[joint_id] + 1
        return k if k < self._blocks else None

    def half_angles(self, joint: RevoluteJoint) -> Rows:
        i = self._index[joint.joint_id]
        off = self._off(i)
        return np.array([self.sdp.x(i, off), self.sdp.x(i, off + 1)])

    def unit_circle(self, joint: RevoluteJoint, cs: Rows) -> None:
        i = self._index[joint.joint_id]
        off = self._off(i)
        theta = self.sdp.lifted(i)[off:off + 2, off:off + 2]
        self.sdp.add_eq(np.trace(theta) - self.sdp.constant(1.0))

    def bounds(self, joint: RevoluteJoint, cs: Rows, bounds: HalfAngleBounds) -> None:
        lo, hi, nvec, b = bounds
        if self.box:
            self.sdp.add_ge(cs - self.sdp.constant(lo))
            self.sdp.add_ge(self.sdp.constant(hi) - cs)
        if self.chord:
            self.sdp.add_ge(nvec @ cs - self.sdp.constant(b))

    def products(self, joint: RevoluteJoint, parent_quaternion: Any, cs: Rows) -> Rows:
        return self.sdp.lifted(self._index[joint.joint_id])[:4, 4:6]

    def gram(self, joint_id: int, unit: bool = True) -> Rows | None:
        k = self._link_block(joint_id)
        if k is None:
            return None
        Q = self.sdp.lifted(k)[:4, :4]
        if unit and k not in self._unit:
            self._unit.add(k)
            self.sdp.add_eq(np.trace(Q) - self.sdp.constant(1.0))  # Eq. (5.23c)
        return Q

    def link_quaternion(self, joint: RevoluteJoint) -> Rows | None:
        k = self._link_block(joint.joint_id)
        return None if k is None else np.array([self.sdp.x(k, a) for a in range(4)])

    def rotate(self, Q: Rows, v: NDArray[np.float64]) -> Rows:
        return np.einsum("ajk,jkr->ar", rotation_forms(v), Q)

    def constant(self, value: Any) -> Rows:
        value = np.asarray(value, dtype=float)
        return self.sdp.constant(value) if value.ndim == 1 else value

    def equal(self, lhs: Rows, rhs: Rows) -> None:
        self.sdp.add_eq(lhs - self.constant(rhs))


class IKFormulation:
    """The lifted IK BMI of a chain (Eq. 5.23-5.26), assembled once.

    Parameters
    ----------
    chain : KinematicChain
    box, chord : bool
        Which half-angle bounds of :func:`cwslib.ik.kinematics.half_angle_bounds` to impose.
    axis_cuts : bool
        Add the joint-axis equalities (see the module docstring).

    Attributes
    ----------
    sdp : BlockSDP
        The relaxation; its parameter is the target (``set_target``). Solve it with
        ``cwslib.bmi.solve_bmi(form.sdp, ...)`` (Algorithm 4).
    end_effector : ndarray
        The end-effector point as three linear forms over the block entries.
    """

    def __init__(self, chain: KinematicChain, box: bool = True, chord: bool = True,
                 axis_cuts: bool = False) -> None:
        self.chain = chain
        self.axis_cuts = axis_cuts
        labels = []
        for i, j in enumerate(chain.joints):
            quat = [] if i == 0 else [f"q{i}[{a}]" for a in range(4)]
            labels.append([*quat, f"c[{j.name}]", f"s[{j.name}]"])
        self._tip_block = not tip_on_axis(chain)
        if self._tip_block:
            labels.append([f"q{chain.dof}[{a}]" for a in range(4)])
        self.sdp = BlockSDP(labels, num_parameters=3)
        backend = _BlockBackend(self.sdp, chain, self._tip_block, box, chord)
        tree = KinematicTree([chain], backend, axis_cuts=axis_cuts, tip_shortcut=True)
        self.end_effector = tree.tips[0]
        self.sdp.add_eq(self.end_effector, parameter_map=np.eye(3))

    # ------------------------------------------------------------------ use
    def set_target(self, target: ArrayLike) -> None:
        """Set the world position the end-effector point must reach."""
        self.sdp.parameter = np.asarray(target, dtype=float).reshape(3).copy()

    def half_angles(self) -> NDArray[np.float64]:
        """``(c_i, s_i)`` per joint (rows) at the current blocks."""
        out = []
        for i in range(self.chain.dof):
            x = self.sdp.components[i].split()[1]
            out.append(x[-2:])
        return np.array(out)

    def angles(self) -> NDArray[np.float64]:
        """Joint angles ``2 atan2(s, c)`` (the thesis code's ``2 asin(s / sqrt(s^2 + c^2))``
        with its branch fix), each wrapped into its limits."""
        return np.array([j.wrap(2.0 * np.arctan2(s, c))
                         for j, (c, s) in zip(self.chain.joints, self.half_angles(),
                                              strict=True)])
