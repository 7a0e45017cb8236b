"""Structured config of the Section-5.4 posture pipeline (``conf/posture``).

A case is a robot (``conf/posture/robot/*.yaml``: a :class:`cwslib.robots.RobotSpec`) on a
terrain (``conf/posture/terrain/*.yaml``: a :class:`cwslib.posture.TerrainSpec`); those library
classes are the one declaration of their settings, defaults and range checks, and the Hydra
schema derives from them (:func:`experiments.config.schema_of`). Only what the app alone reads
is declared here: the pybullet collision boxes of a robot (:class:`PostureRobot`), the push
test and the IPOPT settings.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from cwslib.posture import TerrainSpec, box_collision_urdf
from cwslib.posture.hold import HoldGains
from cwslib.robots import RobotSpec, data_path
from experiments.config import Check, at_least, positive, schema_of

__all__ = [
    "HOLDS",
    "BoxConfig",
    "CaseConfig",
    "NLPConfig",
    "PostureConfig",
    "PostureRobot",
    "PushConfig",
]


#: Joint holds of the push test (:attr:`PushConfig.hold`).
HOLDS = ("feedforward", "stiff")


@dataclass
class BoxConfig:
    """A collision box replacing a link's collision geometry in pybullet (link frame)."""

    size: list[float]
    xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def checks(self) -> list[Check]:
        return [("size", lambda: len(self.size) == 3 and min(self.size) > 0,
                 "three positive sizes"),
                ("xyz", lambda: len(self.xyz) == 3, "[x, y, z]")]


@dataclass(frozen=True)
class PostureRobot(RobotSpec):
    """A robot (``conf/posture/robot/<name>.yaml``): the library's :class:`RobotSpec` plus the
    collision boxes only the app's pybullet scene reads (``sim_boxes``: link -> box)."""

    sim_boxes: dict[str, BoxConfig] = field(default_factory=dict)

    def sim_urdf(self) -> str:
        """The URDF pybullet loads: :attr:`urdf`, with :attr:`sim_boxes` if any."""
        path = data_path(self.urdf)
        if not self.sim_boxes:
            return path
        boxes = {k: (list(b.size), list(b.xyz)) for k, b in self.sim_boxes.items()}
        return str(box_collision_urdf(path, boxes))


@dataclass
class CaseConfig:
    """One case: a robot on a terrain (``humanoid``: TALOS + table, thesis 8.29 -> 27.26 cm;
    ``quadruped``: Solo-12 + stepping stones, thesis 4.2 -> 8.07 cm)."""

    enabled: bool = True
    robot: PostureRobot = MISSING
    terrain: TerrainSpec = MISSING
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
    """pybullet push test (cwslib.sim.push_test).

    ``hold``: how the joints hold the posture, ``feedforward`` (torque control, ``tau = g(q*)
    - J(q*)^T f + PD``, ``f`` the planned contact forces of
    :func:`cwslib.posture.hold.planned_forces`, gains ``gains``) or ``stiff`` (rigid position
    servos, the hold before issue 24)."""

    enabled: bool = True
    n_directions: int = 16
    refine: bool = True
    ramp_rate: float = 0.5
    time_step: float = 1e-3
    hold: str = "feedforward"
    gains: HoldGains = field(default_factory=HoldGains)

    def checks(self) -> list[Check]:
        return [*at_least(self, 1, "n_directions"), *positive(self, "ramp_rate", "time_step"),
                ("hold", lambda: self.hold in HOLDS, f"one of {', '.join(HOLDS)}")]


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


ConfigStore.instance().store(name="posture_schema", node=schema_of(PostureConfig))
