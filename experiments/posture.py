"""Section 5.4 pipeline: static posture optimization for the humanoid and the quadruped.

``python -m experiments.posture`` (dvc stage ``posture``) optimizes the certified support
region margin (Eq. 5.46-5.50) of TALOS (feet on the ground, left hand on a table or wall with
a 200 N force bound) and of Solo-12 on four stepping stones (facet search, Eq. 5.34-5.36),
recomputes the exact margin (Eq. 5.45), checks both postures in pybullet with a push test and
writes ``results/posture/``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import hydra
import numpy as np
import pandas as pd
import pinocchio as pin
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig
from tqdm import tqdm

from cwslib.grasp.geometry import ConvexPolyhedron
from cwslib.margin import support_region
from cwslib.posture import (
    PatchSpec,
    PostureProblem,
    PostureResult,
    RobotContactSpec,
    RobotSpec,
    Slab,
    StonesSpec,
    TerrainSpec,
    box_collision_urdf,
    build_posture_problem,
    data_path,
    optimize_posture,
    posture_scene,
)
from cwslib.sim import PybulletSession, push_test
from experiments.app import run_app
from experiments.config import Check, ConfigError
from experiments.io import ResultWriter, stage

__all__ = ["CASES", "CaseConfig", "PostureConfig", "RobotConfig", "TerrainConfig", "build_problem",
           "run"]


# ----------------------------------------------------------------------------- config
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
            ("keep_out", all(len(k) == 4 and k[3] >= 0 for k in self.keep_out),
             "a list of [x, y, z, clearance >= 0]"),
            ("role", self.role in ("foot", "hand"), f"foot or hand, got {self.role}"),
            ("points", len(self.points) >= 1 and all(len(p) == 3 for p in self.points),
             "a list of [x, y, z]"),
            ("radius", self.radius >= 0, f"must be >= 0, got {self.radius}"),
            ("side_axis", self.side_axis is None or (len(self.side_axis) == 3
                                                     and any(self.side_axis)),
             "a nonzero [x, y, z] or null"),
            ("max_side_cos", 0 < self.max_side_cos <= 1, f"in (0, 1], got {self.max_side_cos}"),
            ("max_force", self.max_force is None or self.max_force > 0,
             f"must be > 0 or null, got {self.max_force}"),
            ("nominal_xy", self.nominal_xy is None or len(self.nominal_xy) == 2,
             "[x, y] or null"),
        ]


@dataclass
class BoxConfig:
    """A collision box replacing a link's collision geometry in pybullet (link frame)."""

    size: list[float] = MISSING
    xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def checks(self) -> list[Check]:
        return [("size", len(self.size) == 3 and min(self.size) > 0, "three positive sizes"),
                ("xyz", len(self.xyz) == 3, "[x, y, z]")]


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
        lims = self.joint_limits.values()
        return [
            ("free_flyer", self.free_flyer, "the posture problem moves the base: use true"),
            ("contacts", len(self.contacts) >= 1, "at least one contact"),
            ("reference", (self.srdf is None) == (self.reference is None),
             "give srdf and reference together"),
            ("joint_limits", all(len(v) == 2 and v[0] <= v[1] for v in lims),
             "each a [lower, upper] with lower <= upper"),
            ("upright", all(0 < v <= 90 for v in self.upright.values()),
             "angles in (0, 90] degrees"),
            ("min_distance", all(len(v) == 3 and float(v[2]) >= 0 for v in self.min_distance),
             "each a [frame, frame, distance >= 0]"),
            ("mass_range", self.mass_range is None or (len(self.mass_range) == 2
                                                       and 0 < self.mass_range[0]
                                                       <= self.mass_range[1]),
             "[min, max] kg or null"),
        ]

    def spec(self) -> RobotSpec:
        """The library's :class:`RobotSpec`."""
        contacts = {
            k: RobotContactSpec(
                c.frame, c.role, tuple(tuple(map(float, p)) for p in c.points), c.radius,
                c.align, None if c.side_axis is None else tuple(c.side_axis),  # type: ignore
                c.max_side_cos, c.max_force,
                None if c.nominal_xy is None else tuple(c.nominal_xy),  # type: ignore
                tuple(tuple(map(float, k)) for k in c.keep_out),  # type: ignore[misc]
            )
            for k, c in self.contacts.items()
        }
        return RobotSpec(
            self.name, self.urdf, contacts, self.free_flyer, self.srdf, self.reference,
            dict(self.joints), self.base_height,
            {k: (float(v[0]), float(v[1])) for k, v in self.joint_limits.items()},
            dict(self.clearance), dict(self.upright),
            tuple((str(a), str(b), float(c)) for a, b, c in self.min_distance),
            None if self.mass_range is None else tuple(self.mass_range),  # type: ignore
        )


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
            ("top_half", self.top_half > 0, f"must be > 0, got {self.top_half}"),
            ("bottom_half", self.bottom_half > self.top_half, "must exceed top_half"),
            ("height", self.height > 0, f"must be > 0, got {self.height}"),
            ("shrink", 0 <= self.shrink < 1, f"in [0, 1), got {self.shrink}"),
            ("centres", self.centres is None or all(len(c) == 2 for c in self.centres),
             "a list of [x, y] or null"),
        ]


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

    def checks(self) -> list[Check]:
        n = np.asarray(self.normal, dtype=float)
        axis_ok = n.shape == (3,) and np.count_nonzero(n) == 1 and abs(n.sum()) == 1.0
        k = int(np.argmax(np.abs(n))) if axis_ok else 0
        return [
            ("normal", axis_ok, f"a signed coordinate axis, got {self.normal}"),
            ("lower", len(self.lower) == 3 and len(self.upper) == 3
             and all(a <= b for a, b in zip(self.lower, self.upper, strict=True)),
             "[x, y, z] with lower <= upper"),
            ("upper", not axis_ok or self.lower[k] == self.upper[k],
             "the region must be flat along the normal's axis"),
            ("target", self.target is None or len(self.target) == 3, "[x, y, z] or null"),
            ("mu", self.mu >= 0, f"must be >= 0, got {self.mu}"),
            ("thickness", self.thickness > 0, f"must be > 0, got {self.thickness}"),
            ("edge_margin", self.edge_margin >= 0
             and all(b - a > 2 * self.edge_margin for j, (a, b) in
                     enumerate(zip(self.lower, self.upper, strict=True)) if not axis_ok or j != k),
             "must be >= 0 and leave a nonempty region"),
        ]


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
            ("ground_mu", self.ground_mu >= 0, f"must be >= 0, got {self.ground_mu}"),
            ("foot_region", self.foot_region is None or self.foot_region >= 0,
             "must be >= 0 or null"),
            ("reach", self.reach > 0, f"must be > 0, got {self.reach}"),
            ("stance_scale", len(self.stance_scale) == 2 and min(self.stance_scale) > 0,
             "two positive factors [x, y]"),
            ("com_offset", self.com_offset is None or len(self.com_offset) == 2,
             "[x, y] or null"),
        ]

    def spec(self) -> TerrainSpec:
        """The library's :class:`TerrainSpec`."""
        st = self.stones
        stones = None if st is None else StonesSpec(
            st.top_half, st.bottom_half, st.height, st.shrink,
            None if st.centres is None else tuple(tuple(c) for c in st.centres),  # type: ignore
        )
        h = self.hand
        hand = None if h is None else PatchSpec(
            tuple(h.lower), tuple(h.upper), tuple(h.normal),  # type: ignore[arg-type]
            None if h.target is None else tuple(h.target), h.mu,  # type: ignore[arg-type]
            h.thickness, h.edge_margin,
        )
        return TerrainSpec(self.name, self.ground_mu, stones, self.foot_region, self.reach, hand,
                           tuple(self.stance_scale),  # type: ignore[arg-type]
                           None if self.com_offset is None else tuple(self.com_offset))  # type: ignore


