"""Section 5.4 pipeline: static posture optimization for the humanoid and the quadruped.

``python -m experiments.posture`` (dvc stage ``posture``) optimizes the certified support
region margin (Eq. 5.46-5.50) of TALOS (feet on the ground, left hand on a table or wall with
a 200 N force bound) and of Solo-12 on four stepping stones (facet search, Eq. 5.34-5.36),
recomputes the exact margin (Eq. 5.45), checks both postures in pybullet with a push test and
writes ``results/posture/``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import hydra
import numpy as np
import pandas as pd
import pinocchio as pin
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig
from scipy.optimize import linprog
from tqdm import tqdm

from cwslib.grasp.geometry import ConvexPolyhedron
from cwslib.margin import support_region
from cwslib.posture import (
    PlanarSurface,
    PostureProblem,
    PostureResult,
    optimize_posture,
    solo12_stepping_stones_problem,
    talos_hand_problem,
)
from cwslib.robots import robot_urdf_path
from cwslib.sim import (
    PybulletSession,
    SimRobot,
    TerrainBox,
    TerrainPolyhedron,
    add_ground,
    add_terrain,
    push_test,
)
from experiments.app import run_app
from experiments.config import Check, ConfigError
from experiments.io import ResultWriter, stage

__all__ = ["PostureConfig", "run"]


# ----------------------------------------------------------------------------- config
@dataclass
class HumanoidConfig:
    """TALOS (the Atlas stand-in) with a hand on a table or wall (thesis: 8.29 -> 27.26 cm)."""

    enabled: bool = True
    robot: str = "talos"
    support: str = "table"
    mu_ground: float = 1.0
    mu_hand: float = 0.5
    max_force: float = 200.0
    num_edges: int = 4

    def checks(self) -> list[Check]:
        return [
            ("support", self.support in ("table", "wall"), f"table or wall, got {self.support}"),
            ("mu_ground", self.mu_ground >= 0, f"must be >= 0, got {self.mu_ground}"),
            ("mu_hand", self.mu_hand >= 0, f"must be >= 0, got {self.mu_hand}"),
            ("max_force", self.max_force > 0, f"must be > 0, got {self.max_force}"),
            ("num_edges", self.num_edges >= 3, f"must be >= 3, got {self.num_edges}"),
        ]


@dataclass
class QuadrupedConfig:
    """Solo-12 (the Little Dog stand-in) on four stepping stones (thesis: 4.2 -> 8.07 cm)."""

    enabled: bool = True
    robot: str = "solo12"
    mu: float = 0.8
    num_edges: int = 4
    stone_xy: list[float] = field(default_factory=lambda: [0.21, 0.16])
    com_offset: list[float] = field(default_factory=lambda: [0.03, 0.11])

    def checks(self) -> list[Check]:
        return [
            ("mu", self.mu >= 0, f"must be >= 0, got {self.mu}"),
            ("num_edges", self.num_edges >= 3, f"must be >= 3, got {self.num_edges}"),
            ("stone_xy", len(self.stone_xy) == 2 and min(self.stone_xy) > 0, "two positive"),
            ("com_offset", len(self.com_offset) == 2, "must be [x, y]"),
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

    def checks(self) -> list[Check]:
        return [("max_iter", self.max_iter > 0, "must be > 0"),
                ("degree", self.degree in (1, 2), "must be 1 or 2")]


@dataclass
class PostureConfig:
    """Section-5.4 pipeline configuration (``conf/posture/config.yaml``)."""

    out_dir: str = "results/posture"
    humanoid: HumanoidConfig = field(default_factory=HumanoidConfig)
    quadruped: QuadrupedConfig = field(default_factory=QuadrupedConfig)
    push: PushConfig = field(default_factory=PushConfig)
    nlp: NLPConfig = field(default_factory=NLPConfig)


ConfigStore.instance().store(name="posture_schema", node=PostureConfig)


# ----------------------------------------------------------------------------- cases
def build_problem(case: str, cfg: PostureConfig) -> PostureProblem:
    """The posture problem of a case."""
    if case == "humanoid":
        h = cfg.humanoid
        if h.robot != "talos":
            raise ConfigError("humanoid.robot", f"only 'talos' has a scenario, got {h.robot}")
        return talos_hand_problem(h.support, h.mu_ground, h.mu_hand, h.max_force, h.num_edges)
    q = cfg.quadruped
    if q.robot != "solo12":
        raise ConfigError("quadruped.robot", f"only 'solo12' has a scenario, got {q.robot}")
    return solo12_stepping_stones_problem(q.mu, q.num_edges, tuple(q.stone_xy),
                                          tuple(q.com_offset))


def _patch_box(surface: PlanarSurface, friction: float) -> TerrainBox | None:
    """A pybullet box behind a bounded planar patch (table top down to the ground, or a wall
    slab); ``None`` for the unbounded ground."""
    if surface.A is None:
        return None
    lo, hi = np.zeros(3), np.zeros(3)
    for k in range(3):  # bounding box of the patch: 6 LPs on the plane
        for sign, out in ((1.0, lo), (-1.0, hi)):
            res = linprog(sign * np.eye(3)[k], A_ub=surface.A, b_ub=surface.b,
                          A_eq=surface.normal[None, :], b_eq=[surface.normal @ surface.point],
                          bounds=[(None, None)] * 3, method="highs")
            out[k] = res.x[k] if res.status == 0 else np.nan
    if not np.all(np.isfinite(lo) & np.isfinite(hi)):
        return None
    n = surface.normal
    if abs(n[2]) > 0.9:  # a table top: the box goes down to the ground
        lo[2], hi[2] = 0.0, float(surface.point[2])
    else:  # a wall: a 10 cm slab behind the plane
        lo, hi = np.minimum(lo, lo - 0.1 * n), np.maximum(hi, hi - 0.1 * n)
    size = np.maximum(hi - lo, 1e-3)
    return TerrainBox(tuple(size), tuple((lo + hi) / 2), friction=friction)


def _terrain(problem: PostureProblem) -> list[tuple[str, np.ndarray, float]]:
    """Convex terrain bodies of the contacts' surfaces: (name, vertices, friction)."""
    out, seen = [], set()
    for c in problem.contacts:
        s = c.surface
        if id(s) in seen:
            continue
        seen.add(id(s))
        if isinstance(s, ConvexPolyhedron):
            out.append((f"stone_{len(out)}", np.asarray(s.vertices), c.mu))
        else:
            box = _patch_box(s, c.mu)
            if box is not None:
                half = np.asarray(box.size) / 2
                corners = np.array([[a, b, d] for a in (-1, 1) for b in (-1, 1) for d in (-1, 1)])
                out.append((f"{c.frame}_support", np.asarray(box.position) + corners * half,
                            c.mu))
    return out


