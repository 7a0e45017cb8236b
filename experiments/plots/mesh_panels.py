"""Mesh-rendered panels of the walls (Fig. 5-28) and arm-grasp (Fig. 5-21/5-22) figures.

The robots are drawn from their URDF meshes with pybullet's TinyRenderer
(:mod:`experiments.plots.render`) through telephoto (near-orthographic) cameras, so that every
panel of a figure shares one extent in metres; the contacts, friction cones and force arrows
are overlaid with the camera's own projection (:meth:`Camera.plane`).

* :func:`box_terrain` turns ``scene.csv`` boxes into the terrain rows :class:`RobotScene` draws;
* :class:`ArmHandScene` holds the fixed-base arm, the hand at the palm placement of the
  composed pinocchio model and the cylinder (rendered with and without it, blended, so that
  the finger links that pass through the object stay visible);
* :func:`draw_contacts` overlays contacts, friction cones, normals or forces.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from experiments.plots.posture_scene import cone_points
from experiments.plots.render import Camera

__all__ = ["ArmHandScene", "box_terrain", "contact_legend", "draw_contacts", "line",
           "panel_axes"]

FOOT, HAND, FORCE, NORMAL = "tab:green", "tab:orange", "tab:red", "tab:purple"


def box_terrain(boxes: pd.DataFrame) -> pd.DataFrame:
    """Corner rows (``body, vertex, x, y, z``) of the boxes of ``scene.csv`` (``body,
    xmin..zmax``), as :class:`experiments.plots.render.RobotScene` takes terrain."""
    rows = []
    for _, b in boxes.iterrows():
        for k in range(8):
            rows.append({"body": str(b["body"]), "vertex": k,
                         "x": b["xmax"] if k & 1 else b["xmin"],
                         "y": b["ymax"] if k & 2 else b["ymin"],
                         "z": b["zmax"] if k & 4 else b["zmin"]})
    return pd.DataFrame(rows)


def _hull_2d(P: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull, QhullError

    try:
        return P[ConvexHull(P).vertices]
    except (QhullError, ValueError):
        return P


def draw_contacts(ax, to2d: Callable[[np.ndarray], np.ndarray], P: np.ndarray,  # noqa: ANN001
                  N: np.ndarray, mu: np.ndarray, colors: list[str], cone_height: float,
                  forces: np.ndarray | None = None, force_scale: float = 0.0,
                  normal_length: float = 0.0) -> None:
    """Friction cones (apex at the contact, opening along ``N``), force arrows (``forces``
    times ``force_scale`` m/N) or normals (``normal_length``), contact markers."""
    for k, (p, n, m, c) in enumerate(zip(P, N, mu, colors, strict=True)):
        cone = to2d(cone_points(p, n, float(m), cone_height))
        ax.add_patch(Polygon(_hull_2d(cone), fc=c, ec=c, lw=0.6, alpha=0.25, zorder=4))
        tips = []
        if forces is not None:
            tips.append((p + force_scale * forces[k], FORCE))
        if normal_length > 0:
            tips.append((p + normal_length * n / np.linalg.norm(n), NORMAL))
        for tip, color in tips:
            ab = to2d(np.vstack([p, tip]))
            ax.annotate("", xy=ab[1], xytext=ab[0], zorder=6,
                        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.3,
                                    "shrinkA": 0, "shrinkB": 0, "mutation_scale": 8})
    Q = to2d(P)
    ax.scatter(Q[:, 0], Q[:, 1], c=colors, s=18, edgecolors="k", linewidths=0.5, zorder=7)


def panel_axes(ax, camera: Camera, image: np.ndarray, xlabel: str, ylabel: str) -> None:  # noqa: ANN001
    """The rendered ``image`` on the camera's extent (m), labelled axes, equal aspect."""
    ext = camera.extent()
    ax.imshow(image, extent=ext, interpolation="bilinear")
    ax.set(xlim=ext[:2], ylim=ext[2:], xlabel=xlabel, ylabel=ylabel)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)


def contact_legend(extra: list) -> list:
    """Legend proxies: robot meshes, then ``extra``."""
    return [Patch(fc="0.45", label="robot (URDF meshes, joints table)"), *extra]


def line(color: str, label: str, marker: str = ">") -> Line2D:
    """A legend proxy for an arrow."""
    return Line2D([], [], color=color, lw=1.3, marker=marker, markersize=5, label=label)


