"""A pybullet scene of a posture problem (Sec. 5.4): ground, stepping stones, hand supports.

The adapter from the planner to the physics check (:mod:`cwslib.sim`, which does not know the
planner). :func:`posture_scene` loads the terrain of a
:class:`~cwslib.posture.problem.PostureProblem` and the robot into a
:class:`~cwslib.sim.PybulletSession`: the ground plane, every facet-search polyhedron as a
static convex body, and the slabs of the bounded supports (a table top, a wall) that only the
hands touch (:func:`restrict_collisions`). :func:`contact_report` compares the problem's
contact points with where pybullet's collision geometry touches, after the robot has settled
(the check that the NLP's contact model is the simulated one).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.polyhedron import ConvexPolyhedron
from cwslib.posture.problem import PostureProblem
from cwslib.sim import (
    PybulletSession,
    SimRobot,
    TerrainPolyhedron,
    add_ground,
    add_terrain,
    contact_points,
    package_search_path,
    penetrations,
    restrict_collisions,
)

__all__ = ["Slab", "PostureScene", "posture_scene", "contact_report", "box_collision_urdf"]


def box_collision_urdf(
    urdf: str | Path, boxes: Mapping[str, tuple[Sequence[float], Sequence[float]]]
) -> Path:
    """A copy of ``urdf`` whose listed links collide as boxes: ``{link: (size, xyz)}``, full
    sizes and centre in the link frame (visuals and inertias unchanged).

    For collision meshes that do not model the contact the posture problem assumes, e.g.
    TALOS's ankle hull, whose bottom is 3 mm out of plane so that a "flat" sole rests on one
    vertex: the sole box makes the simulated foot the flat sole of the model. The copy goes
    to the temporary directory, its ``package://`` mesh URIs made absolute.
    """
    src = Path(urdf)
    tree = ET.parse(src)
    root = tree.getroot()
    found = set()
    for link in root.iter("link"):
        name = link.get("name")
        if name not in boxes:
            continue
        found.add(name)
        for col in link.findall("collision"):
            link.remove(col)
        size, xyz = boxes[name]
        col = ET.SubElement(link, "collision")
        ET.SubElement(col, "origin", xyz=" ".join(map(str, xyz)), rpy="0 0 0")
        geom = ET.SubElement(col, "geometry")
        ET.SubElement(geom, "box", size=" ".join(map(str, size)))
    search = package_search_path(src)
    for mesh in root.iter("mesh"):  # absolute mesh paths: the copy lives elsewhere
        fn = mesh.get("filename", "")
        if fn.startswith("package://") and search is not None:
            mesh.set("filename", str(search / fn[len("package://"):]))
    missing = set(boxes) - found
    if missing:
        raise ValueError(f"links {sorted(missing)} are not in {src}")
    key = hashlib.sha1((str(src.resolve()) + repr(sorted(boxes.items()))).encode()).hexdigest()
    out = Path(tempfile.gettempdir()) / "cwslib_urdf" / f"{src.stem}_{key[:12]}.urdf"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(f".{os.getpid()}.tmp")
    tree.write(tmp)
    os.replace(tmp, out)
    return out


@dataclass(frozen=True)
class Slab:
    """An axis-aligned static box ``[lower, upper]`` touched only by ``frames``' rigid groups
    (a table top without legs, a wall), friction ``mu``."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    mu: float
    frames: tuple[str, ...]

    def vertices(self) -> NDArray[np.float64]:
        """The 8 corners."""
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        corners = np.array([[a, b, d] for a in (0, 1) for b in (0, 1) for d in (0, 1)])
        return lo + corners * (hi - lo)


