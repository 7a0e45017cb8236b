"""The walls scene of Sec. 5.5.2 and its contact sequence (thesis code ``testAtlasTrapStepping3``).

Two vertical walls parallel to the walking direction ``x`` (inner faces at ``y = +-inner_y``),
the ground ``z = 0`` with an optional gap (the "trap"), and contacts of robot frames on those
surfaces, each active during a list of stances (inclusive knot ranges). During a stance a
contact does not move; between stances it is in the air.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.settings import Check, at_least, nonnegative, one_of, positive, require

__all__ = ["SURFACES", "Plane", "ContactSpec", "WallsContact", "WallsGeometry", "WallsScene",
           "walls_surfaces"]


@dataclass(frozen=True)
class Plane:
    """A flat contact surface ``n . (x - point) = 0`` with an admissible box for the points.

    Attributes
    ----------
    name : str
    point, normal : ndarray, shape (3,)
        A point of the plane and its unit normal towards the robot (the friction cone axis).
    tangent : ndarray, shape (3,)
        Direction of the friction cone's edge 0 (:class:`cwslib.Contact` ``tangent``).
    lower, upper : ndarray, shape (3,)
        Box of admissible contact points (``+-inf`` where free).
    """

    name: str
    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    tangent: NDArray[np.float64]
    lower: NDArray[np.float64] = field(default_factory=lambda: np.full(3, -np.inf))
    upper: NDArray[np.float64] = field(default_factory=lambda: np.full(3, np.inf))

    def distance(self, p: ArrayLike) -> NDArray[np.float64]:
        """Signed distance of points (rows) to the plane, positive on the robot's side."""
        P = np.atleast_2d(np.asarray(p, dtype=float))
        return (P - self.point) @ self.normal


#: The surfaces of :func:`walls_surfaces` (the keys of :attr:`WallsScene.surfaces`).
SURFACES = ("ground", "left_wall", "right_wall")


@dataclass(frozen=True, kw_only=True)
class WallsContact:
    """A contact of the robot: points of a frame that touch one surface (config
    ``robot.contacts.<name>``; its stances come from the contact sequence, :class:`ContactSpec`).

    Attributes
    ----------
    frame : str
        Pinocchio frame carrying the points.
    surface : str
        One of :data:`SURFACES` (the key of its :class:`Plane` in :attr:`WallsScene.surfaces`).
    points : tuple of (x, y, z)
        Contact points in the frame.
    mu, num_edges, max_force
        Friction model (Eq. 3.2; ``max_force`` gives the bounded polytope of Eq. 3.3).
    flat : bool
        The frame's z axis along the surface normal (a sole flat on the ground).
    approach : (x, y, z), optional
        Frame axis that points into the surface (``-normal``) within ``approach_cos``.
    approach_cos : float
    swing_clearance : float, optional
        Distance of the points from the surface when in the air (default: the NLP's
        :attr:`cwslib.walls.phases.SolverOptions.swing_clearance`).
    bodies : str, optional
        Regular expression of the links (collision geometries' parent frames) that touch the
        surface with this contact: during a stance their spheres are not held off its surface
        (:mod:`cwslib.walls.collision`).
    """

    frame: str
    surface: str = "ground"
    points: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),)
    mu: float = 1.0
    num_edges: int = 4
    max_force: float | None = None
    flat: bool = False
    approach: tuple[float, float, float] | None = None
    approach_cos: float = 0.0
    swing_clearance: float | None = None
    bodies: str | None = None

    def __post_init__(self) -> None:
        pts = self.points
        require(
            one_of(self, "surface", SURFACES),
            [("points", lambda: len(pts) >= 1 and all(len(p) == 3 for p in pts),
              f"a list of [x, y, z], got {_plain(pts)}")],
            nonnegative(self, "mu"), at_least(self, 3, "num_edges"),
            [("max_force", self.max_force is None or self.max_force > 0,
              f"must be > 0 or null, got {self.max_force}"),
             ("approach", self.approach is None or len(self.approach) == 3,
              f"[x, y, z] or null, got {_plain(self.approach)}"),
             ("approach_cos", -1 <= self.approach_cos <= 1,
              f"must be in [-1, 1], got {self.approach_cos}"),
             ("swing_clearance", self.swing_clearance is None or self.swing_clearance >= 0,
              f"must be >= 0 or null, got {self.swing_clearance}"),
             ("points", lambda: not self.flat or np.ptp(np.asarray(pts, float)[:, 2]) <= 1e-12,
              "flat contact points must share their z")],
        )


def _plain(value: object) -> object:
    """``value`` without numpy scalar reprs (for messages)."""
    return np.asarray(value).tolist() if value is not None else None


