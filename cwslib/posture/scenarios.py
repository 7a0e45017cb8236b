"""Posture scenarios of Sec. 5.4.2 as data: terrain specs, :func:`build_posture_problem`.

A :class:`~cwslib.robots.RobotSpec` (URDF, contacts as :class:`~cwslib.robots.RobotContactSpec`,
nominal posture, limits; declared in :mod:`cwslib.robots.spec`, re-exported here) and a
:class:`TerrainSpec` (ground or :class:`StonesSpec` stepping stones for the feet, a
:class:`PatchSpec` table or wall for the hands, the initial stance) make a
:class:`cwslib.posture.problem.PostureProblem` with its initial posture
(:func:`cwslib.posture.stance.solve_stance`). Solo-12 stands in for Little Dog, TALOS for Atlas.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cwslib.posture.problem import PostureProblem
from cwslib.posture.stance import solve_stance
from cwslib.posture.surfaces import PlanarSurface, PostureContact, Surface, stepping_stone
from cwslib.robots import (
    RobotContactSpec,
    RobotSpec,
    frame_points,
    match_joints,
    nominal_posture,
    robot_mass,
)
from cwslib.settings import nonnegative, positive, require

__all__ = [
    "PatchSpec",
    "RobotContactSpec",
    "RobotSpec",
    "StonesSpec",
    "TerrainSpec",
    "build_posture_problem",
]


@dataclass(frozen=True)
class StonesSpec:
    """Stepping stones, one per foot (:func:`stepping_stone` frusta).

    ``centres`` (one (x, y) per foot, in contact order) default to the feet's nominal
    positions (:attr:`RobotContactSpec.nominal_xy`)."""

    top_half: float = 0.03
    bottom_half: float = 0.09
    height: float = 0.05
    shrink: float = 0.3
    centres: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:
        require(
            positive(self, "top_half"),
            [("bottom_half", lambda: self.bottom_half > self.top_half, "must exceed top_half")],
            positive(self, "height"),
            [("shrink", lambda: 0 <= self.shrink < 1, f"in [0, 1), got {self.shrink}"),
             ("centres", lambda: self.centres is None or all(len(c) == 2 for c in self.centres),
              "a list of [x, y] or null")],
        )


@dataclass(frozen=True)
class PatchSpec:
    """A bounded flat support for the hands: a table top or a wall.

    The physical support is the axis-aligned slab ``[lower, upper]`` (flat along the axis of
    ``normal``, a signed coordinate axis pointing towards the robot), ``thickness`` deep
    behind its surface. The admissible contact region is the surface inset by
    ``edge_margin`` from its edges, so that the whole hand (TALOS's fingertips spread +-5 cm
    about its contact point) stays on the support. ``target`` is the hand's contact point in
    the initial stance. ``mu`` is the friction coefficient of a hand on it (>= 0).
    """

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    target: tuple[float, float, float] | None = None
    mu: float = 0.5
    thickness: float = 0.04
    edge_margin: float = 0.05

    def __post_init__(self) -> None:
        require(
            [("normal", self._normal_ok, f"a signed coordinate axis, got {self.normal}"),
             ("lower", lambda: len(self.lower) == 3 and len(self.upper) == 3
              and all(a <= b for a, b in zip(self.lower, self.upper, strict=True)),
              "[x, y, z] with lower <= upper"),
             ("upper", lambda: self.lower[self.axis] == self.upper[self.axis],
              "the region must be flat along the normal's axis"),
             ("target", lambda: self.target is None or len(self.target) == 3,
              "[x, y, z] or null")],
            nonnegative(self, "mu"),
            positive(self, "thickness"),
            [("edge_margin", self._region_nonempty, "must be >= 0 and leave a nonempty region")],
        )

    def _normal_ok(self) -> bool:
        n = np.asarray(self.normal, dtype=float)
        return n.shape == (3,) and np.count_nonzero(n) == 1 and abs(n.sum()) == 1.0

    def _region_nonempty(self) -> bool:
        k = self.axis
        return self.edge_margin >= 0 and all(
            b - a > 2 * self.edge_margin
            for j, (a, b) in enumerate(zip(self.lower, self.upper, strict=True)) if j != k)

    @property
    def axis(self) -> int:
        """Coordinate axis of the normal."""
        return int(np.argmax(np.abs(self.normal)))

    def surface(self) -> PlanarSurface:
        """The :class:`PlanarSurface` of the admissible region."""
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        k = self.axis
        rows, rhs = [], []
        for j in range(3):
            if j != k:
                e = np.eye(3)[j]
                rows += [e, -e]
                rhs += [hi[j] - self.edge_margin, -(lo[j] + self.edge_margin)]
        point = 0.5 * (lo + hi)
        return PlanarSurface(point, np.asarray(self.normal, float), np.array(rows), np.array(rhs))

    def slab(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(lower, upper)`` corners of the physical slab."""
        lo, hi = np.array(self.lower, float), np.array(self.upper, float)
        k = self.axis
        top = float(self.lower[k])
        if self.normal[k] > 0:
            lo[k], hi[k] = top - self.thickness, top
        else:
            lo[k], hi[k] = top, top + self.thickness
        return lo, hi


