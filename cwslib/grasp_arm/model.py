"""The UR5 arm with the Allegro hand on its flange, composed as one pinocchio model (Sec. 5.3.5).

The thesis grasps a cylinder with an ABB IRB140 arm and a Robotiq hand (Fig. 5-21, 5-22); here
the arm is the UR5 and the hand the Allegro right hand of example-robot-data, joined by
``pinocchio.appendModel`` at the arm's flange frame with a fixed mounting transform.
:class:`ArmHand` holds the composed model, the fingertip frames used as contacts (with the
fingertip sphere radius: the Allegro tips are spheres of radius 0.012 m in the URDF), the arm
and hand joint names, and :meth:`ArmHand.fingertip_centres` (pinocchio forward kinematics).

The robot is placed so that, at a given arm posture, the object frame (cylinder centre at the
origin, axis z) sits at a given offset from the palm (:func:`place_in_object_frame`): every
position of the grasp pipeline is then in the object frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.ik.chain import KinematicsError
from cwslib.ik.models import place_base, placement

__all__ = ["ArmHand", "compose_arm_hand", "place_in_object_frame", "revolute_joint_names"]

_REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")


def revolute_joint_names(model: pin.Model) -> list[str]:
    """Names of the model's joints, checking each is a bounded revolute joint.

    Raises
    ------
    KinematicsError
        A joint that is not revolute (e.g. prismatic), key: its name.
    """
    names = []
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        if kind not in _REVOLUTE:
            what = "prismatic" if kind.startswith("JointModelP") else kind
            raise KinematicsError(model.names[j], f"joint {model.names[j]!r} is {what}; the "
                                  "maximal-coordinate kinematics (Eq. 5.23) takes bounded "
                                  "revolute joints only")
        names.append(model.names[j])
    return names


@dataclass(frozen=True)
class ArmHand:
    """The composed arm + hand model and its contact fingertips.

    Attributes
    ----------
    model : pinocchio.Model
        Fixed-base model, arm joints first, then the hand's.
    arm_joints, hand_joints : tuple of str
        Joint names of each part (in the composed model).
    tips : tuple of str
        Fingertip frame names (contacts, in order).
    tip_points : ndarray, shape (n, 3)
        Fingertip sphere centres in their frames.
    tip_radius : float
        Fingertip sphere radius (m).
    palm : str
        Palm frame name.
    base : pinocchio.SE3
        Placement of the arm's base in the world (the object frame once placed).
    """

    model: pin.Model
    arm_joints: tuple[str, ...]
    hand_joints: tuple[str, ...]
    tips: tuple[str, ...]
    tip_points: NDArray[np.float64]
    tip_radius: float
    palm: str
    base: pin.SE3 = pin.SE3.Identity()

    @property
    def joints(self) -> tuple[str, ...]:
        """All joint names in pinocchio's order."""
        return tuple(self.model.names[j] for j in range(1, self.model.njoints))

    def idx_q(self, name: str) -> int:
        """Index of joint ``name`` in the configuration vector."""
        return int(self.model.joints[self.model.getJointId(name)].idx_q)

    def configuration(self, angles: dict[str, float] | None = None,
                      base: ArrayLike | None = None) -> NDArray[np.float64]:
        """``q`` with the given joint angles (the others from ``base``, default neutral)."""
        q = pin.neutral(self.model) if base is None else np.array(base, dtype=float)
        for k, v in (angles or {}).items():
            q[self.idx_q(k)] = v
        return q

    def frame_placement(self, q: ArrayLike, frame: str) -> pin.SE3:
        """World placement of ``frame`` at ``q`` (pinocchio forward kinematics)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        return pin.SE3(data.oMf[self.model.getFrameId(frame)])

    def fingertip_centres(self, q: ArrayLike) -> NDArray[np.float64]:
        """World positions of the fingertip sphere centres at ``q``, shape (n, 3)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        out = []
        for f, pt in zip(self.tips, self.tip_points, strict=True):
            M = data.oMf[self.model.getFrameId(f)]
            out.append(M.rotation @ pt + M.translation)
        return np.array(out)

    def skeleton(self, q: ArrayLike) -> list[tuple[str, NDArray[np.float64], NDArray[np.float64]]]:
        """Line segments of the posture ``q`` for drawing: ``(part, start, end)`` from each
        joint's parent joint origin to its own, and from the last joints to the fingertips
        (``part`` is ``"arm"`` or ``"hand"``)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        hand = set(self.hand_joints)
        out = []
        for j in range(1, self.model.njoints):
            parent = int(self.model.parents[j])
            a = self.base.translation if parent == 0 else data.oMi[parent].translation
            part = "hand" if self.model.names[j] in hand else "arm"
            out.append((part, np.array(a), np.array(data.oMi[j].translation)))
        for f, pt in zip(self.tips, self.tip_points, strict=True):
            fr = self.model.frames[self.model.getFrameId(f)]
            M = data.oMf[self.model.getFrameId(f)]
            out.append(("hand", np.array(data.oMi[fr.parentJoint].translation),
                        M.rotation @ pt + M.translation))
        return out

    def within_limits(self, q: ArrayLike, tol: float = 1e-9) -> float:
        """Largest joint-limit violation at ``q`` (0 inside)."""
        q = np.asarray(q, dtype=float)
        lo, hi = self.model.lowerPositionLimit, self.model.upperPositionLimit
        return float(max(0.0, np.max(lo - q), np.max(q - hi)))


def _check_frame(model: pin.Model, frame: str, key: str) -> None:
    if not model.existFrame(frame):
        some = ", ".join(f.name for f in list(model.frames)[:10])
        raise KinematicsError(key, f"{key}: unknown frame {frame!r} (the model has: {some}, ...)")


def compose_arm_hand(arm: pin.Model, hand: pin.Model, flange: str, mount: pin.SE3,
                     tips: Sequence[str], tip_points: ArrayLike, tip_radius: float,
                     palm: str) -> ArmHand:
    """Mount ``hand`` on ``arm`` at frame ``flange`` (``mount``: hand base in the flange frame).

    Parameters
    ----------
    arm, hand : pinocchio.Model
        Fixed-base models with revolute joints only.
    flange : str
        Arm frame carrying the hand.
    mount : pinocchio.SE3
    tips : sequence of str
        Hand frames of the contact fingertips.
    tip_points : array_like, shape (n, 3)
        Fingertip sphere centres in those frames.
    tip_radius : float
    palm : str
        Hand frame of the palm.

    Raises
    ------
    KinematicsError
        Unknown frame (key ``flange``, ``tips[i]`` or ``palm``) or a joint that is not revolute
        (key: the joint name).
    """
    _check_frame(arm, flange, "flange")
    for i, t in enumerate(tips):
        _check_frame(hand, t, f"tips[{i}]")
    _check_frame(hand, palm, "palm")
    arm_names, hand_names = revolute_joint_names(arm), revolute_joint_names(hand)
    pts = np.asarray(tip_points, dtype=float).reshape(len(tips), 3)
    model = pin.appendModel(arm, hand, arm.getFrameId(flange), mount)
    return ArmHand(model, tuple(arm_names), tuple(hand_names), tuple(tips), pts,
                   float(tip_radius), palm)


def place_in_object_frame(robot: ArmHand, q: ArrayLike, offset: ArrayLike,
                          axis_in_palm: ArrayLike) -> ArmHand:
    """The same robot with its base moved so that, at posture ``q``, the object frame is at the
    world origin: the object centre at ``palm + offset`` (``offset`` in the palm frame) and the
    object's z axis along ``axis_in_palm`` (a palm-frame direction).

    Returns
    -------
    ArmHand
        With the placed model (positions of its forward kinematics are in the object frame).
    """
    palm = robot.frame_placement(q, robot.palm)
    z = np.asarray(axis_in_palm, dtype=float)
    z = z / np.linalg.norm(z)
    x = np.cross(z, [1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.cross(z, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    R_po = np.column_stack([x, np.cross(z, x), z])  # object axes in the palm frame
    world_obj = palm * pin.SE3(R_po, np.asarray(offset, dtype=float).reshape(3))
    base = world_obj.inverse()  # old world in the object frame
    rpy = pin.rpy.matrixToRpy(base.rotation)
    model = place_base(robot.model, base.translation, rpy)
    assert np.allclose(placement(base.translation, rpy).rotation, base.rotation, atol=1e-9)
    return ArmHand(model, robot.arm_joints, robot.hand_joints, robot.tips, robot.tip_points,
                   robot.tip_radius, robot.palm, base * robot.base)