@dataclass(frozen=True, kw_only=True)
class ContactSpec(WallsContact):
    """A :class:`WallsContact` in the scene: its name and stances (keyword construction).

    Attributes
    ----------
    name : str
        Label (``left_foot``, ``right_hand``, ...).
    stances : tuple of (int, int)
        Inclusive knot ranges in contact, increasing and disjoint.
    regions : tuple of (float, float) or None
        Per stance, bounds on the ``x`` of the points (e.g. before / after the gap).

    The inherited ``points`` (and ``approach``) are held as arrays, shape (k, 3) (and (3,)).
    """

    name: str
    stances: tuple[tuple[int, int], ...]
    regions: tuple[tuple[float, float] | None, ...] = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "points", np.asarray(self.points, float).reshape(-1, 3))
        if self.approach is not None:
            object.__setattr__(self, "approach", np.asarray(self.approach, float))
        stances = tuple((int(a), int(b)) for a, b in self.stances)
        object.__setattr__(self, "stances", stances)
        for (a, b), nxt in zip(stances, stances[1:] + ((10**9, 10**9),), strict=True):
            if not (0 <= a <= b < nxt[0] - 1):
                raise ValueError(
                    f"contact {self.name}: stances must be increasing, disjoint and separated "
                    f"by at least one knot in the air, got {[list(s) for s in stances]}"
                )
        regions = tuple(self.regions) or (None,) * len(stances)
        if len(regions) != len(stances):
            raise ValueError(f"contact {self.name}: one region per stance")
        object.__setattr__(self, "regions", regions)

    @classmethod
    def of(
        cls,
        name: str,
        contact: WallsContact,
        stances: tuple[tuple[int, int], ...],
        regions: tuple[tuple[float, float] | None, ...] = (),
    ) -> ContactSpec:
        """``contact`` (every :class:`WallsContact` field) with a name and its stances."""
        own = {f.name: getattr(contact, f.name) for f in fields(WallsContact)}
        return cls(name=name, stances=stances, regions=regions, **own)

    @property
    def is_bounded(self) -> bool:
        """True for a bounded force polytope (Eq. 3.3)."""
        return self.max_force is not None

    def stance_at(self, knot: int) -> int | None:
        """Index of the stance containing ``knot`` (``None`` in the air)."""
        for s, (a, b) in enumerate(self.stances):
            if a <= knot <= b:
                return s
        return None

    def contacts(self, points: ArrayLike, plane: Plane) -> list[Contact]:
        """:class:`cwslib.Contact` objects at world points (rows) on ``plane``."""
        return [
            Contact(p, plane.normal, self.mu, self.num_edges, self.max_force, plane.tangent)
            for p in np.atleast_2d(np.asarray(points, dtype=float))
        ]


@dataclass(frozen=True, kw_only=True)
class WallsGeometry:
    """The walls (boxes outside ``|y| < inner_y``), the hands' zone on them and the floor gap
    (config ``scene``; thesis code: inner faces at +-0.85 m for Atlas, 2 m long and high).

    Attributes
    ----------
    inner_y : float, optional
        Inner faces at ``y = +-inner_y``; ``None``: the hands' lateral reach less
        ``reach_margin`` (:meth:`placed`, :func:`cwslib.walls.robot.hand_reach`).
    reach_margin : float
    thickness, height : float
    x : (float, float)
        Extent of the walls along the walking direction.
    hand_z : (float, float)
        Heights between which the hands touch the walls.
    gap_x, gap_y : (float, float), optional
        The floor gap (the thesis code's "trap").
    """

    inner_y: float | None = None
    reach_margin: float = 0.05
    thickness: float = 0.1
    x: tuple[float, float] = (-1.0, 2.0)
    height: float = 2.0
    hand_z: tuple[float, float] = (0.0, math.inf)
    gap_x: tuple[float, float] | None = None
    gap_y: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        def interval(name: str, optional: bool = False) -> Check:
            v = getattr(self, name)
            return (name, lambda: (optional and v is None) or (len(v) == 2 and v[0] < v[1]),
                    f"[min, max] with min < max{' or null' if optional else ''}, got {_plain(v)}")

        require(
            [("inner_y", self.inner_y is None or self.inner_y > 0,
              f"must be > 0 or null, got {self.inner_y}")],
            positive(self, "thickness", "height"),
            [interval("x"), interval("hand_z"), interval("gap_x", True),
             ("gap_y", lambda: self.gap_y is None or len(self.gap_y) == 2,
              f"[min, max] or null, got {_plain(self.gap_y)}")],
        )

    def placed(self, reach: float) -> WallsGeometry:
        """The geometry with ``inner_y`` set: as given, else ``reach`` (the hands' lateral
        reach, m) less :attr:`reach_margin`, rounded to the cm."""
        if self.inner_y is not None:
            return self
        return replace(self, inner_y=round(float(reach) - self.reach_margin, 2))

    def boxes(self) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """Axis-aligned boxes ``name -> (lower, upper)`` of the walls."""
        y0, t = self.inner_y, self.thickness
        lo_x, hi_x = self.x
        return {
            "left_wall": (np.array([lo_x, y0, 0.0]), np.array([hi_x, y0 + t, self.height])),
            "right_wall": (np.array([lo_x, -y0 - t, 0.0]), np.array([hi_x, -y0, self.height])),
        }

    def in_gap(self, p: ArrayLike, margin: float = 0.0) -> NDArray[np.bool_]:
        """Whether points (rows) are over the gap (grown by ``margin``)."""
        P = np.atleast_2d(np.asarray(p, dtype=float))
        if self.gap_x is None:
            return np.zeros(len(P), dtype=bool)
        gy = self.gap_y or (-np.inf, np.inf)
        return (
            (P[:, 0] > self.gap_x[0] - margin)
            & (P[:, 0] < self.gap_x[1] + margin)
            & (P[:, 1] > gy[0] - margin)
            & (P[:, 1] < gy[1] + margin)
        )


