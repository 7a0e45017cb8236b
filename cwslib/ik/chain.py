"""The serial chain from a fixed base to an end-effector point, read off a pinocchio model.

The maximal-coordinate kinematics of Sec. 5.2.2 (Fig. 5-24, Eq. 5.23) needs, per revolute
joint ``i`` on the path from the base to the end-effector frame, the fixed transform of its axis
frame in the parent link frame (pinocchio's ``jointPlacements[i]``: rotation ``z_{i-1,i}`` and
translation ``p_{i-1,i}``), the axis direction in the axis frame and the joint limits
``[theta_lo, theta_hi]`` of Eq. (5.26b). :func:`kinematic_chain` collects them from any
pinocchio model (any URDF); joints off the path (other branches) are ignored. Revolute joints
only: a prismatic or any other joint on the path, or an unknown frame, raises
:class:`KinematicsError` naming it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.errors import CWSError

__all__ = [
    "KinematicChain",
    "KinematicsError",
    "RevoluteJoint",
    "kinematic_chain",
]

_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]),
         "Z": np.array([0.0, 0.0, 1.0])}
_BIG = 1e300  # pinocchio's "no limit" is +-1.8e308


class KinematicsError(CWSError):
    """Bad kinematic input (unknown frame, unsupported joint); ``key`` names the culprit."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        super().__init__(message)


@dataclass(frozen=True)
class RevoluteJoint:
    """A revolute joint of the chain (Fig. 5-24).

    Attributes
    ----------
    name : str
        Pinocchio joint name.
    joint_id : int
        Pinocchio joint index.
    idx_q : int
        First index of the joint in pinocchio's configuration vector.
    unbounded : bool
        Whether pinocchio stores the joint as ``(cos, sin)`` (continuous joint, ``nq = 2``).
    rotation, translation : ndarray
        The axis frame in the parent link frame (``z_{i-1,i}`` as a matrix, ``p_{i-1,i}``).
    axis : ndarray
        Unit rotation axis in the axis frame.
    lower, upper : float
        Joint limits in rad (``-inf``/``inf`` when absent).
    """

    name: str
    joint_id: int
    idx_q: int
    unbounded: bool
    rotation: NDArray[np.float64]
    translation: NDArray[np.float64]
    axis: NDArray[np.float64]
    lower: float
    upper: float

    @property
    def full_turn(self) -> bool:
        """Whether the limits allow a whole turn (then the half angle is taken in
        ``[-pi/2, pi/2]``, which breaks the quaternion sign symmetry)."""
        return self.upper - self.lower >= 2 * np.pi - 1e-9

    def wrap(self, theta: float) -> float:
        """``theta + 2 pi k`` inside the limits when some ``k`` puts it there, else the
        representative closest to them (the rotation is the same)."""
        if not np.isfinite(self.lower) or not np.isfinite(self.upper):
            return float(np.arctan2(np.sin(theta), np.cos(theta)))
        mid = 0.5 * (self.lower + self.upper)
        t = theta + 2 * np.pi * np.round((mid - theta) / (2 * np.pi))
        for cand in (t, t - 2 * np.pi, t + 2 * np.pi):
            if self.lower - 1e-9 <= cand <= self.upper + 1e-9:
                return float(np.clip(cand, self.lower, self.upper))
        return float(t)


