"""Static terrain in a :class:`~cwslib.sim.client.PybulletSession`: the ground plane, boxes,
convex polyhedra (stepping stones, cinder blocks, walls, table tops)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from cwslib.sim.client import PybulletSession, set_surface

__all__ = ["TerrainBox", "TerrainPolyhedron", "TerrainShape", "add_ground", "add_terrain"]


@dataclass(frozen=True)
class TerrainBox:
    """A static box (stepping stone, cinder block, wall, table top).

    Parameters
    ----------
    size
        Full side lengths ``(lx, ly, lz)`` (m).
    position
        World position of the box centre.
    orientation
        World orientation quaternion ``[x, y, z, w]`` (see :func:`quaternion_from_rpy`).
    friction
        Coulomb coefficient of the terrain body; the effective contact coefficient is this
        times the robot link's (1 for :class:`SimRobot` links).
    contact_stiffness, contact_damping
        Optional compliant contact (``changeDynamics`` ``contactStiffness``/``contactDamping``,
        N/m and N s/m); ``None`` keeps pybullet's rigid contact with ERP correction.

    Notes
    -----
    Surface choices (made for every terrain body and every robot link): ``rollingFriction``
    and ``spinningFriction`` are 0, so a contact point transmits only a Coulomb force, as in
    the point-contact model of the CWS; the torsional resistance of a flat foot then comes
    from its several contact points, as for the CWS of a foot with four corner contacts.
    ``restitution`` is 0 (Solo's URDF asks for 0.5). Rigid contacts are the default: the
    compliant option spreads the load of statically indeterminate stances (see
    :class:`PybulletSession`) but adds a penetration ``m g / k`` that has to stay well below
    the lift threshold of :func:`push_test`; pybullet's ``frictionAnchor`` (a positional
    friction constraint against drift) is left off, so the creep of a loaded contact point is
    visible to the slip detector.
    """

    size: tuple[float, float, float]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    friction: float = 1.0
    contact_stiffness: float | None = None
    contact_damping: float | None = None


@dataclass(frozen=True)
class TerrainPolyhedron:
    """A static convex polyhedron given by its vertices (the convex hull is used).

    Parameters
    ----------
    vertices
        ``(n, 3)`` vertices in the body frame.
    position, orientation, friction, contact_stiffness, contact_damping
        As in :class:`TerrainBox`.
    """

    vertices: tuple[tuple[float, float, float], ...]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    friction: float = 1.0
    contact_stiffness: float | None = None
    contact_damping: float | None = None


TerrainShape = TerrainBox | TerrainPolyhedron
"""A static terrain body of :func:`add_terrain`."""


def add_ground(
    sim: PybulletSession,
    friction: float = 1.0,
    height: float = 0.0,
    *,
    contact_stiffness: float | None = None,
    contact_damping: float | None = None,
) -> int:
    """Add an infinite static ground plane ``z = height`` with normal ``+z``.

    Parameters
    ----------
    sim
        The session.
    friction
        Coulomb coefficient ``mu`` of the ground (see :class:`TerrainBox`).
    height
        Height of the plane (m).
    contact_stiffness, contact_damping
        Optional compliant contact, see :class:`TerrainBox`.

    Returns
    -------
    int
        The pybullet body id (also appended to ``sim.terrain_ids``).
    """
    shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=sim.client)
    body = pb.createMultiBody(
        0.0, shape, basePosition=[0.0, 0.0, float(height)], physicsClientId=sim.client
    )
    set_surface(sim, body, -1, friction, contact_stiffness, contact_damping)
    sim.terrain_ids.append(body)
    return body


def _collision_shape(sim: PybulletSession, s: TerrainShape) -> int:
    """pybullet collision shape of a box or of the convex hull of a polyhedron's vertices."""
    if isinstance(s, TerrainBox):
        half = [0.5 * float(v) for v in s.size]
        if min(half) <= 0:
            raise ValueError(f"box size must be positive, got {s.size}")
        return pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=sim.client)
    if isinstance(s, TerrainPolyhedron):
        verts = np.asarray(s.vertices, dtype=float)
        if verts.ndim != 2 or verts.shape[1] != 3 or verts.shape[0] < 4:
            raise ValueError("a polyhedron needs an (n >= 4, 3) vertex array")
        return pb.createCollisionShape(
            pb.GEOM_MESH, vertices=verts.tolist(), physicsClientId=sim.client
        )
    raise TypeError(f"unsupported terrain shape {type(s).__name__}")


def add_terrain(sim: PybulletSession, shapes: TerrainShape | Sequence[TerrainShape]) -> list[int]:
    """Add static convex terrain bodies.

    Parameters
    ----------
    sim
        The session.
    shapes
        One or several :class:`TerrainBox` / :class:`TerrainPolyhedron`.

    Returns
    -------
    list of int
        Body ids, in order (also appended to ``sim.terrain_ids``).
    """
    if isinstance(shapes, TerrainBox | TerrainPolyhedron):
        shapes = [shapes]
    ids: list[int] = []
    for s in shapes:
        body = pb.createMultiBody(
            0.0,
            _collision_shape(sim, s),
            basePosition=[float(v) for v in s.position],
            baseOrientation=[float(v) for v in s.orientation],
            physicsClientId=sim.client,
        )
        set_surface(sim, body, -1, s.friction, s.contact_stiffness, s.contact_damping)
        sim.terrain_ids.append(body)
        ids.append(body)
    return ids