@dataclass(frozen=True)
class TerrainSpec:
    """Where the contacts go (Sec. 5.4.2): feet on the ground or on stepping stones, hands on
    a table or wall; plus the initial stance.

    Parameters
    ----------
    name : str
        Label.
    ground_mu : float
        Friction coefficient (>= 0) of the ground (and of the stones).
    stones : StonesSpec, optional
        Feet on stepping stones with facet search (Eq. 5.34-5.36); else on the ground.
    foot_region : float, optional
        Feet on the ground: each foot stays in its nominal quadrant, at least this far from
        the body's axes (and within ``reach``).
    reach : float
        Half extent of the quadrant regions.
    hand : PatchSpec, optional
        The hands' support (required iff the robot has hand contacts).
    stance_scale : (float, float)
        Initial stance: feet at these positive multiples ``(x, y)`` of their nominal
        positions (on the ground).
    com_offset : (float, float), optional
        Initial stance: horizontal CoM target (a deliberately poor stance).
    """

    name: str
    ground_mu: float = 1.0
    stones: StonesSpec | None = None
    foot_region: float | None = None
    reach: float = 0.6
    hand: PatchSpec | None = None
    stance_scale: tuple[float, float] = (1.0, 1.0)
    com_offset: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        require(
            nonnegative(self, "ground_mu"),
            [("foot_region", lambda: self.foot_region is None or self.foot_region >= 0,
              "must be >= 0 or null")],
            positive(self, "reach"),
            [("stance_scale", lambda: len(self.stance_scale) == 2 and min(self.stance_scale) > 0,
              "two positive factors [x, y]"),
             ("com_offset", lambda: self.com_offset is None or len(self.com_offset) == 2,
              "[x, y] or null")],
        )