@dataclass(frozen=True)
class KinematicChain:
    """Base, revolute joints and end-effector point of a pinocchio model.

    Attributes
    ----------
    model : pinocchio.Model
        The whole model (pinocchio's forward kinematics checks the recovered angles).
    frame : str
        End-effector frame name.
    point : ndarray
        End-effector point in that frame.
    joints : tuple of RevoluteJoint
        The joints from the base to the frame's parent joint, in order.
    tip : ndarray
        The end-effector point in the last joint's frame.
    """

    model: pin.Model
    frame: str
    point: NDArray[np.float64]
    joints: tuple[RevoluteJoint, ...]
    tip: NDArray[np.float64]

    @property
    def dof(self) -> int:
        """Number of joints of the chain."""
        return len(self.joints)

    @property
    def names(self) -> list[str]:
        """Joint names, in chain order."""
        return [j.name for j in self.joints]

    @property
    def lower(self) -> NDArray[np.float64]:
        """Lower joint limits (rad)."""
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> NDArray[np.float64]:
        """Upper joint limits (rad)."""
        return np.array([j.upper for j in self.joints])

    def configuration(self, angles: ArrayLike) -> NDArray[np.float64]:
        """Pinocchio's ``q`` with the chain's joints at ``angles`` (others neutral)."""
        q = pin.neutral(self.model)
        for j, th in zip(self.joints, np.asarray(angles, dtype=float), strict=True):
            if j.unbounded:
                q[j.idx_q : j.idx_q + 2] = np.cos(th), np.sin(th)
            else:
                q[j.idx_q] = th
        return q

    def point_position(self, angles: ArrayLike) -> NDArray[np.float64]:
        """World position of the end-effector point by pinocchio's forward kinematics."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, self.configuration(angles))
        oMf = data.oMf[self.model.getFrameId(self.frame)]
        return oMf.rotation @ self.point + oMf.translation

    def base_position(self) -> NDArray[np.float64]:
        """World position of the first joint's origin."""
        return self.joints[0].translation.copy()

    def max_reach(self) -> float:
        """Upper bound on the distance from the first joint's origin to the end-effector
        point: the sum of the link offsets (no posture reaches farther)."""
        return float(sum(np.linalg.norm(j.translation) for j in self.joints[1:])
                     + np.linalg.norm(self.tip))

    def random_angles(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """Uniform joint angles within the limits (``[-pi, pi]`` where unbounded)."""
        lo = np.where(np.isfinite(self.lower), self.lower, -np.pi)
        hi = np.where(np.isfinite(self.upper), self.upper, np.pi)
        return rng.uniform(lo, hi)


def _joint_axis(jm: pin.JointModel, name: str) -> tuple[NDArray[np.float64], bool]:
    """Unit axis of a revolute joint and whether it is unbounded (``nq = 2``)."""
    kind = jm.shortname()
    if kind in ("JointModelRX", "JointModelRY", "JointModelRZ"):
        return _AXES[kind[-1]].copy(), False
    if kind in ("JointModelRUBX", "JointModelRUBY", "JointModelRUBZ"):
        return _AXES[kind[-1]].copy(), True
    if kind in ("JointModelRevoluteUnaligned", "JointModelRevoluteUnboundedUnaligned"):
        axis = np.asarray(jm.extract().axis, dtype=float)
        return axis / np.linalg.norm(axis), kind.endswith("UnboundedUnaligned")
    if kind.startswith("JointModelP"):
        raise KinematicsError(name, f"joint {name!r} is prismatic ({kind}); the maximal-"
                              "coordinate kinematics (Eq. 5.23) takes revolute joints only")
    raise KinematicsError(name, f"joint {name!r} has type {kind}; the maximal-coordinate "
                          "kinematics (Eq. 5.23) takes revolute joints only")


def _limits(model: pin.Model, jm: pin.JointModel, unbounded: bool) -> tuple[float, float]:
    if unbounded:
        return -np.inf, np.inf
    lo = float(model.lowerPositionLimit[jm.idx_q])
    hi = float(model.upperPositionLimit[jm.idx_q])
    lo = lo if lo > -_BIG else -np.inf
    hi = hi if hi < _BIG else np.inf
    return lo, hi


def kinematic_chain(model: pin.Model, frame: str, point: ArrayLike = (0.0, 0.0, 0.0)
                    ) -> KinematicChain:
    """The revolute chain from the fixed base to ``point`` in ``frame``.

    Parameters
    ----------
    model : pinocchio.Model
        Fixed-base model (any URDF). Joints off the path to ``frame`` are ignored.
    frame : str
        End-effector frame (a link or fixed-joint frame of the URDF).
    point : array_like
        End-effector point in ``frame``.

    Returns
    -------
    KinematicChain

    Raises
    ------
    KinematicsError
        Unknown frame (key: the frame name), a joint on the path that is not revolute
        (key: the joint name; e.g. a prismatic joint or a free-flyer base), lower limit above
        the upper one, or no joint between the base and the frame.
    """
    if not model.existFrame(frame):
        some = ", ".join(f.name for f in list(model.frames)[:12])
        raise KinematicsError(frame, f"unknown frame {frame!r} (the model has: {some}, ...)")
    f = model.frames[model.getFrameId(frame)]
    path = []
    j = int(f.parentJoint)
    while j > 0:
        path.append(j)
        j = int(model.parents[j])
    if not path:
        raise KinematicsError(frame, f"frame {frame!r} is fixed to the base: no joint moves it")
    joints = []
    for jid in reversed(path):
        name = model.names[jid]
        jm = model.joints[jid]
        axis, unbounded = _joint_axis(jm, name)
        lo, hi = _limits(model, jm, unbounded)
        if lo > hi:
            raise KinematicsError(name, f"joint {name!r}: lower limit {lo} > upper {hi}")
        M = model.jointPlacements[jid]
        joints.append(RevoluteJoint(name, jid, int(jm.idx_q), unbounded,
                                    np.array(M.rotation), np.array(M.translation), axis, lo, hi))
    p = np.asarray(point, dtype=float).reshape(3)
    tip = f.placement.rotation @ p + f.placement.translation
    return KinematicChain(model, frame, p, tuple(joints), np.asarray(tip))
