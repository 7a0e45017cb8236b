"""Conservative sphere sets of a robot's collision geometry, for distance constraints.

A whole-body planner keeps links out of walls, floors and objects with one signed-distance
constraint per sphere: ``n . c - d >= r`` for a plane, ``|c - axis| >= R + r`` for a cylinder.
That is sound only if the spheres contain the link. :func:`fit_link_spheres` fits, to every
geometry object of a pinocchio collision model, a few spheres whose union contains the whole
surface of the geometry:

* a mesh (coal ``BVHModel``): its triangles, split until no edge exceeds 1/(2n) of the
  mesh's extent (the same surface), are clustered (k-means on the triangle centroids,
  seeded along the principal axis, deterministic); each sphere is centred in its cluster and
  its radius is the largest distance to a vertex of a triangle of the cluster. A ball is
  convex, so a ball that holds a triangle's three vertices holds the whole triangle, and the
  union holds every triangle: the mesh surface, hence (for a plane or any convex obstacle that
  the surface does not cross) the solid it bounds;
* a box: ``n`` slabs along its longest side, each in the ball through its 8 corners;
* a cylinder / capsule: ``n`` slabs along the axis, each in the ball through its rim circles;
* a sphere: itself.

Spheres are expressed in the parent joint frame (``data.oMi``) and in the geometry's parent
frame (``data.oMf``), so the same data serves pinocchio and casadi kinematics.

This is beyond the thesis, whose code checks only contact points (Sec. 5.3.5, Sec. 5.5).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

__all__ = [
    "LinkSpheres",
    "fit_link_spheres",
    "geometry_surface_points",
    "load_collision_model",
    "sphere_centers_world",
    "stack_spheres",
]


@dataclass(frozen=True)
class LinkSpheres:
    """The spheres that contain one collision geometry object.

    Attributes
    ----------
    link
        The geometry object's name (pinocchio names them ``<link>_<k>``).
    body
        The URDF link (body frame) the geometry belongs to.
    joint_id
        Parent joint index (``data.oMi[joint_id]`` places ``centers_joint``).
    frame_id
        Parent frame index (``data.oMf[frame_id]`` places ``centers_frame``).
    centers_joint, centers_frame
        Sphere centres (n x 3) in the parent joint frame and in the parent frame.
    radii
        Sphere radii (n,), metres.
    """

    link: str
    body: str
    joint_id: int
    frame_id: int
    centers_joint: NDArray[np.float64]
    centers_frame: NDArray[np.float64]
    radii: NDArray[np.float64]

    @property
    def n_spheres(self) -> int:
        """Number of spheres."""
        return int(self.radii.shape[0])


def load_collision_model(urdf: str | Path, model: pin.Model) -> pin.GeometryModel:
    """Collision geometry of a URDF for ``model`` (meshes resolved in example-robot-data).

    Parameters
    ----------
    urdf
        Path to the URDF the model was built from (a registry name is resolved by
        :func:`cwslib.robots.models.robot_urdf_path`).
    model
        The pinocchio model built from the same URDF.
    """
    from cwslib.robots.models import robot_data_dir, robot_urdf_path

    path = robot_urdf_path(str(urdf))
    package_dirs = [
        str(path.parent.parent),
        str(robot_data_dir()),
        str(robot_data_dir().parent.parent),
    ]
    return pin.buildGeomFromUrdf(
        model, str(path), pin.GeometryType.COLLISION, package_dirs=package_dirs
    )


def _mesh_triangles(geometry: object) -> NDArray[np.float64]:
    """Triangles (m x 3 x 3) of a coal BVH mesh, in the geometry frame."""
    vertices = np.asarray(geometry.vertices(), dtype=float)
    idx = np.array(
        [[t[0], t[1], t[2]] for t in (geometry.tri_indices(i) for i in range(geometry.num_tris))],
        dtype=int,
    ).reshape(-1, 3)
    return vertices[idx]


def _subdivide(tris: NDArray[np.float64], max_edge: float) -> NDArray[np.float64]:
    """Split triangles at the midpoint of their longest edge until every edge is at most
    ``max_edge`` (the same surface, in smaller pieces a small ball can hold)."""
    done = []
    while tris.shape[0]:
        e = np.stack(
            [tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 1], tris[:, 0] - tris[:, 2]], axis=1
        )
        length = np.linalg.norm(e, axis=2)
        small = length.max(axis=1) <= max_edge
        done.append(tris[small])
        big = tris[~small]
        if not big.shape[0]:
            break
        k = length[~small].argmax(axis=1)
        # rotate so the longest edge is (v0, v1), then split it at its midpoint
        order = (np.arange(3)[None, :] + k[:, None]) % 3
        rolled = big[np.arange(big.shape[0])[:, None], order]
        mid = 0.5 * (rolled[:, 0] + rolled[:, 1])
        tris = np.concatenate(
            [
                np.stack([rolled[:, 0], mid, rolled[:, 2]], axis=1),
                np.stack([mid, rolled[:, 1], rolled[:, 2]], axis=1),
            ]
        )
    return np.concatenate(done) if done else tris


def _kmeans(points: NDArray[np.float64], k: int, iters: int = 30) -> NDArray[np.int64]:
    """Deterministic k-means labels of ``points`` (seeds: quantiles along the principal axis)."""
    n = points.shape[0]
    k = max(1, min(k, n))
    if k == 1:
        return np.zeros(n, dtype=int)
    centred = points - points.mean(axis=0)
    axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    order = np.argsort(centred @ axis)
    labels = np.empty(n, dtype=int)
    labels[order] = np.minimum(np.arange(n) * k // n, k - 1)
    for _ in range(iters):
        counts = np.bincount(labels, minlength=k)[:, None]
        centres = (
            np.stack([np.bincount(labels, points[:, i], minlength=k) for i in range(3)], 1) / counts
        )
        sq = (points**2).sum(1)[:, None] - 2 * points @ centres.T + (centres**2).sum(1)[None]
        new = np.argmin(sq, axis=1)
        if np.array_equal(new, labels) or np.bincount(new, minlength=k).min() == 0:
            break
        labels = new
    return labels


def _enclosing_spheres(groups: Iterable[NDArray[np.float64]]) -> tuple[NDArray, NDArray]:
    """Centre (bounding-box centre) and radius (farthest point) of each point group."""
    centres, radii = [], []
    for pts in groups:
        c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        centres.append(c)
        radii.append(float(np.sqrt(((pts - c) ** 2).sum(axis=1).max())))
    return np.array(centres).reshape(-1, 3), np.array(radii)


def _slab_spheres(radius: float, half_length: float, n: int, cap: float) -> tuple[NDArray, NDArray]:
    """Spheres along z holding a cylinder (``cap`` = 0) or a capsule (``cap`` = radius)."""
    n = max(1, n)
    h = half_length / n
    z = -half_length + h * (2 * np.arange(n) + 1)
    r = np.full(n, np.hypot(radius, h) if cap == 0.0 else radius + h)
    return np.column_stack([np.zeros(n), np.zeros(n), z]), r


def _geometry_spheres(geometry: object, n: int) -> tuple[NDArray, NDArray]:
    """Spheres (in the geometry frame) holding one coal geometry."""
    kind = type(geometry).__name__
    if kind.startswith("BVHModel"):
        tris = _mesh_triangles(geometry)
        extent = np.ptp(tris.reshape(-1, 3), axis=0).max()
        tris = _subdivide(tris, extent / (2 * max(n, 1)))
        labels = _kmeans(tris.mean(axis=1), n)
        return _enclosing_spheres(tris[labels == j].reshape(-1, 3) for j in np.unique(labels))
    if kind == "Box":
        # n slabs along the longest side, each in the ball through its 8 corners
        hs = np.asarray(geometry.halfSide, dtype=float)
        axis = int(hs.argmax())
        h = hs[axis] / max(n, 1)
        centres = np.zeros((max(n, 1), 3))
        centres[:, axis] = -hs[axis] + h * (2 * np.arange(max(n, 1)) + 1)
        slab = hs.copy()
        slab[axis] = h
        return centres, np.full(max(n, 1), float(np.linalg.norm(slab)))
    if kind == "Cylinder":
        return _slab_spheres(float(geometry.radius), float(geometry.halfLength), n, 0.0)
    if kind == "Capsule":
        r = float(geometry.radius)
        return _slab_spheres(r, float(geometry.halfLength), n, r)
    if kind == "Sphere":
        return np.zeros((1, 3)), np.array([float(geometry.radius)])
    raise TypeError(f"no sphere fit for collision geometry of type {kind}")


def geometry_surface_points(
    geometry: object, samples_per_triangle: int = 0, seed: int = 0
) -> NDArray:
    """Points on a geometry's surface (geometry frame): mesh vertices (plus random points on
    every triangle when ``samples_per_triangle`` > 0), box corners, cylinder rim points, sphere
    poles. An oracle for tests and a vertex-based clearance check."""
    kind = type(geometry).__name__
    if kind.startswith("BVHModel"):
        pts = np.asarray(geometry.vertices(), dtype=float)
        if samples_per_triangle > 0:
            tris = _mesh_triangles(geometry)
            rng = np.random.default_rng(seed)
            w = rng.dirichlet(np.ones(3), size=(tris.shape[0], samples_per_triangle))
            pts = np.vstack([pts, np.einsum("msk,mkd->msd", w, tris).reshape(-1, 3)])
        return pts
    if kind == "Box":
        hs = np.asarray(geometry.halfSide, dtype=float)
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * hs
    if kind in ("Cylinder", "Capsule"):
        r, h = float(geometry.radius), float(geometry.halfLength)
        a = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
        rim = np.column_stack([r * np.cos(a), r * np.sin(a)])
        pts = np.vstack([np.column_stack([rim, np.full(24, z)]) for z in (-h, h)])
        if kind == "Capsule":
            pts = np.vstack([pts, [[0, 0, -h - r], [0, 0, h + r]]])
        return pts
    if kind == "Sphere":
        r = float(geometry.radius)
        return np.vstack([np.eye(3) * r, -np.eye(3) * r])
    raise TypeError(f"no surface points for collision geometry of type {kind}")


def fit_link_spheres(
    model: pin.Model,
    collision_model: pin.GeometryModel,
    *,
    n_spheres: int | Mapping[str, int] = 4,
    links: Iterable[str] | None = None,
) -> list[LinkSpheres]:
    """Fit conservative spheres to every (or the selected) collision geometry object.

    Parameters
    ----------
    model, collision_model
        Pinocchio model and its collision geometry (:func:`load_collision_model`).
    n_spheres
        Spheres per geometry object, or a mapping from geometry or body name to a count
        (unlisted objects get 4).
    links
        Geometry-object or body names to fit; all when ``None``.

    Returns
    -------
    list of LinkSpheres
        One entry per geometry object, in collision-model order.
    """
    wanted = None if links is None else set(links)
    out: list[LinkSpheres] = []
    for go in collision_model.geometryObjects:
        frame = model.frames[go.parentFrame]
        body = frame.name
        if wanted is not None and go.name not in wanted and body not in wanted:
            continue
        if isinstance(n_spheres, Mapping):
            n = int(n_spheres.get(go.name, n_spheres.get(body, 4)))
        else:
            n = int(n_spheres)
        centres, radii = _geometry_spheres(go.geometry, n)
        in_joint = (go.placement.rotation @ centres.T).T + go.placement.translation
        f_inv = frame.placement.inverse()
        in_frame = (f_inv.rotation @ in_joint.T).T + f_inv.translation
        out.append(
            LinkSpheres(
                link=go.name,
                body=body,
                joint_id=int(go.parentJoint),
                frame_id=int(go.parentFrame),
                centers_joint=in_joint,
                centers_frame=in_frame,
                radii=radii,
            )
        )
    return out


def stack_spheres(spheres: Iterable[LinkSpheres]) -> tuple[NDArray[np.int64], NDArray, NDArray]:
    """All spheres as arrays: parent joint ids (N,), centres in the joint frames (N x 3), radii."""
    spheres = list(spheres)
    if not spheres:
        return np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0)
    joints = np.concatenate([np.full(s.n_spheres, s.joint_id) for s in spheres])
    return (
        joints,
        np.vstack([s.centers_joint for s in spheres]),
        np.concatenate([s.radii for s in spheres]),
    )


def sphere_centers_world(
    model: pin.Model, data: pin.Data, spheres: Iterable[LinkSpheres]
) -> NDArray:
    """World positions (N x 3) of all sphere centres; call ``pin.forwardKinematics`` first.

    ``model`` is accepted for symmetry with pinocchio's API (the joint placements are read from
    ``data.oMi``).
    """
    del model
    joints, centres, _ = stack_spheres(spheres)
    out = np.empty_like(centres)
    for j in np.unique(joints):
        m = joints == j
        M = data.oMi[int(j)]
        out[m] = centres[m] @ M.rotation.T + M.translation
    return out
