"""Collision avoidance of the walls trajectory: every link kept out of the walls and the floor.

Beyond the thesis (whose code constrains the contact points only). Each link's collision mesh
is covered by conservative spheres (:func:`cwslib.robots.link_spheres.fit_link_spheres`: every
mesh triangle inside one sphere), and for each sphere ``(c, r)`` and each face that looks at
the robot (the floor's top, the walls' inner faces, ``n . x = d``) the NLP asks
``n . c(q) - d >= r`` at the knots and at samples ``q[i-1] (+) s dv[i]`` (``s`` in (0, 1)) of
every interval, the motion as Eq. (5.51) defines it between knots. One casadi Function of
``q`` (all spheres, forward kinematics once) and one per sample value ``s`` carry the rows,
their derivatives built once (:mod:`cwslib.walls.nlp`).

Contacts: a contact keeps only its contact points on its surface. During a stance the
spheres of its contact bodies (:attr:`cwslib.walls.WallsContact.bodies`, e.g. the gripper
links of a hand, the ankle link carrying a sole) are not held off *that* surface (at the
stance's knots and at the samples between two knots of the stance); a hand's contact bodies
instead keep their mesh vertices at the fingertips (those within
:attr:`CollisionSettings.tip_depth` of the foremost along the approach axis) on the robot's
side of the wall at every stance knot (``n . x - d >= 0``, linear in the lifted frame
placement) and at the samples between two knots of the stance. A flat sole needs no such
rows: it is flat on the ground by Eq. (5.56).
Only sphere-face pairs that come within :attr:`CollisionSettings.screen` of the face at a
knot of the warm start get rows (the clearance replay of :mod:`cwslib.walls.clearance`
checks all of them afterwards).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cwslib.settings import at_least, nonnegative, positive, require
from cwslib.walls.clearance import HalfSpace, link_geometries, scene_half_spaces
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import ContactSpec, WallsScene

__all__ = ["CollisionSettings", "SceneCollisions", "scene_collisions"]


@dataclass(frozen=True, kw_only=True)
class CollisionSettings:
    """Collision avoidance of the optimized motion (config ``collision``).

    Attributes
    ----------
    enabled : bool
        Add the rows to phase 3 (phase 1, the thesis's unoptimized motion, has none unless
        ``initial``).
    initial : bool
        Also add them to phase 1.
    n_spheres : int
        Spheres per link (:func:`~cwslib.robots.link_spheres.fit_link_spheres`).
    samples : int
        Samples per interval strictly between knots (``s = k / (samples + 1)``).
    screen : float
        Sphere-face pairs farther than this at every knot of the warm start get no rows (m).
    margin : float
        Extra clearance of every sphere (m).
    tip_depth : float
        A hand's contact-body vertices this close to the foremost along its approach axis
        are held off its wall at the stance knots (m).
    """

    enabled: bool = True
    initial: bool = False
    n_spheres: int = 6
    samples: int = 3
    screen: float = 0.3
    margin: float = 0.0
    tip_depth: float = 0.02

    def __post_init__(self) -> None:
        require(at_least(self, 1, "n_spheres"), at_least(self, 0, "samples"),
                positive(self, "screen"), nonnegative(self, "margin", "tip_depth"))

    @property
    def fractions(self) -> NDArray[np.float64]:
        """The sample values ``s`` in (0, 1)."""
        return np.arange(1, self.samples + 1) / (self.samples + 1)


@dataclass
class SceneCollisions:
    """The spheres, the faces and the contact exclusions of a robot in a walls scene.

    Attributes
    ----------
    spheres : list
        :class:`~cwslib.robots.link_spheres.LinkSpheres` of the robot's links.
    planes : list of HalfSpace
        The faces (:func:`cwslib.walls.clearance.scene_half_spaces`).
    contact_spheres : dict of str to ndarray
        Per contact, the indices (in the stacked spheres) of its contact bodies' spheres.
    tips : dict of str to ndarray
        Per non-flat contact with contact bodies, the fingertip vertices (k, 3) in its frame.
    settings : CollisionSettings
    """

    spheres: list
    planes: list[HalfSpace]
    contact_spheres: dict[str, NDArray[np.int64]]
    tips: dict[str, NDArray[np.float64]]
    settings: CollisionSettings

    @property
    def radii(self) -> NDArray[np.float64]:
        """Radii of the stacked spheres."""
        return np.concatenate([np.asarray(s.radii, float) for s in self.spheres])

    @property
    def links(self) -> list[str]:
        """The link of every stacked sphere."""
        return [s.body for s in self.spheres for _ in range(len(s.radii))]

    def centers_expr(self, robot: WholeBody) -> ca.SX:
        """World centres (3 x spheres) as SX of ``robot.kinematics.q``."""
        kin = robot.kinematics
        cols = []
        for s in self.spheres:
            R, p = kin.frame_placement_expr(int(s.frame_id))
            C = np.asarray(s.centers_frame, float)
            cols.append(ca.mtimes(R, ca.DM(C.T)) + ca.repmat(p, 1, len(C)))
        return ca.horzcat(*cols)

    def distances(self, robot: WholeBody, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """``n . c - d - r`` (spheres x planes) at a numeric ``q``."""
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, np.asarray(q, float))
        C = []
        for s in self.spheres:
            M = data.oMf[int(s.frame_id)]
            C.append(np.asarray(s.centers_frame, float) @ np.asarray(M.rotation).T
                     + np.asarray(M.translation))
        N = np.array([h.normal for h in self.planes])
        d = np.array([h.offset for h in self.planes])
        return np.vstack(C) @ N.T - d - self.radii[:, None]


def _contact_spheres(links: list[str], contacts: Sequence[ContactSpec]) -> dict[str, NDArray]:
    out = {}
    for c in contacts:
        pat = c.bodies
        out[c.name] = np.array([k for k, name in enumerate(links)
                                if pat is not None and re.fullmatch(pat, name)], dtype=np.int64)
    return out


def _tips(robot: WholeBody, geom: pin.GeometryModel, c: ContactSpec,
          depth: float) -> NDArray[np.float64]:
    """Vertices of ``c``'s contact bodies (nominal posture, in ``c.frame``) within ``depth``
    of the foremost along ``c.approach``."""
    model = robot.model
    data, gdata = model.createData(), geom.createData()
    pin.framesForwardKinematics(model, data, robot.q_nominal)
    pin.updateGeometryPlacements(model, data, geom, gdata)
    Mc = data.oMf[model.getFrameId(c.frame)]
    pts = []
    for g in link_geometries(model, geom):
        if g.kind == "mesh" and re.fullmatch(c.bodies, g.link):
            M = Mc.actInv(gdata.oMg[g.index])
            pts.append(g.vertices @ np.asarray(M.rotation).T + np.asarray(M.translation))
    if not pts:
        return np.zeros((0, 3))
    P = np.vstack(pts)
    a = P @ np.asarray(c.approach, float)
    return P[a >= a.max() - depth]


def scene_collisions(
    robot: WholeBody, scene: WallsScene, geom: pin.GeometryModel, spheres: list,
    settings: CollisionSettings,
) -> SceneCollisions:
    """The :class:`SceneCollisions` of fitted ``spheres`` (of ``geom``'s links) in ``scene``."""
    links = [s.body for s in spheres for _ in range(len(s.radii))]
    tips = {c.name: _tips(robot, geom, c, settings.tip_depth) for c in scene.contacts
            if c.bodies is not None and not c.flat and c.approach is not None}
    return SceneCollisions(spheres, scene_half_spaces(scene), _contact_spheres(links,
                                                                               scene.contacts),
                           tips, settings)
