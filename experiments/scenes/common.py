"""Shared pieces of the meshcat scenes of :mod:`experiments.view`.

A scene module (``experiments/scenes/<pipeline>.py``) draws the committed tables of one
pipeline into a viewer: anything with the ``viewer[path].set_object / set_transform /
set_property`` interface of ``meshcat.Visualizer`` (a live one, the offline
:class:`OfflineWindow` that writes meshcat's static HTML, or a test's recording viewer). Motion
goes into a :class:`Timeline` (a ``meshcat.animation.Animation`` keyed by absolute path and
real time), sent once at the end with ``set_animation``.

Here: rigid transforms, the primitive drawings (spheres, friction cones, force arrows, boxes,
convex hulls, polylines), robots from their URDF meshes (:class:`RobotNode`, pinocchio's
``MeshcatVisualizer`` plus animation frames from pinocchio's forward kinematics), the offline
window and a meshcat server bound to a chosen address (:func:`start_server`).
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

__all__ = [
    "COLORS",
    "ContactPool",
    "Mark",
    "OfflineWindow",
    "RobotNode",
    "Timeline",
    "arrow",
    "arrow_transform",
    "box",
    "camera",
    "cone",
    "hull",
    "polyline",
    "read",
    "robot_models",
    "sphere",
    "start_server",
    "translation",
    "y_to",
]

COLORS = {"contact": 0x2CA02C, "hand": 0xFF7F0E, "normal": 0xD62728, "support": 0x1F77B4,
          "com": 0xD62728, "terrain": 0xD1B385, "force": 0xD62728, "object": 0xFF9F40,
          "wall": 0xC8A878, "floor": 0xB0B0B0, "path": 0x1F77B4}


def read(tables: Path, name: str) -> pd.DataFrame | None:
    """``tables/<name>.csv`` (or ``.csv.gz``), None when absent."""
    for suffix in (".csv", ".csv.gz"):
        path = Path(tables) / f"{name}{suffix}"
        if path.exists():
            return pd.read_csv(path)
    return None


# ----------------------------------------------------------------------------- transforms
def translation(p: Sequence[float], R: np.ndarray | None = None) -> np.ndarray:
    """Homogeneous transform (4, 4) of a rotation ``R`` (default identity) and translation."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def y_to(n: np.ndarray) -> np.ndarray:
    """A rotation taking the y axis (meshcat's cylinder axis) to the unit vector ``n``."""
    n = np.asarray(n, float) / (np.linalg.norm(n) or 1.0)
    y = np.array([0.0, 1.0, 0.0])
    v, c = np.cross(y, n), float(y @ n)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def arrow_transform(p: np.ndarray, f: np.ndarray, scale: float) -> np.ndarray:
    """Transform of a unit :func:`arrow` drawn from ``p`` along ``f``, ``scale * |f|`` long
    (a zero force gives a zero-length arrow)."""
    f = np.asarray(f, float)
    length = scale * float(np.linalg.norm(f))
    R = y_to(f) if length > 0 else np.eye(3)
    T = translation(p, R)
    T[:3, 1] *= max(length, 1e-9)
    return T


# ----------------------------------------------------------------------------- drawings
def _material(color: int, opacity: float = 1.0) -> Any:
    import meshcat.geometry as g

    if opacity < 1.0:
        return g.MeshLambertMaterial(color=color, opacity=opacity, transparent=True)
    return g.MeshLambertMaterial(color=color)


def sphere(viewer, path: str, p: Sequence[float], radius: float,  # noqa: ANN001
           color: int) -> None:
    """A sphere at ``p``."""
    import meshcat.geometry as g

    viewer[path].set_object(g.Sphere(radius), _material(color))
    viewer[path].set_transform(translation(p))


def cone(viewer, path: str, p: np.ndarray, n: np.ndarray, mu: float,  # noqa: ANN001
         height: float, color: int) -> None:
    """The friction cone of a contact at ``p`` with normal ``n`` (apex at ``p``, opening
    ``atan mu`` about ``n``, ``height`` long), translucent."""
    import meshcat.geometry as g

    n = np.asarray(n, float) / np.linalg.norm(n)
    viewer[path].set_object(g.Cylinder(height, radiusTop=mu * height, radiusBottom=0.0),
                            _material(color, 0.35))
    viewer[path].set_transform(translation(np.asarray(p) + 0.5 * height * n, y_to(n)))


def arrow(viewer, path: str, color: int, radius: float) -> None:  # noqa: ANN001
    """A unit arrow along +y from the node's origin (shaft ``path/shaft``, head ``path/head``);
    place and size it with :func:`arrow_transform` on ``path``."""
    import meshcat.geometry as g

    viewer[f"{path}/shaft"].set_object(g.Cylinder(0.8, radius), _material(color))
    viewer[f"{path}/shaft"].set_transform(translation([0.0, 0.4, 0.0]))
    viewer[f"{path}/head"].set_object(g.Cylinder(0.2, radiusTop=0.0, radiusBottom=2.5 * radius),
                                      _material(color))
    viewer[f"{path}/head"].set_transform(translation([0.0, 0.9, 0.0]))


