"""Pinocchio models for the IK experiments: a URDF with a placed base, or a joint list.

:func:`place_base` moves a fixed-base model (e.g. the UR5 of example-robot-data) to a base
placement in the world; :func:`serial_model` builds a revolute chain from published joint
offsets, axes and limits (e.g. the ABB IRB140 of the thesis, Sec. 5.3.5, whose URDF is not in
example-robot-data) with an end-effector frame on the last joint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cwslib.ik.chain import KinematicsError
from cwslib.settings import require

__all__ = ["JointSpec", "place_base", "placement", "serial_model"]


def placement(xyz: ArrayLike = (0.0, 0.0, 0.0), rpy: ArrayLike = (0.0, 0.0, 0.0)) -> pin.SE3:
    """The rigid transform of a URDF ``<origin xyz rpy>``."""
    R = pin.rpy.rpyToMatrix(*np.asarray(rpy, dtype=float))
    return pin.SE3(R, np.asarray(xyz, dtype=float).reshape(3))


def place_base(model: pin.Model, xyz: ArrayLike = (0.0, 0.0, 0.0),
               rpy: ArrayLike = (0.0, 0.0, 0.0)) -> pin.Model:
    """A copy of a fixed-base ``model`` whose base sits at ``placement(xyz, rpy)`` in the world
    (the placements of the joints and frames on the universe are premultiplied)."""
    base = placement(xyz, rpy)
    out = pin.Model(model)
    for j in range(1, out.njoints):
        if out.parents[j] == 0:
            out.jointPlacements[j] = base * out.jointPlacements[j]
    for f in out.frames:
        if f.parentJoint == 0 and f.name != "universe":
            f.placement = base * f.placement
    return out


@dataclass(frozen=True)
class JointSpec:
    """A revolute joint of a serial chain, as a URDF ``<joint>``: origin in the parent link,
    axis in the joint frame, limits in rad."""

    name: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    lower: float = -np.pi
    upper: float = np.pi
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        require([("xyz", lambda: len(self.xyz) == 3, "an [x, y, z]"),
                 ("axis", lambda: len(self.axis) == 3 and any(self.axis), "a nonzero [x, y, z]"),
                 ("rpy", lambda: len(self.rpy) == 3, "a [roll, pitch, yaw]"),
                 ("upper", self.lower <= self.upper, f"{self.upper} < lower {self.lower}")])


def serial_model(joints: Sequence[JointSpec], base_xyz: ArrayLike = (0.0, 0.0, 0.0),
                 base_rpy: ArrayLike = (0.0, 0.0, 0.0), tip_frame: str = "flange",
                 tip_xyz: ArrayLike = (0.0, 0.0, 0.0)) -> pin.Model:
    """A pinocchio model of a serial revolute chain (kinematics only, unit masses).

    Parameters
    ----------
    joints : sequence of JointSpec
        From the base outwards; each origin is in the previous joint's frame.
    base_xyz, base_rpy : array_like
        Placement of the first joint's parent (the base) in the world.
    tip_frame : str
        Name of a frame fixed to the last joint at ``tip_xyz``.

    Raises
    ------
    KinematicsError
        A zero axis or a lower limit above the upper one (key: the joint name).
    """
    model = pin.Model()
    parent = 0
    base = placement(base_xyz, base_rpy)
    for k, j in enumerate(joints):
        axis = np.asarray(j.axis, dtype=float)
        if np.linalg.norm(axis) < 1e-12:
            raise KinematicsError(j.name, f"joint {j.name!r}: zero axis")
        if j.lower > j.upper:
            raise KinematicsError(j.name, f"joint {j.name!r}: lower {j.lower} > upper {j.upper}")
        M = placement(j.xyz, j.rpy)
        if k == 0:
            M = base * M
        jm = pin.JointModelRevoluteUnaligned(axis / np.linalg.norm(axis))
        parent = model.addJoint(parent, jm, M, j.name, np.array([100.0]), np.array([10.0]),
                                np.array([j.lower]), np.array([j.upper]))
        model.appendBodyToJoint(parent, pin.Inertia.FromSphere(1.0, 0.05), pin.SE3.Identity())
        jf = model.addJointFrame(parent, -1)
        model.addBodyFrame(f"{j.name}_link", parent, pin.SE3.Identity(), jf)
    if parent == 0:
        raise KinematicsError("joints", "a serial chain needs at least one joint")
    model.addFrame(pin.Frame(tip_frame, parent, int(model.getFrameId(f"{joints[-1].name}_link")),
                             placement(tip_xyz), pin.FrameType.OP_FRAME))
    return model