def walls_surfaces(geometry: WallsGeometry) -> dict[str, Plane]:
    """The ground and the two inner wall faces (edge-0 tangents along ``x``); hands on the
    walls between heights ``geometry.hand_z`` and within the walls' ``x`` extent."""
    if geometry.inner_y is None:
        raise ValueError("walls_surfaces: the geometry's inner_y is not set (placed)")
    y0, hand_z = geometry.inner_y, geometry.hand_z
    ex = np.array([1.0, 0.0, 0.0])
    box_lo = np.array([geometry.x[0], -np.inf, hand_z[0]])
    box_hi = np.array([geometry.x[1], np.inf, hand_z[1]])
    return {
        "ground": Plane("ground", np.zeros(3), np.array([0.0, 0.0, 1.0]), ex),
        "left_wall": Plane("left_wall", np.array([0.0, y0, 0.0]), np.array([0.0, -1.0, 0.0]),
                           ex, box_lo, box_hi),
        "right_wall": Plane("right_wall", np.array([0.0, -y0, 0.0]), np.array([0.0, 1.0, 0.0]),
                            ex, box_lo, box_hi),
    }


@dataclass(frozen=True)
class WallsScene:
    """Knots, surfaces and contacts of the walls trajectory.

    Attributes
    ----------
    num_knots : int
    surfaces : dict of str to Plane
    contacts : tuple of ContactSpec
    geometry : WallsGeometry
    """

    num_knots: int
    surfaces: dict[str, Plane]
    contacts: tuple[ContactSpec, ...]
    geometry: WallsGeometry

    def __post_init__(self) -> None:
        object.__setattr__(self, "contacts", tuple(self.contacts))
        names = [c.name for c in self.contacts]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate contact names {names}")
        for c in self.contacts:
            if c.surface not in self.surfaces:
                raise ValueError(f"contact {c.name}: unknown surface {c.surface!r}")
            if c.stances and c.stances[-1][1] >= self.num_knots:
                raise ValueError(f"contact {c.name}: stance beyond the last knot")
        for k in range(self.num_knots):
            if not any(not c.is_bounded for c in self.active(k)):
                raise ValueError(f"knot {k}: no unbounded (ground) contact is active")

    def active(self, knot: int) -> list[ContactSpec]:
        """Contacts in contact at ``knot``, in :attr:`contacts` order."""
        return [c for c in self.contacts if c.stance_at(knot) is not None]

    def mode(self, knot: int) -> tuple[int, tuple[int, ...]]:
        """``(unbounded rays, edges per bounded contact)`` at ``knot``: the shape of the
        certificate (:class:`cwslib.walls.casadi_certificate.CasadiCertificate`)."""
        act = self.active(knot)
        rays = sum(len(c.points) * c.num_edges for c in act if not c.is_bounded)
        hands = tuple(c.num_edges for c in act if c.is_bounded for _ in c.points)
        return rays, hands

    def single_knot(self, knot: int) -> WallsScene:
        """The scene reduced to one knot: the contacts active there, in one stance each."""
        contacts = []
        for c in self.active(knot):
            s = c.stance_at(knot)
            contacts.append(replace(c, stances=((0, 0),), regions=(c.regions[s],)))
        return WallsScene(1, self.surfaces, tuple(contacts), self.geometry)

    def plane(self, contact: ContactSpec) -> Plane:
        """The surface of ``contact``."""
        return self.surfaces[contact.surface]

    def contact_set(
        self, knot: int, points: dict[str, ArrayLike]
    ) -> tuple[list[Contact], list[str]]:
        """:class:`cwslib.Contact` objects of the active contacts at world ``points``
        (``name -> (k, 3)``), unbounded first then bounded (the certificate's order), and
        the contact name of each."""
        out, labels = [], []
        for bounded in (False, True):
            for c in self.active(knot):
                if c.is_bounded == bounded:
                    cs = c.contacts(points[c.name], self.plane(c))
                    out += cs
                    labels += [c.name] * len(cs)
        return out, labels