@dataclass
class PostureScene:
    """What :func:`posture_scene` built.

    Attributes
    ----------
    robot : SimRobot
        The robot, reset to the posture (joints held).
    stones : list of int
        Body ids of the stones, in contact order of the facet-search contacts.
    slabs : list of int
        Body ids of the slabs.
    hidden_collisions : list of str
        Links overlapping a slab at the posture whose collision with it was filtered out
        (:func:`restrict_collisions`): the NLP does not avoid them.
    penetrations : dict of str to float
        Links overlapping any terrain body by more than 1 mm at the posture (m).
    """

    robot: SimRobot
    stones: list[int] = field(default_factory=list)
    slabs: list[int] = field(default_factory=list)
    hidden_collisions: list[str] = field(default_factory=list)
    penetrations: dict[str, float] = field(default_factory=dict)


def posture_scene(
    sim: PybulletSession,
    problem: PostureProblem,
    urdf: str,
    q: ArrayLike,
    *,
    ground_mu: float,
    slabs: Sequence[Slab] = (),
) -> PostureScene:
    """Load the terrain of ``problem`` and the robot at ``q`` into ``sim``.

    Parameters
    ----------
    sim : PybulletSession
        An empty session.
    problem : PostureProblem
        Its facet-search polyhedra become static convex bodies (friction of their contact).
    urdf : str
        The robot's URDF (the one ``problem.model`` was built from).
    q : array_like
        Posture (pinocchio order).
    ground_mu : float
        Friction of the ground plane ``z = 0``.
    slabs : sequence of Slab
        Bounded supports, each colliding only with its frames.

    Returns
    -------
    PostureScene
    """
    add_ground(sim, friction=ground_mu)
    stones = []
    for c in problem.contacts:
        if isinstance(c.surface, ConvexPolyhedron):
            verts = tuple(map(tuple, np.asarray(c.surface.vertices, dtype=float)))
            stones += add_terrain(sim, TerrainPolyhedron(verts, friction=c.mu))
    slab_ids = [add_terrain(sim, TerrainPolyhedron(tuple(map(tuple, s.vertices())),
                                                   friction=s.mu))[0] for s in slabs]
    robot = SimRobot.from_urdf(sim, urdf, model=problem.model, q=q)
    hidden: list[str] = []
    for s, body in zip(slabs, slab_ids, strict=True):
        hidden += restrict_collisions(robot, body, list(s.frames))
    return PostureScene(robot, stones, slab_ids, sorted(set(hidden)), penetrations(robot))


def contact_report(
    scene: PostureScene, problem: PostureProblem, q: ArrayLike,
    normals: Sequence[ArrayLike] | None = None,
) -> list[dict[str, float | str | int]]:
    """Model contact points against pybullet's, at the robot's *current* (settled) state.

    For every contact of ``problem``: the number of pybullet contact points of the frame's
    rigid group, the largest distance of those points from the model's contact plane
    (through the model's contact points at ``q``, normal = the contact normal), and the
    largest horizontal/tangential distance from a pybullet point to the nearest model point.

    Returns
    -------
    list of dict
        ``contact``, ``n_points``, ``normal_offset_m``, ``tangential_offset_m``,
        ``normal_force_n``.
    """
    robot = scene.robot
    P = problem.contact_points(q, normals)
    N = problem.contact_normals(q, normals)
    out: list[dict[str, float | str | int]] = []
    for spec, pts, n in zip(problem.contacts, P, N, strict=True):
        link = robot.resolve_link(spec.frame)
        sim_pts = contact_points(robot, link, robot.sim.terrain_ids)
        sim_pts = [p for p in sim_pts if p[8] <= 1e-4]
        row: dict[str, float | str | int] = {"contact": spec.label, "n_points": len(sim_pts)}
        if sim_pts:
            X = np.asarray([p[5] for p in sim_pts], dtype=float)  # on the robot
            dn = (X - pts[0]) @ n
            tang = X - np.outer(dn, n)
            dt = np.min(np.linalg.norm(tang[:, None, :] - pts[None, :, :], axis=2), axis=1)
            row.update(normal_offset_m=float(np.max(np.abs(dn))),
                       tangential_offset_m=float(np.max(dt)),
                       normal_force_n=float(sum(p[9] for p in sim_pts)))
        else:
            row.update(normal_offset_m=np.nan, tangential_offset_m=np.nan, normal_force_n=0.0)
        out.append(row)
    return out