def push_forces(problem: PostureProblem, q: np.ndarray, cfg: PushConfig,
                ground_mu: float) -> pd.DataFrame:
    """Push test of a posture: failure force per direction (pybullet)."""
    with PybulletSession(time_step=cfg.time_step) as sim:
        add_ground(sim, friction=ground_mu)
        shapes = [TerrainPolyhedron(tuple(map(tuple, v)), friction=mu)
                  for _, v, mu in _terrain(problem)]
        if shapes:
            add_terrain(sim, shapes)
        urdf = robot_urdf_path(_urdf_of(problem))
        robot = SimRobot.from_urdf(sim, urdf, model=problem.model, q=q)
        res = push_test(robot, q, [c.frame for c in problem.contacts],
                        n_directions=cfg.n_directions, refine=cfg.refine,
                        ramp_rate=cfg.ramp_rate)
    return pd.DataFrame({"direction_deg": np.rad2deg(res.angles), "force_n": res.forces,
                         "mode": [r.mode for r in res.results],
                         "contact": [r.contact for r in res.results]})


_URDF = {"talos": "talos", "solo12": "solo12"}


def _urdf_of(problem: PostureProblem) -> str:
    key = next((v for k, v in _URDF.items() if problem.name.startswith(k)), None)
    if key is None:
        raise ConfigError("robot", f"no URDF known for problem {problem.name!r}")
    return key


# ----------------------------------------------------------------------------- tables
def skeleton_rows(model: pin.Model, q: np.ndarray, posture: str) -> list[dict]:
    """Joint positions with their parents (a stick figure)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    return [{"posture": posture, "joint": j, "parent": int(model.parents[j]) if j > 1 else -1,
             "x": p[0], "y": p[1], "z": p[2]}
            for j in range(1, model.njoints) for p in [data.oMi[j].translation]]


def case_tables(case: str, problem: PostureProblem, res: PostureResult) -> dict[str, pd.DataFrame]:
    """The tables of one case (initial and optimized posture)."""
    skel, contacts, support, com = [], [], [], []
    q0 = problem.q0
    for posture, q, cs, eps, margin in (
        ("initial", q0, problem.contacts_at(q0), res.initial_eps, res.initial_margin),
        ("optimized", res.q, res.contacts, res.eps, res.margin),
    ):
        skel += skeleton_rows(problem.model, q, posture)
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
               for name, V, _ in _terrain(problem) for i, v in enumerate(V)]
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
    cases = [c for c in ("humanoid", "quadruped") if getattr(cfg, c).enabled]
    push_rows, case_rows = [], []
    for case in tqdm(cases, desc="posture", disable=None):
        with stage(f"{case}/setup"):
            problem = build_problem(case, cfg)
        with stage(f"{case}/nlp"):
            res = optimize_posture(problem, max_iter=cfg.nlp.max_iter,
                                   max_cpu_time=cfg.nlp.max_cpu_time, degree=cfg.nlp.degree)
            if not res.success:
                raise RuntimeError(f"IPOPT status {res.status!r}")
            if res.eps > res.margin + 1e-6:
                raise RuntimeError(f"certified eps {res.eps:.6f} m exceeds the exact margin "
                                   f"{res.margin:.6f} m")
        for name, table in case_tables(case, problem, res).items():
            writer.table(name, table)
        m = {"margin_initial_m": res.initial_margin, "margin_optimized_m": res.margin,
             "certified_eps_m": res.eps, "margin_ratio": res.margin / res.initial_margin,
             "solve_time_s": res.solve_time_s, "total_time_s": res.total_time_s,
             "ipopt_iterations": res.iterations}
        if case == "quadruped":
            m["facets_switched"] = _facets_switched(problem, res)
        if cfg.push.enabled:
            ground_mu = problem.contacts[0].mu
            with stage(f"{case}/push"):
                for posture, q in (("initial", problem.q0), ("optimized", res.q)):
                    df = push_forces(problem, q, cfg.push, ground_mu)
                    df.insert(0, "posture", posture)
                    df.insert(0, "case", case)
                    push_rows.append(df)
                    m[f"push_{posture}_n"] = float(df["force_n"].min())
            m["push_ratio"] = m["push_optimized_n"] / max(m["push_initial_n"], 1e-9)
        metrics.update({f"{case}.{k}": v for k, v in m.items()})
        case_rows.append({"case": case, **m, "ipopt_status": res.status})
    writer.table("cases", pd.DataFrame(case_rows))
    if push_rows:
        writer.table("push", pd.concat(push_rows, ignore_index=True))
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
