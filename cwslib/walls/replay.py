"""Kinematic replay of a walls trajectory in pybullet: how deep the robot goes into the scene.

The motion is interpolated between knots (``pinocchio.interpolate``) and replayed by setting
the state (no dynamics). At every sample the deepest overlap of any robot link with the walls
and the floor is read from pybullet's closest points. The contact points themselves lie on the
surfaces (to the NLP's tolerance), so a link touching at its contact point reports about its
collision margin (1-2 mm); anything deeper is geometry beyond the contact points (other
fingers of a gripper pressing with one fingertip, a limb sweeping through a wall between two
knots). The floor is made of boxes around the gap.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
import pybullet as pb
from numpy.typing import NDArray

from cwslib.posture import box_collision_urdf
from cwslib.robots import robot_urdf_path
from cwslib.sim import PybulletSession, SimRobot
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
        Depth (0 when nothing overlaps) and ``"<link>@knot <fractional knot>"`` of the
        worst one.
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
        N = len(q)
        for i in range(N - 1):
            for s in range(samples if i < N - 2 else samples + 1):
                u = s / samples
                sim_robot.reset(pin.interpolate(robot.model, q[i], q[i + 1], u), hold=False)
                pb.performCollisionDetection(physicsClientId=sim.client)
                for body in bodies:
                    for p in pb.getClosestPoints(sim_robot.body_id, body, 0.0,
                                                 physicsClientId=sim.client):
                        depth = -float(p[8])
                        if depth > worst:
                            worst, where = depth, f"{names.get(p[3], p[3])}@knot {i + u:.2f}"
    return worst, where