def box(viewer, path: str, lo: Sequence[float], hi: Sequence[float],  # noqa: ANN001
        color: int, opacity: float = 1.0) -> None:
    """An axis-aligned box ``[lo, hi]``."""
    import meshcat.geometry as g

    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    viewer[path].set_object(g.Box((hi - lo).tolist()), _material(color, opacity))
    viewer[path].set_transform(translation(0.5 * (lo + hi)))


def hull(viewer, path: str, V: np.ndarray, color: int,  # noqa: ANN001
         opacity: float = 1.0) -> bool:
    """The convex hull of the points ``V`` (n, 3); False when they span no volume."""
    import meshcat.geometry as g

    from experiments.plots.render import hull_triangles

    V = np.asarray(V, float)
    tri = hull_triangles(V)
    if tri is None:
        return False
    viewer[path].set_object(g.TriangularMeshGeometry(V, tri), _material(color, opacity))
    return True


def camera(viewer, target: Sequence[float], distance: float) -> None:  # noqa: ANN001
    """Aim meshcat's default camera at ``target`` from ``distance`` (m), looking down from
    the front-right (the camera rig node carries the target, the camera its offset)."""
    viewer["/Cameras/default"].set_transform(translation(target))
    viewer["/Cameras/default/rotated/<object>"].set_property(
        "position", [0.8 * distance, 0.45 * distance, 0.4 * distance])  # y up in this frame


def polyline(viewer, path: str, P: np.ndarray, color: int) -> None:  # noqa: ANN001
    """A polyline through the points ``P`` (n, 3)."""
    import meshcat.geometry as g

    P = np.asarray(P, float)
    seg = np.stack([P[:-1], P[1:]], axis=1).reshape(-1, 3)
    viewer[path].set_object(g.LineSegments(g.PointsGeometry(seg.T),
                                           g.LineBasicMaterial(color=color)))


# ----------------------------------------------------------------------------- animation
@dataclass
class Timeline:
    """Keyframes of the scene's animation: node transforms (position, rotation and scale
    tracks) at real times, ``fps`` frames per second."""

    fps: float = 30.0
    tracks: dict[str, dict[str, list[tuple[int, list[float]]]]] = field(default_factory=dict)

    def _key(self, path: str, prop: str, t: float, value: list[float]) -> None:
        frame = int(round(t * self.fps))
        self.tracks.setdefault(path.strip("/"), {}).setdefault(prop, []).append((frame, value))

    def transform(self, path: str, t: float, T: np.ndarray) -> None:
        """Node ``path`` (absolute, no leading ``/meshcat``) at ``T`` at time ``t`` (s)."""
        from meshcat.transformations import quaternion_from_matrix

        T = np.asarray(T, float)
        scale = np.linalg.norm(T[:3, :3], axis=0)
        R = np.eye(4)
        R[:3, :3] = T[:3, :3] / np.where(scale > 0, scale, 1.0)
        w, x, y, z = quaternion_from_matrix(R)
        self._key(path, "position", t, T[:3, 3].tolist())
        self._key(path, "quaternion", t, [x, y, z, w])
        self._key(path, "scale", t, scale.tolist())

    @property
    def duration(self) -> float:
        """Time of the last keyframe (s)."""
        frames = [f for props in self.tracks.values() for keys in props.values()
                  for f, _ in keys]
        return max(frames, default=0) / self.fps

    def animation(self) -> Any:
        """The ``meshcat.animation.Animation`` of the keyframes."""
        from meshcat.animation import Animation, AnimationClip, AnimationTrack
        from meshcat.path import Path as MPath

        kinds = {"position": "vector3", "quaternion": "quaternion", "scale": "vector3"}
        anim = Animation(default_framerate=self.fps)
        for path, props in self.tracks.items():
            clip = AnimationClip(fps=self.fps)
            for prop, keys in props.items():
                keys = sorted(dict(keys).items())
                clip.tracks[prop] = AnimationTrack(prop, kinds[prop], [f for f, _ in keys],
                                                   [v for _, v in keys])
            anim.clips[MPath(("meshcat", *path.split("/")))] = clip
        return anim

    def send(self, viewer, repetitions: int = 1000) -> None:  # noqa: ANN001
        """``set_animation`` on ``viewer`` (playing, looped ``repetitions`` times); nothing
        when there are no keyframes."""
        if self.tracks:
            viewer.set_animation(self.animation(), play=True, repetitions=repetitions)


