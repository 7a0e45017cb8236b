"""Clearance of every robot link from the walls and the floor along a walls trajectory.

A kinematic replay (no dynamics) of the motion as the NLP defines it between knots: the
backward-Euler step of Eq. (5.51) ``q[i+1] = q[i] (+) v[i+1] dt[i+1]``, sampled at
``q(i + s) = pinocchio.integrate(q[i], s v[i+1] dt[i+1])`` for ``s = 0, 1/S, ..., (S-1)/S``
(and the last knot). At every sample the signed distance of each link's collision geometry
(pinocchio's collision model: mesh vertices, or the exact support of boxes, cylinders,
capsules and spheres) past the inner face of each wall and the top of the floor -- the faces
that look at the robot -- is ``min over the geometry of n . x - d`` (negative = inside). It is
not pybullet's shortest way out of a thin wall (which under-reports a link that went deeper
than half the wall's thickness).

Contact points lie on their surfaces by construction; during a stance, geometry vertices
within :attr:`ClearanceSettings.contact_radius` of an active contact point are left out of
that contact's own surface (nothing else is).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cwslib.robots import robot_data_dir, robot_urdf_path
from cwslib.settings import at_least, nonnegative, require
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import ContactSpec, WallsScene
from cwslib.walls.trajectory import Trajectory

__all__ = [
    "CLEARANCE_COLUMNS",
    "ClearanceSettings",
    "HalfSpace",
    "LinkGeometry",
    "clearance_rows",
    "collision_model",
    "configuration_samples",
    "geometry_distances",
    "link_geometries",
    "scene_half_spaces",
]

#: Columns of ``clearance_<phase>.csv``.
CLEARANCE_COLUMNS = ("knot", "s", "link", "body", "distance_m")


@dataclass(frozen=True, kw_only=True)
class ClearanceSettings:
    """The replay's resolution (config ``verify``).

    Attributes
    ----------
    samples : int
        Samples per interval between knots (the interval's first knot included).
    contact_radius : float
        During a stance, vertices this close to an active contact point are not measured
        against that contact's surface (m).
    """

    samples: int = 20
    contact_radius: float = 0.01

    def __post_init__(self) -> None:
        require(at_least(self, 1, "samples"), nonnegative(self, "contact_radius"))


@dataclass(frozen=True)
class HalfSpace:
    """The robot's side of a face: ``n . x - offset >= 0``.

    Attributes
    ----------
    name : str
        The surface (``ground``, ``left_wall``, ``right_wall``).
    normal : ndarray, shape (3,)
        Unit normal towards the robot.
    offset : float
    """

    name: str
    normal: NDArray[np.float64]
    offset: float


def scene_half_spaces(scene: WallsScene) -> list[HalfSpace]:
    """The floor's top and the walls' inner faces (the scene's contact planes)."""
    return [HalfSpace(name, np.asarray(p.normal, float), float(p.normal @ p.point))
            for name, p in scene.surfaces.items()]


def collision_model(model: pin.Model, urdf: str) -> pin.GeometryModel:
    """Pinocchio's collision model of a robot (registry name or URDF path) for ``model``."""
    path = Path(robot_urdf_path(urdf))
    dirs = [str(robot_data_dir().parent.parent), str(robot_data_dir()), str(path.parent)]
    return pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION,
                                 package_dirs=dirs)


@dataclass(frozen=True)
class LinkGeometry:
    """One collision geometry: its link name, index and local description.

    Attributes
    ----------
    link : str
        The geometry's parent frame (the link).
    index : int
        Index in the collision model.
    vertices : ndarray, shape (k, 3)
        Mesh vertices in the geometry frame (coal loads them with the URDF's ``scale``
        applied; ``meshScale`` is not applied again); empty for a primitive.
    kind : str
        ``mesh``, ``box``, ``cylinder``, ``capsule`` or ``sphere``.
    size : ndarray
        Box half sides; cylinder/capsule ``(radius, half length)``; sphere ``(radius,)``.
    """

    link: str
    index: int
    vertices: NDArray[np.float64]
    kind: str
    size: NDArray[np.float64]


def link_geometries(model: pin.Model, geom: pin.GeometryModel) -> list[LinkGeometry]:
    """The collision geometries of a model as :class:`LinkGeometry`.

    Raises
    ------
    TypeError
        For a geometry type without a support function here.
    """
    out = []
    for k, g in enumerate(geom.geometryObjects):
        link = model.frames[g.parentFrame].name
        s, none = g.geometry, np.zeros((0, 3))
        if isinstance(s, coal.BVHModelBase):
            V = np.asarray(s.vertices(), float)  # loaded with the URDF's scale applied
            out.append(LinkGeometry(link, k, V, "mesh", np.zeros(0)))
        elif isinstance(s, coal.Box):
            out.append(LinkGeometry(link, k, none, "box", np.asarray(s.halfSide, float)))
        elif isinstance(s, coal.Cylinder | coal.Capsule):
            kind = "cylinder" if isinstance(s, coal.Cylinder) else "capsule"
            out.append(LinkGeometry(link, k, none, kind, np.array([s.radius, s.halfLength])))
        elif isinstance(s, coal.Sphere):
            out.append(LinkGeometry(link, k, none, "sphere", np.array([s.radius])))
        else:
            raise TypeError(f"geometry {g.name}: no support function for {type(s).__name__}")
    return out


def _support_min(g: LinkGeometry, M: pin.SE3, N: NDArray) -> tuple[NDArray, NDArray | None]:
    """``min over the geometry of N x`` per row of ``N`` (3 x planes, as rows of N) and, for
    a mesh, the world vertices."""
    R, p = np.asarray(M.rotation), np.asarray(M.translation)
    if g.kind == "mesh":
        W = g.vertices @ R.T + p
        return (W @ N.T).min(axis=0), W
    Nl = N @ R  # normals in the geometry frame
    c = N @ p
    if g.kind == "box":
        return c - np.abs(Nl) @ g.size, None
    if g.kind == "sphere":
        return c - g.size[0], None
    r, h = g.size
    axial = np.abs(Nl[:, 2])
    if g.kind == "capsule":
        return c - h * axial - r, None
    return c - h * axial - r * np.sqrt(np.clip(1.0 - axial**2, 0.0, None)), None


def geometry_distances(
    model: pin.Model,
    geom: pin.GeometryModel,
    geoms: list[LinkGeometry],
    q: NDArray[np.float64],
    planes: list[HalfSpace],
    exclude: list[tuple[int, NDArray[np.float64], float]] = (),
) -> NDArray[np.float64]:
    """Signed distance (m) of every geometry past every face at ``q``, shape
    (geometries, planes): ``min n . x - d`` over the geometry (negative = penetration).

    ``exclude`` holds ``(plane index, points (k, 3), radius)``: mesh vertices within
    ``radius`` of a point are not measured against that plane.
    """
    data, gdata = model.createData(), geom.createData()
    pin.framesForwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    N = np.array([h.normal for h in planes])
    d = np.array([h.offset for h in planes])
    out = np.empty((len(geoms), len(planes)))
    for k, g in enumerate(geoms):
        dist, W = _support_min(g, gdata.oMg[g.index], N)
        if W is not None and exclude:
            for j, P, rad in exclude:
                far = np.min(np.linalg.norm(W[:, None, :] - P[None], axis=2), axis=1) > rad
                dist[j] = (W[far] @ N[j]).min() if far.any() else np.inf
        out[k] = dist - d
    return out


def configuration_samples(
    model: pin.Model, traj: Trajectory, samples: int
) -> list[tuple[int, float, NDArray[np.float64]]]:
    """``(knot, s, q)`` along the motion: ``q[i] (+) s v[i+1] dt[i+1]`` for ``s = k /
    samples``, ``k < samples``, then the last knot (``s = 0``)."""
    out = []
    for i in range(traj.num_knots - 1):
        dv = traj.v[i + 1] * traj.dt[i + 1]
        for k in range(samples):
            s = k / samples
            out.append((i, s, np.asarray(pin.integrate(model, traj.q[i], s * dv))))
    out.append((traj.num_knots - 1, 0.0, np.asarray(traj.q[-1])))
    return out


def _in_stance(c: ContactSpec, knot: int, s: float, last: int) -> bool:
    """Whether ``c`` holds its contact at sample ``knot + s``."""
    a = c.stance_at(knot)
    if a is None:
        return False
    return s == 0.0 or (knot < last and c.stance_at(knot + 1) == a)


def clearance_rows(
    robot: WholeBody,
    scene: WallsScene,
    traj: Trajectory,
    geom: pin.GeometryModel,
    settings: ClearanceSettings,
) -> list[tuple[int, float, str, str, float]]:
    """Rows ``(knot, s, link, body, distance_m)`` (:data:`CLEARANCE_COLUMNS`): per sample and
    link the smallest signed distance past any face (``body`` the face's surface), see the
    module docstring."""
    model = robot.model
    geoms = link_geometries(model, geom)
    planes = scene_half_spaces(scene)
    names = [h.name for h in planes]
    links = list(dict.fromkeys(g.link for g in geoms))
    row_of = np.array([links.index(g.link) for g in geoms])
    rows = []
    last = traj.num_knots - 1
    for knot, s, q in configuration_samples(model, traj, settings.samples):
        exclude = [(names.index(c.surface), robot.points(q, c.frame, c.points),
                    settings.contact_radius)
                   for c in scene.contacts if _in_stance(c, knot, s, last)]
        D = geometry_distances(model, geom, geoms, q, planes, exclude)
        per_link = np.full((len(links), len(planes)), np.inf)
        np.minimum.at(per_link, row_of, D)
        j = per_link.argmin(axis=1)
        for li, link in enumerate(links):
            rows.append((knot, s, link, names[j[li]], float(per_link[li, j[li]])))
    return rows