@dataclass
class CaseConfig:
    """One case: a robot on a terrain (``humanoid``: TALOS + table, thesis 8.29 -> 27.26 cm;
    ``quadruped``: Solo-12 + stepping stones, thesis 4.2 -> 8.07 cm)."""

    enabled: bool = True
    robot: RobotConfig = MISSING
    terrain: TerrainConfig = MISSING
    num_edges: int = 4

    def checks(self) -> list[Check]:
        roles = {c.role for c in self.robot.contacts.values()}
        return [
            ("num_edges", self.num_edges >= 3, f"must be >= 3, got {self.num_edges}"),
            ("terrain.hand", "hand" not in roles or self.terrain.hand is not None,
             f"robot {self.robot.name} has hand contacts: the terrain needs a hand support"),
            ("robot.contacts", "foot" in roles, "at least one contact with role foot"),
            ("terrain.stones.centres", self.terrain.stones is None
             or self.terrain.stones.centres is None
             or len(self.terrain.stones.centres) == sum(c.role == "foot"
                                                        for c in self.robot.contacts.values()),
             "one stone centre per foot"),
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
        return [("n_directions", self.n_directions >= 1, "must be >= 1"),
                ("ramp_rate", self.ramp_rate > 0, "must be > 0"),
                ("time_step", self.time_step > 0, "must be > 0")]


@dataclass
class NLPConfig:
    """IPOPT limits and the SOS multiplier degree."""

    max_iter: int = 300
    max_cpu_time: float = 120.0
    degree: int = 1
    #: cost per metre of the elastic facet stage's slack (see :func:`optimize_posture`); at 1
    #: the Solo-12 elastic stage left the stones by 9 cm and its snapped stance had no
    #: equilibrium, at 3 three feet switch facets, at 10 or more none does
    facet_relaxation: float = 3.0

    def checks(self) -> list[Check]:
        return [("max_iter", self.max_iter > 0, "must be > 0"),
                ("facet_relaxation", self.facet_relaxation > 0, "must be > 0"),
                ("degree", self.degree in (1, 2), "must be 1 or 2")]


@dataclass
class PostureConfig:
    """Section-5.4 pipeline configuration (``conf/posture/config.yaml``)."""

    out_dir: str = "results/posture"
    humanoid: CaseConfig = field(default_factory=CaseConfig)
    quadruped: CaseConfig = field(default_factory=CaseConfig)
    push: PushConfig = field(default_factory=PushConfig)
    nlp: NLPConfig = field(default_factory=NLPConfig)


ConfigStore.instance().store(name="posture_schema", node=PostureConfig)

#: Cases of the pipeline, in order (metric prefixes).
CASES = ("humanoid", "quadruped")


# ----------------------------------------------------------------------------- cases
def build_problem(case: str, cfg: PostureConfig) -> PostureProblem:
    """The posture problem of a case (robot and terrain from the config groups)."""
    c: CaseConfig = getattr(cfg, case)
    try:
        return build_posture_problem(c.robot.spec(), c.terrain.spec(), num_edges=c.num_edges,
                                     name=f"{c.robot.name}_{c.terrain.name}")
    except (ValueError, FileNotFoundError) as exc:
        raise ConfigError(f"{case}.robot", str(exc)) from None


def _terrain(problem: PostureProblem, terrain: TerrainSpec) -> list[tuple[str, np.ndarray, float]]:
    """Convex terrain bodies besides the ground plane: (name, vertices, friction). Stones are
    the contacts' polyhedra themselves, the hand support is its slab (:meth:`PatchSpec.slab`:
    the admissible region plus a rim, the legs of a table are left out)."""
    out, seen = [], set()
    for c in problem.contacts:
        if isinstance(c.surface, ConvexPolyhedron) and id(c.surface) not in seen:
            seen.add(id(c.surface))
            out.append((f"stone_{len(out)}", np.asarray(c.surface.vertices), c.mu))
    if terrain.hand is not None:
        lo, hi = terrain.hand.slab()
        corners = np.array([[a, b, d] for a in (0, 1) for b in (0, 1) for d in (0, 1)])
        out.append(("hand_support", lo + corners * (hi - lo), terrain.hand.mu))
    return out


def slabs(problem: PostureProblem, terrain: TerrainSpec) -> list[Slab]:
    """The hand support as a pybullet slab touched only by the hands."""
    if terrain.hand is None:
        return []
    lo, hi = terrain.hand.slab()
    hands = tuple(c.frame for c in problem.contacts if c.role == "hand")
    return [Slab(tuple(lo), tuple(hi), terrain.hand.mu, hands)]  # type: ignore[arg-type]


def push_forces(problem: PostureProblem, q: np.ndarray, cfg: PushConfig,
                terrain: TerrainSpec, urdf: str) -> tuple[pd.DataFrame, dict]:
    """Push test of a posture (pybullet): failure force per direction, and a summary (hold
    stability, collisions the NLP does not model)."""
    with PybulletSession(time_step=cfg.time_step) as sim:
        scene = posture_scene(sim, problem, urdf, q, ground_mu=terrain.ground_mu,
                              slabs=slabs(problem, terrain))
        res = push_test(scene.robot, q, [c.frame for c in problem.contacts],
                        n_directions=cfg.n_directions, refine=cfg.refine,
                        ramp_rate=cfg.ramp_rate)
    df = pd.DataFrame({"direction_deg": np.rad2deg(res.angles), "force_n": res.forces,
                       "force_over_mg": res.normalized_forces,
                       "mode": [r.mode for r in res.results],
                       "contact": [r.contact for r in res.results]})
    info = {"stable": res.stability.stable, "hold_mode": res.stability.mode,
            "hidden_collisions": ";".join(scene.hidden_collisions),
            "penetrations": ";".join(f"{k}:{v * 1e3:.1f}mm"
                                     for k, v in scene.penetrations.items())}
    return df, info


# ----------------------------------------------------------------------------- tables
def skeleton_rows(model: pin.Model, q: np.ndarray, posture: str,
                  frames: tuple[str, ...] = ()) -> list[dict]:
    """Joint positions with their parents (a stick figure), plus the given frames (the
    contact frames: feet, soles, the gripper) as leaves on their parent joints."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    rows = [{"posture": posture, "index": j, "joint": model.names[j],
             "parent": int(model.parents[j]) if j > 1 else -1,
             "x": p[0], "y": p[1], "z": p[2]}
            for j in range(1, model.njoints) for p in [data.oMi[j].translation]]
    for k, name in enumerate(dict.fromkeys(frames)):
        fid = model.getFrameId(name)
        p = data.oMf[fid].translation
        rows.append({"posture": posture, "index": model.njoints + k, "joint": name,
                     "parent": int(model.frames[fid].parentJoint), "x": p[0], "y": p[1],
                     "z": p[2]})
    return rows


def case_tables(case: str, problem: PostureProblem, res: PostureResult,
                terrain: TerrainSpec) -> dict[str, pd.DataFrame]:
    """The tables of one case (initial and optimized posture)."""
    skel, contacts, support, com = [], [], [], []
    q0 = problem.q0
    for posture, q, cs, eps, margin in (
        ("initial", q0, problem.contacts_at(q0), res.initial_eps, res.initial_margin),
        ("optimized", res.q, res.contacts, res.eps, res.margin),
    ):
        skel += skeleton_rows(problem.model, q, posture, tuple(c.frame for c in problem.contacts))
        contacts += [{"posture": posture, "contact": i, "px": c.position[0],
                      "py": c.position[1], "pz": c.position[2], "nx": c.normal[0],
                      "ny": c.normal[1], "nz": c.normal[2], "mu": c.mu,
                      "max_force": c.max_force} for i, c in enumerate(cs)]
        poly = support_region(cs, problem.mass)
        support += [{"posture": posture, "vertex": i, "x": v[0], "y": v[1]}
                    for i, v in enumerate(poly)]
        r = problem.com(q)
        com.append({"posture": posture, "x": r[0], "y": r[1], "z": r[2], "margin_m": margin,
                    "certified_eps_m": eps})
    terrain = [{"body": name, "vertex": i, "x": v[0], "y": v[1], "z": v[2]}
               for name, V, _ in _terrain(problem, terrain) for i, v in enumerate(V)]
    return {f"{case}_skeleton": pd.DataFrame(skel), f"{case}_contacts": pd.DataFrame(contacts),
            f"{case}_support": pd.DataFrame(support), f"{case}_com": pd.DataFrame(com),
            f"{case}_terrain": pd.DataFrame(terrain, columns=["body", "vertex", "x", "y", "z"])}


def _facets_switched(problem: PostureProblem, res: PostureResult) -> int:
    """Facet-search contacts whose facet differs between the initial and optimized posture."""
    n = 0
    P0, P1 = problem.contact_points(problem.q0), problem.contact_points(res.q)
    for spec, a, b in zip(problem.contacts, P0, P1, strict=True):
        if spec.is_facet_search:
            n += int(spec.surface.facet_index(a[0]) != spec.surface.facet_index(b[0]))
    return n


# ----------------------------------------------------------------------------- run
def run(cfg: PostureConfig, writer: ResultWriter) -> dict:
    """Both cases; returns the flat metrics."""
    metrics: dict = {}
    cases = [c for c in CASES if getattr(cfg, c).enabled]
    push_rows, case_rows, sim_rows = [], [], []
    for case in tqdm(cases, desc="posture", disable=None):
        ccfg: CaseConfig = getattr(cfg, case)
        terrain = ccfg.terrain.spec()
        with stage(f"{case}/setup"):
            problem = build_problem(case, cfg)
        with stage(f"{case}/nlp"):
            res = optimize_posture(problem, max_iter=cfg.nlp.max_iter,
                                   max_cpu_time=cfg.nlp.max_cpu_time, degree=cfg.nlp.degree,
                                   facet_relaxation=cfg.nlp.facet_relaxation)
            if not res.success:
                raise RuntimeError(f"IPOPT status {res.status!r}")
            if res.eps > res.margin + 1e-6:
                raise RuntimeError(f"certified eps {res.eps:.6f} m exceeds the exact margin "
                                   f"{res.margin:.6f} m")
        for name, table in case_tables(case, problem, res, terrain).items():
            writer.table(name, table)
        m = {"margin_initial_m": res.initial_margin, "margin_optimized_m": res.margin,
             "certified_eps_m": res.eps, "certificate_excess_m": res.eps - res.margin,
             "margin_ratio": res.margin / res.initial_margin,
             "solve_time_s": res.solve_time_s, "total_time_s": res.total_time_s,
             "ipopt_iterations": res.iterations}
        if any(c.is_facet_search for c in problem.contacts):
            m["facets_switched"] = _facets_switched(problem, res)
        if cfg.push.enabled:
            urdf = ccfg.robot.sim_urdf()
            with stage(f"{case}/push"):
                for posture, q in (("initial", problem.q0), ("optimized", res.q)):
                    df, info = push_forces(problem, q, cfg.push, terrain, urdf)
                    sim_rows.append({"case": case, "posture": posture, **info})
                    df.insert(0, "posture", posture)
                    df.insert(0, "case", case)
                    push_rows.append(df)
                    m[f"push_{posture}_n"] = float(df["force_n"].min())
            if m["push_initial_n"] > 0:  # 0: the initial posture fell during the hold
                m["push_ratio"] = m["push_optimized_n"] / m["push_initial_n"]
        metrics.update({f"{case}.{k}": v for k, v in m.items()})
        case_rows.append({"case": case, "robot": ccfg.robot.name, "terrain": ccfg.terrain.name,
                          **m, "ipopt_status": res.status})
    writer.table("cases", pd.DataFrame(case_rows))
    if push_rows:
        writer.table("push", pd.concat(push_rows, ignore_index=True))
        writer.table("push_holds", pd.DataFrame(sim_rows))
    with stage("figures"):
        from experiments.plots.posture import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/posture", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "posture")


if __name__ == "__main__":
    main()
