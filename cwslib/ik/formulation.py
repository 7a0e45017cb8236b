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
* the half-angle bounds of Eq. (5.26b) (:func:`half_angle_bounds`);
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
with the target as its parameter: assembled once, re-solved per target.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.ik.chain import KinematicChain, RevoluteJoint
from cwslib.ik.lifted import BlockSDP
from cwslib.ik.quaternion import quaternion_from_matrix, right_matrix, rotation_forms

__all__ = ["IKFormulation", "half_angle_bounds"]

Rows = NDArray[np.float64]  # linear forms over the block entries, constant last


def half_angle_bounds(joint: RevoluteJoint) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                       NDArray[np.float64], float]:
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


def _tip_on_axis(chain: KinematicChain) -> bool:
    return bool(np.linalg.norm(np.cross(chain.tip, chain.joints[-1].axis)) < 1e-12)


class IKFormulation:
    """The lifted IK BMI of a chain (Eq. 5.23-5.26), assembled once.

    Parameters
    ----------
    chain : KinematicChain
    box, chord : bool
        Which half-angle bounds of :func:`half_angle_bounds` to impose.
    axis_cuts : bool
        Add the joint-axis equalities (see the module docstring).

    Attributes
    ----------
    sdp : BlockSDP
        The relaxation; its parameter is the target (``set_target``). Solve it with
        ``cwslib.bmi.solve_bmi(form.sdp, ...)`` (Algorithm 4).
    """

    def __init__(self, chain: KinematicChain, box: bool = True, chord: bool = True,
                 axis_cuts: bool = False) -> None:
        self.chain = chain
        self.axis_cuts = axis_cuts
        labels = []
        for i, j in enumerate(chain.joints):
            quat = [] if i == 0 else [f"q{i}[{a}]" for a in range(4)]
            labels.append([*quat, f"c[{j.name}]", f"s[{j.name}]"])
        self._tip_block = not _tip_on_axis(chain)
        if self._tip_block:
            labels.append([f"q{chain.dof}[{a}]" for a in range(4)])
        self.sdp = BlockSDP(labels, num_parameters=3)
        self._unit: set[int] = set()
        self._build(box, chord)

    # ------------------------------------------------------------------ pieces
    def _cs(self, i: int) -> Rows:
        """``(c_i, s_i)`` of joint ``i`` as two linear forms."""
        off = 0 if i == 0 else 4
        return np.array([self.sdp.x(i, off), self.sdp.x(i, off + 1)])

    def _rotate(self, k: int, v: NDArray) -> Rows:
        """``R(q) v`` (Eq. 5.24) for the quaternion ``q`` = first four entries of block ``k``,
        linear in its lifted ``Q``; adds ``trace(Q) = 1`` (Eq. 5.23c) once per block."""
        Q = self.sdp.lifted(k)[:4, :4]
        if k not in self._unit:
            self._unit.add(k)
            self.sdp.add_eq(np.trace(Q) - self.sdp.constant(1.0))
        return np.einsum("ajk,jkr->ar", rotation_forms(v), Q)

    def _child(self, i: int, joint: RevoluteJoint) -> Rows:
        """``q_{i+1} = q_i ⊗ z ⊗ (c + s a)`` (Eq. 5.23b) as four linear forms."""
        Rz = right_matrix(quaternion_from_matrix(joint.rotation))
        G = right_matrix(np.concatenate([[0.0], joint.axis])) @ Rz
        if i == 0:  # the base is fixed: q_0 = 1
            q0 = np.array([1.0, 0.0, 0.0, 0.0])
            return np.outer(Rz @ q0, self._cs(0)[0]) + np.outer(G @ q0, self._cs(0)[1])
        X = self.sdp.lifted(i)
        return Rz @ X[:4, 4] + G @ X[:4, 5]

    def _limits(self, i: int, joint: RevoluteJoint, box: bool, chord: bool) -> None:
        """``trace(Theta_i) = 1`` (Eq. 5.26a) and the half-angle bounds (Eq. 5.26b)."""
        cs = self._cs(i)
        lo, hi, nvec, b = half_angle_bounds(joint)
        self.sdp.add_eq(np.trace(self._theta(i)) - self.sdp.constant(1.0))
        if box:
            self.sdp.add_ge(cs - self.sdp.constant(lo))
            self.sdp.add_ge(self.sdp.constant(hi) - cs)
        if chord:
            self.sdp.add_ge(nvec @ cs - self.sdp.constant(b))

    def _theta(self, i: int) -> Rows:
        off = 0 if i == 0 else 4
        return self.sdp.lifted(i)[off:off + 2, off:off + 2]

    def _axis_cut(self, i: int, joint: RevoluteJoint) -> None:
        """The world axis of joint ``i`` from the parent block, ``R(q_i) z a``, equals the one
        from the child block, ``R(q_{i+1}) a`` (the child frame turns about ``a``)."""
        n = self.chain.dof
        child = i + 1 if i + 1 < n else (n if self._tip_block else None)
        if child is None:
            return
        Qc = self.sdp.lifted(child)[:4, :4]
        world_c = np.einsum("ajk,jkr->ar", rotation_forms(joint.axis), Qc)
        if i == 0:
            world_p = self.sdp.constant(joint.rotation @ joint.axis)
        else:
            Qp = self.sdp.lifted(i)[:4, :4]
            world_p = np.einsum("ajk,jkr->ar", rotation_forms(joint.rotation @ joint.axis), Qp)
        self.sdp.add_eq(world_c - world_p)

    def _build(self, box: bool, chord: bool) -> None:
        sdp, chain = self.sdp, self.chain
        p = sdp.constant(np.zeros(3))
        for i, joint in enumerate(chain.joints):
            self._limits(i, joint, box, chord)
            if i == 0:
                p = p + sdp.constant(joint.translation)  # the base link does not move
            else:
                p = p + self._rotate(i, joint.translation)  # Eq. (5.23a)
            q_next = self._child(i, joint)
            if self.axis_cuts:
                self._axis_cut(i, joint)
            if i + 1 < chain.dof:
                sdp.add_eq(np.array([sdp.x(i + 1, a) for a in range(4)]) - q_next)
        n = chain.dof
        if self._tip_block:
            sdp.add_eq(np.array([sdp.x(n, a) for a in range(4)]) - q_next)
            p = p + self._rotate(n, chain.tip)
        else:  # the tip is on the last axis: R(q_n) tip = R(q_{n-1}) z tip
            last = chain.joints[-1]
            if n == 1:
                p = p + sdp.constant(last.rotation @ chain.tip)
            else:
                p = p + self._rotate(n - 1, last.rotation @ chain.tip)
        self.end_effector = p
        sdp.add_eq(p, parameter_map=np.eye(3))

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