class ArmHandScene:
    """The arm (fixed base at ``base``), the hand at the palm placement and the cylinder in
    a pybullet ``DIRECT`` session (object frame), rendered by TinyRenderer."""

    def __init__(self, robot: dict, model, palm: str = "palm_link") -> None:  # noqa: ANN001
        import pybullet as pb

        from cwslib.robots.models import data_path
        from cwslib.sim import PybulletSession
        from cwslib.sim.robot import SimRobot

        self._pb, self.model, self.palm = pb, model, palm
        self.sim = PybulletSession()
        self.arm = SimRobot.from_urdf(self.sim, data_path(robot["arm_urdf"]), floating_base=False)
        self.hand = SimRobot.from_urdf(self.sim, data_path(robot["hand_urdf"]),
                                       floating_base=False)
        self.arm.set_base_pose(np.asarray(robot["base_xyz"], float),
                               _xyzw(np.asarray(robot["base_rotation"], float)))
        cyl = robot.get("cylinder", {"radius": 0.04, "half_height": 0.1})
        c = self.sim.client
        shape = pb.createVisualShape(pb.GEOM_CYLINDER, radius=float(cyl["radius"]),
                                     length=2 * float(cyl["half_height"]),
                                     rgbaColor=(1.0, 0.62, 0.25, 1.0), physicsClientId=c)
        self.cylinder = pb.createMultiBody(0, -1, shape, [0.0, 0.0, 0.0], physicsClientId=c)

    def set_configuration(self, q: np.ndarray) -> None:
        """Pose both robots at the composed model's ``q``."""
        import pinocchio as pin

        m = self.model
        names = [m.names[j] for j in range(1, m.njoints)]
        values = {n: float(q[m.joints[m.getJointId(n)].idx_q]) for n in names}
        self.arm.reset(np.array([values[n] for n in self.arm.joint_names]), hold=False)
        data = m.createData()
        pin.framesForwardKinematics(m, data, q)
        palm = data.oMf[m.getFrameId(self.palm)]
        self.hand.set_base_pose(palm.translation, _xyzw(palm.rotation))
        self.hand.reset(np.array([values[n] for n in self.hand.joint_names]), hold=False)

    def _image(self, camera: Camera) -> np.ndarray:
        pb = self._pb
        light = np.subtract(camera.eye, camera.target)
        light = (light / np.linalg.norm(light) + [0.0, 0.0, 1.0]).tolist()
        img = pb.getCameraImage(camera.width, camera.height,
                                camera.view().flatten(order="F").tolist(),
                                camera.projection().flatten(order="F").tolist(),
                                lightDirection=light, shadow=0, renderer=pb.ER_TINY_RENDERER,
                                flags=pb.ER_NO_SEGMENTATION_MASK,
                                physicsClientId=self.sim.client)[2]
        return np.reshape(np.asarray(img, np.uint8), (camera.height, camera.width, 4))[..., :3]

    def render(self, camera: Camera, opacity: float = 0.55) -> np.ndarray:
        """RGB image: the scene with the cylinder blended at ``opacity`` over the scene
        without it (what is inside the object stays visible)."""
        pb, c = self._pb, self.sim.client
        with_cyl = self._image(camera).astype(float)
        pb.changeVisualShape(self.cylinder, -1, rgbaColor=(1, 1, 1, 0), physicsClientId=c)
        pb.resetBasePositionAndOrientation(self.cylinder, [0, 0, 1e3], [0, 0, 0, 1],
                                           physicsClientId=c)
        without = self._image(camera).astype(float)
        pb.resetBasePositionAndOrientation(self.cylinder, [0, 0, 0], [0, 0, 0, 1],
                                           physicsClientId=c)
        pb.changeVisualShape(self.cylinder, -1, rgbaColor=(1.0, 0.62, 0.25, 1.0),
                             physicsClientId=c)
        return (opacity * with_cyl + (1 - opacity) * without).astype(np.uint8)

    def close(self) -> None:
        """Disconnect the pybullet session."""
        self.sim.close()


def _xyzw(R: np.ndarray) -> list[float]:
    import pinocchio as pin

    q = pin.Quaternion(np.asarray(R, float))
    return [q.x, q.y, q.z, q.w]

