"""Kinematic replay of a walls trajectory in pybullet: how deep the robot goes into the scene.

The motion is interpolated between knots (``pinocchio.interpolate``) and replayed by setting
the state (no dynamics). At every sample the deepest overlap of each robot link with the walls
and the floor is read from pybullet's closest points; the links that carry a contact in stance
(the link of the contact frame and its subtree, e.g. a gripper's fingers) are left out at
those samples, since they touch by design. The floor is made of boxes around the gap.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
import pybullet as pb
from numpy.typing import NDArray

from cwslib.robots import robot_urdf_path
from cwslib.sim import PybulletSession, SimRobot, box_collision_urdf
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import WallsGeometry, WallsScene

__all__ = ["floor_boxes", "replay_penetration"]


def floor_boxes(geometry: WallsGeometry, thickness: float = 0.1) -> list[tuple[NDArray, NDArray]]:
    """Boxes ``(lower, upper)`` of the floor (top at ``z = 0``) between the walls, with the
    gap left out."""
    x0, x1 = geometry.x
    y = geometry.inner_y + geometry.thickness
    if geometry.gap_x is None:
        return [(np.array([x0, -y, -thickness]), np.array([x1, y, 0.0]))]
    gx0, gx1 = geometry.gap_x
    gy0, gy1 = geometry.gap_y or (-y, y)
    boxes = [
        (np.array([x0, -y, -thickness]), np.array([gx0, y, 0.0])),
        (np.array([gx1, -y, -thickness]), np.array([x1, y, 0.0])),
    ]
    if gy0 > -y:
        boxes.append((np.array([gx0, -y, -thickness]), np.array([gx1, gy0, 0.0])))
    if gy1 < y:
        boxes.append((np.array([gx0, gy1, -thickness]), np.array([gx1, y, 0.0])))
    return boxes


def _add_box(sim: PybulletSession, lo: NDArray, hi: NDArray) -> int:
    c = sim.client
    half = (0.5 * (hi - lo)).tolist()
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
    return pb.createMultiBody(0.0, col, -1, (0.5 * (hi + lo)).tolist(), physicsClientId=c)


def _contact_links(robot: WholeBody, sim_robot: SimRobot, frame: str) -> set[int]:
    """pybullet link indices of the subtree below a contact frame's parent joint."""
    model = robot.model
    joint = int(model.frames[model.getFrameId(frame)].parentJoint)
    subtree = set(int(j) for j in model.subtrees[joint])
    out = set()
    for name, idx in sim_robot.link_index.items():
        if name != "base" and model.existFrame(name):
            if int(model.frames[model.getFrameId(name)].parentJoint) in subtree:
                out.add(idx)
    return out


def replay_penetration(
    robot: WholeBody,
    scene: WallsScene,
    q: NDArray[np.float64],
    urdf: str,
    samples: int = 4,
    sim_boxes: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None = None,
) -> tuple[float, str]:
    """Worst penetration (m) of the robot into walls and floor over the interpolated motion.

    Parameters
    ----------
    robot, scene
    q : ndarray, shape (N, nq)
        Knot configurations.
    urdf : str
        Registry name or URDF path of the robot (its collision meshes).
    samples : int
        Interpolated samples per interval (knots included).
    sim_boxes : dict, optional
        Links whose collision geometry is replaced by a box (:func:`cwslib.sim.box_collision_urdf`),
        e.g. TALOS's ankles by their sole box.

    Returns
    -------
    (float, str)
        Depth (0 when nothing overlaps) and ``"<link>@t=<knot fraction>"`` of the worst one.
    """
    path = Path(robot_urdf_path(urdf))
    if sim_boxes:
        path = box_collision_urdf(path, dict(sim_boxes))
    worst, where = 0.0, ""
    with PybulletSession() as sim:
        sim_robot = SimRobot.from_urdf(sim, path, model=robot.model)
        bodies = [_add_box(sim, lo, hi) for lo, hi in scene.geometry.boxes().values()]
        bodies += [_add_box(sim, lo, hi) for lo, hi in floor_boxes(scene.geometry)]
        names = {v: k for k, v in sim_robot.link_index.items()}
        links = {c.name: _contact_links(robot, sim_robot, c.frame) for c in scene.contacts}
        N = len(q)
        for i in range(N - 1):
            for s in range(samples if i < N - 2 else samples + 1):
                u = s / samples
                qs = pin.interpolate(robot.model, q[i], q[i + 1], u)
                knot = i + u
                skip = set()
                for c in scene.contacts:
                    a, b = c.stance_at(i), c.stance_at(min(i + 1, N - 1))
                    if (u == 0 and a is not None) or (a is not None and a == b) or (
                            u == 1 and b is not None):
                        skip |= links[c.name]
                sim_robot.reset(qs, hold=False)
                pb.performCollisionDetection(physicsClientId=sim.client)
                for body in bodies:
                    for p in pb.getClosestPoints(sim_robot.body_id, body, 0.0,
                                                 physicsClientId=sim.client):
                        if p[3] in skip:
                            continue
                        depth = -float(p[8])
                        if depth > worst:
                            worst, where = depth, f"{names.get(p[3], p[3])}@t={knot:.2f}"
    return worst, where
