"""Structured config of the Section-5.4 posture pipeline (``conf/posture``) and its conversion
to the library's specs (:class:`cwslib.posture.RobotSpec`, :class:`cwslib.posture.TerrainSpec`).

The config dataclasses mirror the spec classes field by field (OmegaConf needs lists where the
frozen specs hold tuples) and add what only the app needs (pybullet collision boxes, push-test
and IPOPT settings, range checks); :func:`experiments.config.to_spec` builds a spec by keyword
from the same-named fields.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from cwslib.posture import (
    PatchSpec,
    RobotContactSpec,
    RobotSpec,
    StonesSpec,
    TerrainSpec,
    box_collision_urdf,
    data_path,
)
from experiments.config import Check, at_least, nonnegative, positive, to_spec

__all__ = [
    "APP_ONLY_FIELDS",
    "BoxConfig",
    "CaseConfig",
    "ContactConfig",
    "NLPConfig",
    "PatchConfig",
    "PostureConfig",
    "PushConfig",
    "RobotConfig",
    "StonesConfig",
    "TerrainConfig",
]

#: Config fields with no counterpart in the library's spec (read by the app only).
APP_ONLY_FIELDS = {"RobotConfig": {"sim_boxes"}}


def _vector(value: list | None, size: int) -> bool:
    """``value`` is a list of ``size`` numbers."""
    return value is not None and len(value) == size


@dataclass
class ContactConfig:
    """A robot contact (``conf/posture/robot/*.yaml``), see :class:`RobotContactSpec`."""

    frame: str = MISSING
    role: str = "foot"
    points: list[list[float]] = field(default_factory=lambda: [[0.0, 0.0, 0.0]])
    radius: float = 0.0
    align: bool = False
    side_axis: list[float] | None = None
    max_side_cos: float = 1.0
    max_force: float | None = None
    nominal_xy: list[float] | None = None
    keep_out: list[list[float]] = field(default_factory=list)

    def checks(self) -> list[Check]:
        return [
            ("keep_out", lambda: all(len(k) == 4 and k[3] >= 0 for k in self.keep_out),
             "a list of [x, y, z, clearance >= 0]"),
            ("role", lambda: self.role in ("foot", "hand"), f"foot or hand, got {self.role}"),
            ("points", lambda: len(self.points) >= 1 and all(_vector(p, 3) for p in self.points),
             "a list of [x, y, z]"),
            *nonnegative(self, "radius"),
            ("side_axis", lambda: self.side_axis is None or (_vector(self.side_axis, 3)
                                                             and any(self.side_axis)),
             "a nonzero [x, y, z] or null"),
            ("max_side_cos", lambda: 0 < self.max_side_cos <= 1,
             f"in (0, 1], got {self.max_side_cos}"),
            ("max_force", lambda: self.max_force is None or self.max_force > 0,
             f"must be > 0 or null, got {self.max_force}"),
            ("nominal_xy", lambda: self.nominal_xy is None or _vector(self.nominal_xy, 2),
             "[x, y] or null"),
        ]

    def spec(self) -> RobotContactSpec:
        """The library's :class:`RobotContactSpec`."""
        return to_spec(RobotContactSpec, self)


@dataclass
class BoxConfig:
    """A collision box replacing a link's collision geometry in pybullet (link frame)."""

    size: list[float] = MISSING
    xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def checks(self) -> list[Check]:
        return [("size", lambda: _vector(self.size, 3) and min(self.size) > 0,
                 "three positive sizes"),
                ("xyz", lambda: _vector(self.xyz, 3), "[x, y, z]")]


@dataclass
class RobotConfig:
    """A robot (``conf/posture/robot/<name>.yaml``), see :class:`RobotSpec`."""

    name: str = MISSING
    urdf: str = MISSING
    free_flyer: bool = True
    srdf: str | None = None
    reference: str | None = None
    joints: dict[str, float] = field(default_factory=dict)
    base_height: float | None = None
    joint_limits: dict[str, list[float]] = field(default_factory=dict)
    clearance: dict[str, float] = field(default_factory=dict)
    upright: dict[str, float] = field(default_factory=dict)
    min_distance: list[Any] = field(default_factory=list)
    mass_range: list[float] | None = None
    contacts: dict[str, ContactConfig] = field(default_factory=dict)
    sim_boxes: dict[str, BoxConfig] = field(default_factory=dict)

    def sim_urdf(self) -> str:
        """The URDF pybullet loads: :attr:`urdf`, with :attr:`sim_boxes` if any."""
        path = data_path(self.urdf)
        if not self.sim_boxes:
            return path
        boxes = {k: (list(b.size), list(b.xyz)) for k, b in self.sim_boxes.items()}
        return str(box_collision_urdf(path, boxes))

    def checks(self) -> list[Check]:
        return [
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
                _vector(self.mass_range, 2) and 0 < self.mass_range[0] <= self.mass_range[1]),
             "[min, max] kg or null"),
        ]

    def spec(self) -> RobotSpec:
        """The library's :class:`RobotSpec` (by keyword)."""
        return to_spec(RobotSpec, self,
                       contacts={k: c.spec() for k, c in self.contacts.items()},
                       min_distance=tuple((str(a), str(b), float(d))
                                          for a, b, d in self.min_distance))


@dataclass
class StonesConfig:
    """Stepping stones (:class:`StonesSpec`), one per foot."""

    top_half: float = 0.03
    bottom_half: float = 0.09
    height: float = 0.05
    shrink: float = 0.3
    centres: list[list[float]] | None = None

    def checks(self) -> list[Check]:
        return [
            *positive(self, "top_half"),
            ("bottom_half", lambda: self.bottom_half > self.top_half, "must exceed top_half"),
            *positive(self, "height"),
            ("shrink", lambda: 0 <= self.shrink < 1, f"in [0, 1), got {self.shrink}"),
            ("centres", lambda: self.centres is None or all(_vector(c, 2) for c in self.centres),
             "a list of [x, y] or null"),
        ]

    def spec(self) -> StonesSpec:
        """The library's :class:`StonesSpec`."""
        return to_spec(StonesSpec, self)


@dataclass
class PatchConfig:
    """A table top or wall for the hands (:class:`PatchSpec`)."""

    lower: list[float] = MISSING
    upper: list[float] = MISSING
    normal: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    target: list[float] | None = None
    mu: float = 0.5
    thickness: float = 0.04
    edge_margin: float = 0.05

    def _axis(self) -> int:
        """The coordinate axis of :attr:`normal` (a signed coordinate axis, checked)."""
        return int(np.argmax(np.abs(np.asarray(self.normal, dtype=float))))

    def _normal_ok(self) -> bool:
        n = np.asarray(self.normal, dtype=float)
        return n.shape == (3,) and np.count_nonzero(n) == 1 and abs(n.sum()) == 1.0

    def checks(self) -> list[Check]:
        def flat() -> bool:
            k = self._axis()
            return self.lower[k] == self.upper[k]

        def wide() -> bool:
            k = self._axis()
            return self.edge_margin >= 0 and all(
                b - a > 2 * self.edge_margin
                for j, (a, b) in enumerate(zip(self.lower, self.upper, strict=True)) if j != k)

        return [
            ("normal", self._normal_ok, f"a signed coordinate axis, got {self.normal}"),
            ("lower", lambda: _vector(self.lower, 3) and _vector(self.upper, 3)
             and all(a <= b for a, b in zip(self.lower, self.upper, strict=True)),
             "[x, y, z] with lower <= upper"),
            ("upper", flat, "the region must be flat along the normal's axis"),
            ("target", lambda: self.target is None or _vector(self.target, 3),
             "[x, y, z] or null"),
            *nonnegative(self, "mu"),
            *positive(self, "thickness"),
            ("edge_margin", wide, "must be >= 0 and leave a nonempty region"),
        ]

    def spec(self) -> PatchSpec:
        """The library's :class:`PatchSpec`."""
        return to_spec(PatchSpec, self)


@dataclass
class TerrainConfig:
    """A terrain (``conf/posture/terrain/<name>.yaml``), see :class:`TerrainSpec`."""

    name: str = MISSING
    ground_mu: float = 1.0
    stones: StonesConfig | None = None
    foot_region: float | None = None
    reach: float = 0.6
    hand: PatchConfig | None = None
    stance_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    com_offset: list[float] | None = None

    def checks(self) -> list[Check]:
        return [
            *nonnegative(self, "ground_mu"),
            ("foot_region", lambda: self.foot_region is None or self.foot_region >= 0,
             "must be >= 0 or null"),
            *positive(self, "reach"),
            ("stance_scale", lambda: _vector(self.stance_scale, 2) and min(self.stance_scale) > 0,
             "two positive factors [x, y]"),
            ("com_offset", lambda: self.com_offset is None or _vector(self.com_offset, 2),
             "[x, y] or null"),
        ]

    def spec(self) -> TerrainSpec:
        """The library's :class:`TerrainSpec` (by keyword)."""
        return to_spec(TerrainSpec, self,
                       stones=None if self.stones is None else self.stones.spec(),
                       hand=None if self.hand is None else self.hand.spec())


@dataclass
class CaseConfig:
    """One case: a robot on a terrain (``humanoid``: TALOS + table, thesis 8.29 -> 27.26 cm;
    ``quadruped``: Solo-12 + stepping stones, thesis 4.2 -> 8.07 cm)."""

    enabled: bool = True
    robot: RobotConfig = MISSING
    terrain: TerrainConfig = MISSING
    num_edges: int = 4

    def _roles(self) -> list[str]:
        return [c.role for c in self.robot.contacts.values()]

    def _centres_ok(self) -> bool:
        stones = self.terrain.stones
        return (stones is None or stones.centres is None
                or len(stones.centres) == self._roles().count("foot"))

    def checks(self) -> list[Check]:
        return [
            *at_least(self, 3, "num_edges"),
            ("terrain.hand", lambda: "hand" not in self._roles() or self.terrain.hand is not None,
             f"robot {self.robot.name} has hand contacts: the terrain needs a hand support"),
            ("robot.contacts", lambda: "foot" in self._roles(),
             "at least one contact with role foot"),
            ("terrain.stones.centres", self._centres_ok, "one stone centre per foot"),
        ]


@dataclass
class PushConfig:
    """pybullet push test (cwslib.sim.push_test)."""

    enabled: bool = True
    n_directions: int = 16
    refine: bool = True
    ramp_rate: float = 0.5
    time_step: float = 1e-3

    def checks(self) -> list[Check]:
        return at_least(self, 1, "n_directions") + positive(self, "ramp_rate", "time_step")


@dataclass
class NLPConfig:
    """IPOPT limits and the SOS multiplier degree."""

    max_iter: int = 300
    max_cpu_time: float = 120.0
    degree: int = 1
    #: cost per metre of the elastic facet stage's slack (see
    #: :func:`cwslib.posture.optimize_posture`); at 1 the Solo-12 elastic stage left the stones
    #: by 9 cm and its snapped stance had no equilibrium, at 3 three feet switch facets, at 10
    #: or more none does
    facet_relaxation: float = 3.0

    def checks(self) -> list[Check]:
        return [*positive(self, "max_iter", "facet_relaxation"),
                ("degree", lambda: self.degree in (1, 2), "must be 1 or 2")]


@dataclass
class PostureConfig:
    """Section-5.4 pipeline configuration (``conf/posture/config.yaml``)."""

    out_dir: str = "results/posture"
    humanoid: CaseConfig = field(default_factory=CaseConfig)
    quadruped: CaseConfig = field(default_factory=CaseConfig)
    push: PushConfig = field(default_factory=PushConfig)
    nlp: NLPConfig = field(default_factory=NLPConfig)


ConfigStore.instance().store(name="posture_schema", node=PostureConfig)
