"""A pybullet penetration report of a grasp posture (the thesis code did not avoid collisions).

The arm and the hand URDFs are loaded separately in a headless pybullet session (fixed bases:
the arm at its placement, the hand at the palm's placement from pinocchio's forward
kinematics), the cylinder as a collision body; :func:`penetration_report` lists, for a posture,
the links overlapping the cylinder, the hand links overlapping the arm and the links of
different fingers overlapping each other (deepest penetration per pair, m), with pybullet's
collision shapes (convex hulls of the meshes, the fingertip spheres).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
import pybullet as pb
from numpy.typing import ArrayLike

from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp_arm.model import ArmHand
from cwslib.sim.client import PybulletSession
from cwslib.sim.robot import SimRobot

__all__ = ["PenetrationReport", "penetration_report"]


@dataclass
class PenetrationReport:
    """Overlaps deeper than ``depth`` (m): ``"<body>:<link>" -> depth`` or pair -> depth;
    ``frame_mismatch_m``: pybullet's fingertip frames against pinocchio's."""

    object: dict[str, float] = field(default_factory=dict)
    hand_arm: dict[str, float] = field(default_factory=dict)
    fingers: dict[str, float] = field(default_factory=dict)
    depth: float = 1e-3
    frame_mismatch_m: float = 0.0

    @property
    def max_object_m(self) -> float:
        """Deepest penetration into the cylinder (0 when none)."""
        return max(self.object.values(), default=0.0)

    @property
    def max_self_m(self) -> float:
        """Deepest hand-arm or finger-finger overlap (0 when none)."""
        return max([*self.hand_arm.values(), *self.fingers.values()], default=0.0)


def _xyzw(R: np.ndarray) -> list[float]:
    q = pin.Quaternion(R)
    return [q.x, q.y, q.z, q.w]


def _link_names(body: int, c: int) -> dict[int, str]:
    out = {-1: pb.getBodyInfo(body, physicsClientId=c)[0].decode()}
    for j in range(pb.getNumJoints(body, physicsClientId=c)):
        out[j] = pb.getJointInfo(body, j, physicsClientId=c)[12].decode()
    return out


def _deepest(c: int, a: int, b: int, names_a: dict[int, str], names_b: dict[int, str],
             depth: float, links_a: Sequence[int] | None = None,
             links_b: Sequence[int] | None = None) -> dict[str, float]:
    out: dict[str, float] = {}
    for p in pb.getClosestPoints(a, b, 0.0, physicsClientId=c):
        if p[8] >= -depth:
            continue
        if links_a is not None and (p[3] not in links_a or p[4] not in (links_b or [])):
            continue
        key = names_a[p[3]] if names_b is None else f"{names_a[p[3]]}|{names_b[p[4]]}"
        out[key] = max(out.get(key, 0.0), -float(p[8]))
    return out


def _tip_mismatch(robot: ArmHand, q: np.ndarray, body: int, names: dict[int, str],
                  c: int) -> float:
    """Largest distance between pybullet's and pinocchio's fingertip frames (a check that
    both simulators hold the same posture)."""
    index = {v: k for k, v in names.items()}
    err = 0.0
    for tip in robot.tips:
        pos = np.asarray(pb.getLinkState(body, index[tip], computeForwardKinematics=True,
                                         physicsClientId=c)[4])
        err = max(err, float(np.linalg.norm(pos - robot.frame_placement(q, tip).translation)))
    return err


def _finger_of(name: str, groups: Sequence[Sequence[str]]) -> int | None:
    for k, g in enumerate(groups):
        if name in g:
            return k
    return None


def penetration_report(robot: ArmHand, q: ArrayLike, arm_urdf: str | Path, hand_urdf: str | Path,
                       geometry: Cylinder, finger_links: Sequence[Sequence[str]],
                       depth: float = 1e-3) -> PenetrationReport:
    """Overlaps of the posture ``q`` (see the module docstring).

    Parameters
    ----------
    finger_links : sequence of sequence of str
        The hand links of each finger (pairs from different fingers are checked).
    """
    q = np.asarray(q, dtype=float)
    rep = PenetrationReport(depth=depth)
    with PybulletSession() as sim:
        c = sim.client
        arm = SimRobot.from_urdf(sim, arm_urdf, floating_base=False)
        arm.set_base_pose(robot.base.translation, _xyzw(robot.base.rotation))
        arm.reset(np.array([q[robot.idx_q(n)] for n in robot.arm_joints]), hold=False)
        hand = SimRobot.from_urdf(sim, hand_urdf, floating_base=False)
        palm = robot.frame_placement(q, robot.palm)
        hand.set_base_pose(palm.translation, _xyzw(palm.rotation))
        hand.reset(np.array([q[robot.idx_q(n)] for n in robot.hand_joints]), hold=False)
        shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=geometry.radius,
                                        height=geometry.height, physicsClientId=c)
        cyl = pb.createMultiBody(0.0, shape, -1, list(map(float, geometry.centre)),
                                 _xyzw(geometry.rotation), physicsClientId=c)
        pb.performCollisionDetection(physicsClientId=c)
        an, hn = _link_names(arm.body_id, c), _link_names(hand.body_id, c)
        rep.frame_mismatch_m = _tip_mismatch(robot, q, hand.body_id, hn, c)
        for tag, body, names in (("arm", arm.body_id, an), ("hand", hand.body_id, hn)):
            for k, v in _deepest(c, body, cyl, names, None, depth).items():  # type: ignore[arg-type]
                rep.object[f"{tag}:{k}"] = v
        rep.hand_arm = _deepest(c, hand.body_id, arm.body_id, hn, an, depth)
        for p in pb.getClosestPoints(hand.body_id, hand.body_id, 0.0, physicsClientId=c):
            fa, fb = _finger_of(hn[p[3]], finger_links), _finger_of(hn[p[4]], finger_links)
            if fa is None or fb is None or fa == fb or p[8] >= -depth:
                continue
            key = "|".join(sorted((hn[p[3]], hn[p[4]])))
            rep.fingers[key] = max(rep.fingers.get(key, 0.0), -float(p[8]))
    return rep