def _joint_bounds(
    model: pin.Model, robot: RobotSpec
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Extra bounds on ``q`` from :attr:`RobotSpec.joint_limits` (``+-inf`` elsewhere)."""
    lo = np.full(model.nq, -np.inf)
    hi = np.full(model.nq, np.inf)
    for pattern, (a, b) in robot.joint_limits.items():
        idx = match_joints(model, pattern)
        lo[idx], hi[idx] = a, b
    return lo, hi


def _foot_contact(
    c: RobotContactSpec,
    label: str,
    xy: NDArray[np.float64],
    centre: NDArray[np.float64] | None,
    terrain: TerrainSpec,
    num_edges: int,
) -> tuple[PostureContact, tuple[float, ...]]:
    """A foot on its stepping stone centred at ``centre`` (facet search), else on the ground
    (in its quadrant with ``foot_region``), and its initial target; ``xy`` its nominal
    position."""
    common = {"mu": terrain.ground_mu, "num_edges": num_edges, "max_force": c.max_force,
              "points": np.asarray(c.points, dtype=float), "radius": c.radius,
              "side_axis": None if c.side_axis is None else np.asarray(c.side_axis),
              "max_side_cos": c.max_side_cos, "label": label,
              "keep_out": np.asarray(c.keep_out, dtype=float).reshape(-1, 4)}
    stones = terrain.stones
    if stones is not None:
        assert centre is not None
        surf: Surface = stepping_stone(centre, stones.top_half, stones.bottom_half,
                                       stones.height, stones.shrink)
        return PostureContact(c.frame, surf, **common), (*centre, stones.height)
    surf = PlanarSurface.horizontal(0.0)
    if terrain.foot_region is not None:
        m, r = terrain.foot_region, terrain.reach
        sx, sy = np.sign(xy)
        xlim = (m, r) if sx >= 0 else (-r, -m)
        ylim = (m, r) if sy >= 0 else (-r, -m)
        surf = PlanarSurface.horizontal(0.0, xlim, ylim)
    contact = PostureContact(c.frame, surf, align=c.align, **common)
    return contact, (*(np.asarray(terrain.stance_scale) * xy), 0.0)


def _hand_contact(
    c: RobotContactSpec, label: str, patch: PatchSpec, surf: PlanarSurface, num_edges: int
) -> PostureContact:
    """A hand on ``surf``, the admissible region of its patch."""
    return PostureContact(
        c.frame, surf, patch.mu, num_edges, c.max_force,
        np.asarray(c.points, dtype=float), align=c.align, radius=c.radius,
        label=label, role="hand",
        keep_out=np.asarray(c.keep_out, dtype=float).reshape(-1, 4),
    )


def build_posture_problem(
    robot: RobotSpec, terrain: TerrainSpec, *, num_edges: int = 4, name: str | None = None
) -> PostureProblem:
    """The posture problem of a robot on a terrain, with its initial stance (Sec. 5.4.2).

    Feet stand on the ground (fixed normal ``+z``; flat soles aligned) or each on its own
    stepping stone (facet search, Eq. 5.34-5.36); hands touch ``terrain.hand``. The initial
    posture (:func:`solve_stance`, regularized towards the nominal posture) puts every foot
    at its nominal position times ``stance_scale`` (or at the centre of its stone's top),
    every hand at the patch's target, and the CoM at ``com_offset`` when given.

    Raises
    ------
    ValueError
        When the robot and the terrain do not fit (unknown frames, hands without a support,
        a mass outside ``mass_range``).
    """
    model, q_nom = nominal_posture(robot)
    mass = robot_mass(model)
    if robot.mass_range is not None and not (robot.mass_range[0] <= mass <= robot.mass_range[1]):
        raise ValueError(f"{robot.name}: mass {mass:.2f} kg outside {robot.mass_range}")
    lo, hi = _joint_bounds(model, robot)
    d = model.createData()
    pin.framesForwardKinematics(model, d, q_nom)
    feet = [(k, c) for k, c in robot.contacts.items() if c.role == "foot"]
    hands = [(k, c) for k, c in robot.contacts.items() if c.role == "hand"]
    if hands and terrain.hand is None:
        raise ValueError(f"{robot.name} has hand contacts but terrain {terrain.name} no support")
    if not feet:
        raise ValueError(f"{robot.name} has no foot contacts")
    stones = terrain.stones
    if stones is not None and stones.centres is not None and len(stones.centres) != len(feet):
        raise ValueError(f"{len(stones.centres)} stone centres for {len(feet)} feet")
    contacts, targets = [], {}
    for i, (label, c) in enumerate(feet):
        if c.nominal_xy is not None:
            xy = np.asarray(c.nominal_xy, dtype=float)
        else:
            xy = frame_points(model, d, c.frame, c.points).mean(axis=0)[:2]
        centre = None
        if stones is not None:
            centre = xy if stones.centres is None else np.asarray(stones.centres[i], float)
        contact, targets[c.frame] = _foot_contact(c, label, xy, centre, terrain, num_edges)
        contacts.append(contact)
    if hands:
        patch = terrain.hand
        assert patch is not None
        surf = patch.surface()
        for label, c in hands:
            contacts.append(_hand_contact(c, label, patch, surf, num_edges))
            if patch.target is not None:
                targets[c.frame] = tuple(patch.target)
    prob = PostureProblem(
        model,
        contacts,
        q_nom,
        list(robot.clearance.items()),
        min_distance=[tuple(x) for x in robot.min_distance],  # type: ignore[misc]
        upright=[(f, np.deg2rad(a)) for f, a in robot.upright.items()],
        lower=lo,
        upper=hi,
        name=name or f"{robot.name}_{terrain.name}",
    )
    prob.q0 = solve_stance(prob, targets, com_xy=terrain.com_offset, q_ref=q_nom)
    return prob
