"""A robot description as data: its model, nominal posture, limits and contacts.

:class:`RobotSpec` and its :class:`RobotContactSpec` contacts are the one declaration of a
robot's settings (``conf/posture/robot/*.yaml``): the posture pipeline's schema derives from
them and their ``__post_init__`` holds the range checks (:mod:`cwslib.settings`), so a wrong
value names its field. :func:`cwslib.robots.nominal_posture` reads the model and nominal
posture; :func:`cwslib.posture.build_posture_problem` the contacts and limits (Sec. 5.4.2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cwslib.settings import nonnegative, one_of, require

__all__ = ["CONTACT_ROLES", "RobotContactSpec", "RobotSpec"]

#: What a contact of a robot description is: feet stand on the ground or on stepping stones,
#: hands touch a table or wall.
CONTACT_ROLES = ("foot", "hand")


@dataclass(frozen=True)
class RobotContactSpec:
    """A contact of a robot description (:class:`RobotSpec`), as data.

    ``frame``, ``points``, ``radius``, ``align``, ``side_axis``, ``max_side_cos``,
    ``max_force`` and ``keep_out`` mean what they mean for a
    :class:`~cwslib.posture.surfaces.PostureContact` (as tuples: round feet give sphere
    centres and their radius, flat soles their corners with ``align``, a hand its 200 N
    ``max_force``); the surface, friction and cone come from the terrain
    (:class:`cwslib.posture.TerrainSpec`).

    Parameters
    ----------
    frame : str
        Pinocchio frame carrying the contact points.
    role : {"foot", "hand"}
        Feet go on the ground or on stepping stones, hands on a table or wall.
    points : sequence of (float, float, float)
        Contact points in the frame (at least one).
    radius : float
        Radius (>= 0) of a round foot whose collision sphere centres are ``points``.
    align : bool
        The frame's z axis along the surface normal (a flat sole).
    side_axis : (float, float, float), optional
        Nonzero frame axis of a foot round only about it (``max_side_cos`` bounds the cosine
        between it and the surface normal, in (0, 1]).
    max_force : float, optional
        Bound (> 0) of the contact force polytope, Eq. (3.3).
    nominal_xy : (float, float), optional
        Where this foot stands in the nominal stance (stone centres, initial stance); by
        default its contact point in the nominal posture.
    keep_out : sequence of (float, float, float, float)
        Rows ``(x, y, z, h)``, ``h >= 0``: frame points kept ``h`` off the contact plane.
    """

    frame: str
    role: str = "foot"
    points: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),)
    radius: float = 0.0
    align: bool = False
    side_axis: tuple[float, float, float] | None = None
    max_side_cos: float = 1.0
    max_force: float | None = None
    nominal_xy: tuple[float, float] | None = None
    keep_out: tuple[tuple[float, float, float, float], ...] = ()

    def __post_init__(self) -> None:
        require(
            [("keep_out", lambda: all(len(k) == 4 and k[3] >= 0 for k in self.keep_out),
              "a list of [x, y, z, clearance >= 0]")],
            one_of(self, "role", CONTACT_ROLES),
            [("points", lambda: len(self.points) >= 1 and all(len(p) == 3 for p in self.points),
              "a list of [x, y, z]")],
            nonnegative(self, "radius"),
            [("side_axis", lambda: self.side_axis is None or (len(self.side_axis) == 3
                                                              and any(self.side_axis)),
              "a nonzero [x, y, z] or null"),
             ("max_side_cos", lambda: 0 < self.max_side_cos <= 1,
              f"in (0, 1], got {self.max_side_cos}"),
             ("max_force", lambda: self.max_force is None or self.max_force > 0,
              f"must be > 0 or null, got {self.max_force}"),
             ("nominal_xy", lambda: self.nominal_xy is None or len(self.nominal_xy) == 2,
              "[x, y] or null")],
        )


@dataclass(frozen=True)
class RobotSpec:
    """A robot for the posture problem, as data (Sec. 5.4.2 uses Atlas and Little Dog).

    Parameters
    ----------
    name : str
        Label (problem names start with it).
    urdf : str
        :func:`cwslib.robots.robot_urdf_path` name, a path, or a path relative to
        :func:`cwslib.robots.robot_data_dir` (e.g. ``go1_description/urdf/go1.urdf``).
    free_flyer : bool
        Free-flyer root (required: the posture problem moves the base).
    srdf, reference : str, optional
        Nominal posture from an SRDF reference configuration (path as ``urdf``); both or
        neither.
    joints : dict of str to float
        Nominal joint values; keys are regular expressions matched (``re.fullmatch``)
        against joint names, applied in order after the SRDF posture.
    base_height : float, optional
        Nominal base height; by default the base is lowered until the lowest foot contact
        point touches ``z = 0``.
    joint_limits : dict of str to (float, float)
        Extra joint bounds ``(lower, upper)``, ``lower <= upper``, keys as ``joints``
        (intersected with the URDF's limits).
    clearance : dict of str to float
        Frames kept above a height (no penetration of the ground).
    upright : dict of str to float
        Frames whose z axis stays within an angle in (0, 90] degrees of the vertical.
    min_distance : sequence of (str, str, float)
        Frame pairs with a minimum horizontal distance (>= 0).
    mass_range : (float, float), optional
        Expected total mass ``0 < min <= max`` (kg): a wrong or broken URDF is reported
        before any solve.
    contacts : dict of str to RobotContactSpec
        Contacts by label, in order (at least one).
    """

    name: str
    urdf: str
    free_flyer: bool = True
    srdf: str | None = None
    reference: str | None = None
    joints: dict[str, float] = field(default_factory=dict)
    base_height: float | None = None
    joint_limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    clearance: dict[str, float] = field(default_factory=dict)
    upright: dict[str, float] = field(default_factory=dict)
    min_distance: tuple[tuple[str, str, float], ...] = ()
    mass_range: tuple[float, float] | None = None
    contacts: dict[str, RobotContactSpec] = field(default_factory=dict)

    def __post_init__(self) -> None:
        require([
            ("free_flyer", lambda: self.free_flyer,
             "the posture problem moves the base: use true"),
            ("contacts", lambda: len(self.contacts) >= 1, "at least one contact"),
            ("reference", lambda: (self.srdf is None) == (self.reference is None),
             "give srdf and reference together"),
            ("joint_limits", lambda: all(len(v) == 2 and v[0] <= v[1]
                                         for v in self.joint_limits.values()),
             "each a [lower, upper] with lower <= upper"),
            ("upright", lambda: all(0 < v <= 90 for v in self.upright.values()),
             "angles in (0, 90] degrees"),
            ("min_distance", lambda: all(len(v) == 3 and float(v[2]) >= 0
                                         for v in self.min_distance),
             "each a [frame, frame, distance >= 0]"),
            ("mass_range", lambda: self.mass_range is None or (
                len(self.mass_range) == 2 and 0 < self.mass_range[0] <= self.mass_range[1]),
             "[min, max] kg or null"),
        ])