_HIDDEN = 1e-6  # scale of a hidden pool slot


@dataclass(frozen=True)
class Mark:
    """One contact of a :class:`ContactPool` frame: position, unit normal, friction
    coefficient, force (or None)."""

    p: np.ndarray
    n: np.ndarray
    mu: float
    f: np.ndarray | None = None


class ContactPool:
    """``slots`` contact markers under ``path`` (spheres ``contacts/<j>``, friction cones
    ``cones/<j>``, force arrows ``forces/<j>`` when ``force_scale`` (m per N) is given), moved
    frame by frame: :meth:`place` puts the marks of one frame on the first slots and hides the
    others (scale ~0), statically or as keyframes of a :class:`Timeline`."""

    def __init__(self, viewer, path: str, slots: int, size: float,  # noqa: ANN001
                 force_scale: float | None = None, color: int = COLORS["contact"]) -> None:
        import meshcat.geometry as g

        self.viewer, self.path, self.slots = viewer, path.strip("/"), slots
        self.height, self.force_scale = 0.07 * size, force_scale
        for j in range(slots):
            viewer[f"{self.path}/contacts/{j}"].set_object(g.Sphere(0.012 * size),
                                                           _material(color))
            viewer[f"{self.path}/cones/{j}"].set_object(
                g.Cylinder(self.height, radiusTop=self.height, radiusBottom=0.0),
                _material(color, 0.35))
            if force_scale is not None:
                arrow(viewer, f"{self.path}/forces/{j}", COLORS["force"], 0.006 * size)

    def _poses(self, j: int, mark: Mark | None) -> dict[str, np.ndarray]:
        hidden = np.diag([_HIDDEN, _HIDDEN, _HIDDEN, 1.0])
        names = ["contacts", "cones"] + (["forces"] if self.force_scale is not None else [])
        if mark is None:
            return {f"{self.path}/{k}/{j}": hidden for k in names}
        n = np.asarray(mark.n, float) / np.linalg.norm(mark.n)
        cone_T = translation(np.asarray(mark.p) + 0.5 * self.height * n, y_to(n))
        cone_T[:3, :3] = cone_T[:3, :3] @ np.diag([mark.mu, 1.0, mark.mu])
        out = {f"{self.path}/contacts/{j}": translation(mark.p),
               f"{self.path}/cones/{j}": cone_T}
        if self.force_scale is not None:
            f = np.zeros(3) if mark.f is None else np.asarray(mark.f, float)
            out[f"{self.path}/forces/{j}"] = (arrow_transform(mark.p, f, self.force_scale)
                                              if np.linalg.norm(f) > 0 else hidden)
        return out

    def place(self, marks: Sequence[Mark], timeline: Timeline | None = None,
              times: Sequence[float] = (0.0,)) -> None:
        """Show ``marks`` (at most ``slots``): static transforms without a ``timeline``, else
        keyframes at each of ``times`` (several times hold the frame)."""
        for j in range(self.slots):
            for node, T in self._poses(j, marks[j] if j < len(marks) else None).items():
                if timeline is None:
                    self.viewer[node].set_transform(T)
                else:
                    for t in times:
                        timeline.transform(node, t, T)


# ----------------------------------------------------------------------------- robots
def robot_models(urdf: Path | str, free_flyer: bool = True) -> tuple[Any, Any, Any]:
    """Pinocchio model, collision and visual models of ``urdf`` (free-flyer root when
    ``free_flyer``); meshes ``package://example-robot-data/...`` resolve in the installed
    example-robot-data."""
    import pinocchio as pin

    from cwslib.robots.models import robot_data_dir

    share = robot_data_dir().parent.parent  # package://example-robot-data/... lives here
    if free_flyer:
        return pin.buildModelsFromUrdf(str(urdf), package_dirs=[str(share)],
                                       root_joint=pin.JointModelFreeFlyer())
    return pin.buildModelsFromUrdf(str(urdf), package_dirs=[str(share)])


