"""Robots drawn from their URDF meshes: pybullet's TinyRenderer (headless, offline) and cameras
whose projection the overlays (skeleton, contacts, cones, support region) share.

A figure renders a robot at a configuration read from a table (``<case>_joints.csv``, see
:func:`configurations`) among the terrain bodies of ``<case>_terrain.csv``, then draws its
overlays with :meth:`Camera.project`, the same projection the renderer used, so both line up.
TinyRenderer has no orthographic projection: side and top views are telephoto cameras (100 m
away, a field of view of a few degrees), whose scale varies by less than 1 % over a scene of 1 m
depth; their image axes are labelled in metres at the camera's target plane.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

__all__ = [
    "Camera",
    "RobotScene",
    "configurations",
    "hull_triangles",
    "look_at",
    "robot_scene",
    "robot_urdf",
    "side_camera",
    "view_camera",
]

#: Robot config group of the posture pipeline (``conf/posture/robot/<name>.yaml``: ``urdf``).
ROBOT_CONFIGS = Path(__file__).resolve().parents[2] / "conf" / "posture" / "robot"
_TELEPHOTO = 100.0  # m, distance of the near-orthographic cameras
_GROUND_RGBA = (0.93, 0.93, 0.93, 1.0)
_TERRAIN_RGBA = (0.82, 0.70, 0.52, 1.0)


# ----------------------------------------------------------------------------- tables
def configurations(joints: pd.DataFrame) -> dict[str, np.ndarray]:
    """``posture -> q`` from a joints table (``posture, joint, index, q``: one row per
    coordinate of pinocchio's configuration, ``index`` its position in ``q``), as written by
    :func:`experiments.posture.joint_rows`."""
    out = {}
    for posture, g in joints.groupby(joints["posture"].astype(str), sort=False):
        g = g.sort_values("index")
        if not np.array_equal(g["index"].to_numpy(), np.arange(len(g))):
            raise ValueError(f"joints of {posture!r}: indices are not 0..{len(g) - 1}")
        out[posture] = g["q"].to_numpy(float)
    return out


def robot_urdf(name: str) -> Path | None:
    """URDF of a robot named in a ``cases.csv`` (``talos``, ``solo12``, ``go1``): the
    ``urdf`` of ``conf/posture/robot/<name>.yaml``, else a :data:`cwslib.robots.ROBOT_REGISTRY`
    name; None when neither resolves to a file."""
    from cwslib.robots.models import data_path

    cfg = ROBOT_CONFIGS / f"{name}.yaml"
    urdf = name
    if cfg.is_file():
        urdf = str((yaml.safe_load(cfg.read_text()) or {}).get("urdf", name))
    try:
        return Path(data_path(urdf))
    except FileNotFoundError:
        return None


# ----------------------------------------------------------------------------- cameras
def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """OpenGL view matrix (4, 4): world to camera, the camera looking along ``-z``."""
    eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    M = np.eye(4)
    M[0, :3], M[1, :3], M[2, :3] = s, u, -f
    M[:3, 3] = -M[:3, :3] @ eye
    return M


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: ``half_width``/``half_height`` are the half sizes (m) of the view at
    the target plane, at distance ``|target - eye|``."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float]
    half_width: float
    half_height: float
    width: int
    height: int
    depth: float = 5.0  # m, scene depth kept in front of and behind the target plane

    @property
    def distance(self) -> float:
        """Eye to target (m)."""
        return float(np.linalg.norm(np.subtract(self.target, self.eye)))

    def view(self) -> np.ndarray:
        """World-to-camera matrix (4, 4)."""
        return look_at(self.eye, self.target, self.up)

    def projection(self) -> np.ndarray:
        """OpenGL frustum (4, 4) through the target plane's rectangle."""
        d = self.distance
        n, f = max(d - self.depth, 1e-3), d + self.depth
        r, t = self.half_width * n / d, self.half_height * n / d
        P = np.zeros((4, 4))
        P[0, 0], P[1, 1] = n / r, n / t
        P[2, 2], P[2, 3] = -(f + n) / (f - n), -2 * f * n / (f - n)
        P[3, 2] = -1.0
        return P

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (n, 2): column, row (0 at the top), of world points (n, 3)."""
        P = np.asarray(points, float).reshape(-1, 3)
        h = (self.projection() @ self.view() @ np.c_[P, np.ones(len(P))].T).T
        ndc = h[:, :2] / h[:, 3:4]
        return np.c_[(ndc[:, 0] + 1) * 0.5 * self.width, (1 - ndc[:, 1]) * 0.5 * self.height]

    def plane(self, points: np.ndarray) -> np.ndarray:
        """Coordinates (n, 2) in metres at the target plane (telephoto panels): the pixel
        coordinates mapped to ``[-half_width, half_width]`` around the target's image axes,
        plus the target's own coordinates along them."""
        px = self.project(points)
        s, u = self.view()[0, :3], self.view()[1, :3]
        t = np.asarray(self.target, float)
        return np.c_[t @ s + (px[:, 0] / self.width - 0.5) * 2 * self.half_width,
                     t @ u + (0.5 - px[:, 1] / self.height) * 2 * self.half_height]

    def extent(self) -> tuple[float, float, float, float]:
        """``imshow`` extent (left, right, bottom, top) in the :meth:`plane` coordinates."""
        s, u = self.view()[0, :3], self.view()[1, :3]
        t = np.asarray(self.target, float)
        return (t @ s - self.half_width, t @ s + self.half_width,
                t @ u - self.half_height, t @ u + self.half_height)


def view_camera(lo: np.ndarray, hi: np.ndarray, elevation: float, azimuth: float,
                width: int = 720, fov: float = 30.0) -> Camera:
    """A perspective camera at ``elevation``/``azimuth`` (degrees) that frames the box
    ``[lo, hi]`` (its bounding sphere fits the square view)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    c, radius = 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo))
    el, az = np.radians(elevation), np.radians(azimuth)
    direction = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    half = np.tan(np.radians(fov) / 2)
    d = radius / np.sin(np.radians(fov) / 2)
    return Camera(tuple(c + d * direction), tuple(c), (0.0, 0.0, 1.0), half * d, half * d,
                  width, width, depth=2 * radius + 1.0)


def side_camera(lo: np.ndarray, hi: np.ndarray, axis: str, pixels_per_m: float = 500.0,
                pad: float = 0.05) -> Camera:
    """A telephoto camera looking along a world axis at the box ``[lo, hi]``: ``"y"`` from
    ``-y`` (image axes x right, z up), ``"x"`` from ``+x`` (y right, z up), ``"z"`` from above
    (x right, y up)."""
    lo, hi = np.asarray(lo, float) - pad, np.asarray(hi, float) + pad
    c = 0.5 * (lo + hi)
    look, up, (i, j) = {"y": ((0, 1, 0), (0, 0, 1), (0, 2)), "x": ((-1, 0, 0), (0, 0, 1), (1, 2)),
                        "z": ((0, 0, -1), (0, 1, 0), (0, 1))}[axis]
    hw, hh = 0.5 * (hi[i] - lo[i]), 0.5 * (hi[j] - lo[j])
    eye = c - _TELEPHOTO * np.asarray(look, float)
    return Camera(tuple(eye), tuple(c), tuple(float(v) for v in up), hw, hh,
                  max(int(2 * hw * pixels_per_m), 16), max(int(2 * hh * pixels_per_m), 16),
                  depth=float(np.max(hi - lo)) + 1.0)


# ----------------------------------------------------------------------------- scene
def hull_triangles(V: np.ndarray) -> np.ndarray | None:
    """Triangles (m, 3) of the convex hull of ``V``, wound counter-clockwise seen from
    outside; None when ``V`` spans no volume."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(V)
    except (QhullError, ValueError):
        return None
    c = V.mean(axis=0)
    tri = hull.simplices.copy()
    for k, (a, b, d) in enumerate(tri):
        if np.cross(V[b] - V[a], V[d] - V[a]) @ (V[a] - c) < 0:
            tri[k] = (a, d, b)
    return tri


class RobotScene:
    """A pybullet ``DIRECT`` session holding a robot (URDF visual meshes), the ground and the
    terrain bodies; :meth:`render` draws it with TinyRenderer. Use :func:`robot_scene`."""

    def __init__(self, urdf: Path, terrain: pd.DataFrame | None, ground: tuple[float, ...]):
        import pybullet as pb

        from cwslib.sim import PybulletSession
        from cwslib.sim.robot import SimRobot

        self._pb = pb
        self.sim = PybulletSession()
        self.robot = SimRobot.from_urdf(self.sim, urdf)
        c = self.sim.client
        x0, x1, y0, y1 = ground
        g = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[(x1 - x0) / 2, (y1 - y0) / 2, 0.002],
                                 rgbaColor=_GROUND_RGBA, physicsClientId=c)
        pb.createMultiBody(0, -1, g, [(x0 + x1) / 2, (y0 + y1) / 2, -0.002], physicsClientId=c)
        if terrain is not None and not terrain.empty:
            for _, body in terrain.groupby("body", sort=False):
                V = body[["x", "y", "z"]].to_numpy(float)
                tri = hull_triangles(V)
                if tri is None:
                    continue
                # unshared vertices with their face normal: flat shading shows every facet
                W = V[tri].reshape(-1, 3)
                n = np.cross(W[1::3] - W[0::3], W[2::3] - W[0::3])
                n = np.repeat(n / np.linalg.norm(n, axis=1, keepdims=True), 3, axis=0)
                vs = pb.createVisualShape(pb.GEOM_MESH, vertices=W.tolist(),
                                          indices=list(range(len(W))), normals=n.tolist(),
                                          rgbaColor=_TERRAIN_RGBA, physicsClientId=c)
                pb.createMultiBody(0, -1, vs, physicsClientId=c)

    def set_configuration(self, q: np.ndarray) -> None:
        """Place the robot at pinocchio's ``q`` (free-flyer base first)."""
        self.robot.reset(q, hold=False)

    def render(self, camera: Camera) -> np.ndarray:
        """RGB image (height, width, 3) of the scene seen by ``camera``."""
        pb = self._pb
        light = np.subtract(camera.eye, camera.target)
        light = (light / np.linalg.norm(light) + [0.0, 0.0, 1.0]).tolist()
        img = pb.getCameraImage(camera.width, camera.height,
                                camera.view().flatten(order="F").tolist(),
                                camera.projection().flatten(order="F").tolist(),
                                lightDirection=light, shadow=0,
                                renderer=pb.ER_TINY_RENDERER,
                                flags=pb.ER_NO_SEGMENTATION_MASK,
                                physicsClientId=self.sim.client)[2]
        return np.reshape(np.asarray(img, np.uint8), (camera.height, camera.width, 4))[..., :3]

    def close(self) -> None:
        """Disconnect the pybullet session."""
        self.sim.close()


@contextmanager
def robot_scene(urdf: Path, terrain: pd.DataFrame | None,
                ground: tuple[float, float, float, float]) -> Iterator[RobotScene]:
    """A :class:`RobotScene`, closed on exit; ``ground`` is the ground patch
    ``(x0, x1, y0, y1)`` (m) drawn at ``z = 0``."""
    scene = RobotScene(urdf, terrain, ground)
    try:
        yield scene
    finally:
        scene.close()