class RobotNode:
    """A robot drawn from its visual meshes under the node ``root`` of ``viewer``."""

    def __init__(self, viewer, root: str, models: tuple[Any, Any, Any]) -> None:  # noqa: ANN001
        from pinocchio.visualize import MeshcatVisualizer

        self.model, cmodel, self.vmodel = models
        self.root = root.strip("/")
        self.viz = MeshcatVisualizer(self.model, cmodel, self.vmodel)
        self.viz.initViewer(viewer=viewer)
        self.viz.loadViewerModel(rootNodeName=self.root)

    def check(self, q: np.ndarray, what: str) -> None:
        """ValueError when ``q`` does not fit the model."""
        if len(q) != self.model.nq:
            raise ValueError(f"{what}: q has {len(q)} entries, the robot needs {self.model.nq}")

    def display(self, q: np.ndarray) -> None:
        """Pose the meshes at ``q``."""
        self.viz.display(np.asarray(q, float))

    def record(self, timeline: Timeline, t: float, q: np.ndarray) -> None:
        """Keyframes of every visual mesh at ``q`` at time ``t`` (pinocchio forward
        kinematics, as :meth:`display` places them)."""
        import pinocchio as pin

        data, vdata = self.model.createData(), self.vmodel.createData()
        pin.forwardKinematics(self.model, data, np.asarray(q, float))
        pin.updateGeometryPlacements(self.model, data, self.vmodel, vdata)
        for k, gobj in enumerate(self.vmodel.geometryObjects):
            name = self.viz.getViewerNodeName(gobj, pin.GeometryType.VISUAL)
            timeline.transform(name, t, vdata.oMg[k].homogeneous)

    def play(self, timeline: Timeline, times: Sequence[float], configs: Sequence[np.ndarray],
             fps: float | None = None) -> None:
        """Keyframes through ``configs`` at ``times``, interpolated between them on the
        configuration manifold (``pinocchio.interpolate``) at the timeline's rate."""
        import pinocchio as pin

        step = 1.0 / (fps or timeline.fps)
        for (t0, a), (t1, b) in zip(zip(times[:-1], configs[:-1], strict=True),
                                    zip(times[1:], configs[1:], strict=True), strict=True):
            n = max(int(np.ceil((t1 - t0) / step)), 1)
            for s in np.arange(n) / n:
                self.record(timeline, t0 + s * (t1 - t0), pin.interpolate(self.model, a, b, s))
        self.record(timeline, times[-1], configs[-1])


# ----------------------------------------------------------------------------- windows
class OfflineWindow:
    """A meshcat window without a server: keeps the scene tree as meshcat's server does and
    returns the same self-contained static page (:meth:`get_scene`, the viewer script
    inlined), so ``meshcat.Visualizer(window=OfflineWindow()).static_html()`` works offline."""

    web_url = None

    def __init__(self) -> None:
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()

    def send(self, command) -> None:  # noqa: ANN001 - a meshcat command
        """Record a command (its msgpack encoding, as the server stores it)."""
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        kind, path = data["type"], [p for p in data["path"].split("/") if p]
        blob = umsgpack.packb(data)
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object, node.properties = blob, []
        elif kind == "set_transform":
            node.transform = blob
        elif kind == "set_property":
            node.properties.append(blob)
        elif kind == "set_animation":
            node.animation = blob
        elif kind == "delete":
            if not path:
                self.tree = SceneTree()
            elif path[-1] in find_node(self.tree, path[:-1]):
                del find_node(self.tree, path[:-1])[path[-1]]

    def get_scene(self) -> str:
        """meshcat's static HTML of the scene (viewer script and every command inlined)."""
        import os

        from meshcat.servers.tree import walk
        from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

        commands = []
        for node in walk(self.tree):
            blobs = ([node.object] if node.object is not None else []) + list(node.properties)
            blobs += [b for b in (node.transform, node.animation) if b is not None]
            commands += [create_command(b) for b in blobs]
        script = Path(os.path.join(VIEWER_ROOT, "main.min.js")).read_text()
        return _STATIC_PAGE.format(mainminjs=script, commands="".join(commands))

    def get_image(self) -> None:
        """No browser here: nothing to capture."""
        return None


_STATIC_PAGE = """<!DOCTYPE html>
<html>
    <head> <meta charset=utf-8> <title>MeshCat</title> </head>
    <body>
        <div id="meshcat-pane">
        </div>
        <script>
            {mainminjs}
        </script>
        <script>
            var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
            {commands}
        </script>
         <style>
            body {{margin: 0; }}
            #meshcat-pane {{
                width: 100vw;
                height: 100vh;
                overflow: hidden;
            }}
        </style>
        <script id="embedded-json"></script>
    </body>
</html>
"""


def start_server(host: str = "127.0.0.1") -> tuple[subprocess.Popen, str, str]:
    """A meshcat server (:mod:`experiments.scenes.server`) listening on ``host`` only, as a
    subprocess: ``(process, zmq_url, web_url)``."""
    proc = subprocess.Popen([sys.executable, "-u", "-m", "experiments.scenes.server",
                             "--host", host], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    urls: dict[str, str] = {}
    while len(urls) < 2:
        line = proc.stdout.readline().decode().strip()  # type: ignore[union-attr]
        if not line and proc.poll() is not None:
            raise RuntimeError("the meshcat server exited: "
                               + proc.stderr.read().decode().strip())  # type: ignore[union-attr]
        if "=" in line:
            key, value = line.split("=", 1)
            urls[key] = value
    return proc, urls["zmq_url"], urls["web_url"]
