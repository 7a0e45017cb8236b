"""Section 5.5 pipeline: whole-body trajectory between two walls maximizing the CWS margin.

``python -m experiments.walls`` (dvc stage ``walls``) plans TALOS (the Atlas stand-in) walking
between two walls with the thesis code's contact sequence (:mod:`cwslib.walls`): phase 1 an
unoptimized motion (margin >= 0), phase 2 the SOS multipliers of every knot (Eq. 5.19),
phase 3 the motion maximizing the certified margin (Eq. 5.51-5.57). Every run re-checks both
motions independently (exact margin, pinocchio dynamics, contacts, a force LP at the worst
disturbance, an SDP re-certification, a pybullet replay) and writes ``results/walls/``.
``profile=quick`` is the same code path with fewer knots and fixed multipliers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import hydra
import numpy as np
import pandas as pd
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig

from cwslib.walls import (
    ContactSpec,
    Limits,
    SolverOptions,
    Trajectory,
    WallsGeometry,
    WallsScene,
    Weights,
    WholeBody,
    walls_surfaces,
)
from cwslib.walls import checks as wchecks
from cwslib.walls import tables as wtables
from cwslib.walls.certificate import CertificateLayout
from cwslib.walls.multipliers import certificate_sdp
from cwslib.walls.phases import (
    initial_trajectory,
    knot_multipliers,
    knot_wrench_data,
    optimized_trajectory,
    reach_check,
)
from cwslib.walls.replay import replay_penetration
from cwslib.walls.robot import nominal_configuration
from experiments.app import launch, run_app
from experiments.config import Check
from experiments.io import ResultWriter, stage

__all__ = ["WallsConfig", "build_robot", "build_scene", "run", "PHASES"]

#: Phases of the results (file suffixes and metric prefixes).
PHASES = ("initial", "optimized")
SURFACES = ("ground", "left_wall", "right_wall")


# ----------------------------------------------------------------------------- config
@dataclass
class ContactConfig:
    """A robot contact (``conf/walls/robot/<name>.yaml``), see :class:`ContactSpec`."""

    frame: str = MISSING
    surface: str = "ground"
    points: list[list[float]] = field(default_factory=lambda: [[0.0, 0.0, 0.0]])
    mu: float = 1.0
    num_edges: int = 4
    max_force: float | None = None
    flat: bool = False
    approach: list[float] | None = None
    approach_cos: float = 0.0
    #: distance from the surface in the air (m); null: nlp.swing_clearance
    swing_clearance: float | None = None

    def checks(self) -> list[Check]:
        return [
            ("swing_clearance", self.swing_clearance is None or self.swing_clearance >= 0,
             ">= 0 or null"),
            ("surface", self.surface in SURFACES, f"one of {SURFACES}, got {self.surface}"),
            ("points", len(self.points) >= 1 and all(len(p) == 3 for p in self.points),
             "a list of [x, y, z]"),
            ("mu", self.mu >= 0, f"must be >= 0, got {self.mu}"),
            ("num_edges", self.num_edges >= 3, f"must be >= 3, got {self.num_edges}"),
            ("max_force", self.max_force is None or self.max_force > 0, "> 0 or null"),
            ("approach", self.approach is None or len(self.approach) == 3, "[x, y, z] or null"),
            ("approach_cos", -1 <= self.approach_cos <= 1, "in [-1, 1]"),
        ]


@dataclass
class RobotConfig:
    """A robot (``conf/walls/robot/<name>.yaml``)."""

    name: str = MISSING
    urdf: str = MISSING
    srdf: str | None = None
    reference: str | None = None
    #: nominal posture: joint regex -> value, over the SRDF reference
    joints: dict[str, float] = field(default_factory=dict)
    #: the posture whose hand reach sets the walls' distance (``scene.inner_y: null``)
    reach_joints: dict[str, float] = field(default_factory=dict)
    locked: list[str] = field(default_factory=list)
    knees: str | None = None
    knee_min: float = 0.0
    knee_min_first: float = 0.0
    contacts: dict[str, ContactConfig] = field(default_factory=dict)
    hands: list[str] = field(default_factory=list)
    wall_clearance: dict[str, float] = field(default_factory=dict)
    foot_separation: list[Any] | None = None
    upright: dict[str, float] = field(default_factory=dict)
    #: pybullet collision boxes replacing link meshes: link -> [sx, sy, sz, x, y, z]
    sim_boxes: dict[str, list[float]] = field(default_factory=dict)
    mass_range: list[float] | None = None

    def checks(self) -> list[Check]:
        return [
            ("contacts", any(c.surface == "ground" for c in self.contacts.values()),
             "at least one ground contact"),
            ("hands", all(h in self.contacts for h in self.hands), "names of contacts"),
            ("reference", (self.srdf is None) == (self.reference is None),
             "give srdf and reference together"),
            ("foot_separation", self.foot_separation is None
             or (len(self.foot_separation) == 3 and float(self.foot_separation[2]) >= 0),
             "[left frame, right frame, distance >= 0] or null"),
            ("sim_boxes", all(len(v) == 6 and min(v[:3]) > 0 for v in self.sim_boxes.values()),
             "link -> [sx, sy, sz, x, y, z] with positive sizes"),
            ("mass_range", self.mass_range is None or len(self.mass_range) == 2, "[min, max]"),
        ]


@dataclass
class SceneConfig:
    """Walls and floor (thesis code: inner faces at +-0.85 m for Atlas, 2 m long and high)."""

    #: inner faces at y = +-inner_y; null: the hands' lateral reach in ``robot.reach_joints``
    #: less ``reach_margin``
    inner_y: float | None = None
    reach_margin: float = 0.05
    thickness: float = 0.1
    x: list[float] = field(default_factory=lambda: [-0.5, 1.5])
    height: float = 2.0
    hand_z: list[float] = field(default_factory=lambda: [0.7, 1.5])
    gap_x: list[float] | None = None
    gap_y: list[float] | None = None

    def checks(self) -> list[Check]:
        return [
            ("inner_y", self.inner_y is None or self.inner_y > 0, "> 0 or null"),
            ("x", len(self.x) == 2 and self.x[0] < self.x[1], "[min, max]"),
            ("hand_z", len(self.hand_z) == 2 and self.hand_z[0] < self.hand_z[1], "[min, max]"),
            ("gap_x", self.gap_x is None or (len(self.gap_x) == 2 and self.gap_x[0]
                                             < self.gap_x[1]), "[min, max] or null"),
            ("gap_y", self.gap_y is None or len(self.gap_y) == 2, "[min, max] or null"),
        ]


@dataclass
class SequenceConfig:
    """Knots and contact sequence (thesis code: 12 knots; right foot off 3 on 4, left hand
    off 5 on 6, left foot off 7 on 8, right foot off 9 on 10, hands off 11, 1-based)."""

    num_knots: int = 12
    #: contact -> inclusive [first, last] knots (0-based) of each stance
    stances: dict[str, list[list[int]]] = field(default_factory=dict)
    #: contact -> per stance [x_min, x_max] of its points (.inf for none)
    regions: dict[str, list[list[float]]] = field(default_factory=dict)
    #: initial guess: the base moves forward this much over the motion (m)
    advance: float = 0.3

    def checks(self) -> list[Check]:
        return [
            ("num_knots", self.num_knots >= 2, "at least 2"),
            ("stances", all(len(s) == 2 and s[0] <= s[1] for v in self.stances.values()
                            for s in v), "lists of [first, last] knots"),
            ("regions", all(k in self.stances and len(v) == len(self.stances[k])
                            for k, v in self.regions.items()), "one [x_min, x_max] per stance"),
        ]


@dataclass
class NLPConfig:
    """Time grid, bounds and solver settings (thesis code: dt in [0.2, 0.3] s, T in
    [2.5, 4] s, SOS multipliers backed off to 0.9)."""

    dt: list[float] = field(default_factory=lambda: [0.2, 0.3])
    duration: list[float] = field(default_factory=lambda: [2.5, 4.0])
    joint_velocity: float = 5.0
    base_velocity: float = 2.0
    swing_clearance: float = 0.02
    fixed_multipliers: bool = False
    backoff: float = 0.9
    min_eps: float = 0.0
    #: keep each knot's certified margin at least its phase-2 (backed-off) value
    keep_phase2_eps: bool = True
    min_diag: float = 1e-3
    max_iter: int = 1000
    tol: float = 1e-6
    max_cpu_time: float = 1200.0
    linear_solver: str = "mumps"
    print_level: int = 0

    def checks(self) -> list[Check]:
        return [
            ("dt", len(self.dt) == 2 and 0 < self.dt[0] <= self.dt[1], "0 < min <= max"),
            ("duration", len(self.duration) == 2 and self.duration[0] <= self.duration[1],
             "[min, max]"),
            ("backoff", 0 < self.backoff <= 1, "in (0, 1]"),
            ("min_diag", self.min_diag >= 0, ">= 0"),
            ("max_iter", self.max_iter > 0, "> 0"),
        ]


@dataclass
class WeightsConfig:
    """Cost weights (Eq. 5.57), see :class:`cwslib.walls.Weights`."""

    com_acc: float = 1e-2
    joint_velocity: float = 1e-3
    posture: float = 1e-2
    cam: float = 1e-3
    margin: float = 1.0
    forces: float = 1e-4


@dataclass
class ChecksConfig:
    """Independent checks."""

    replay_samples: int = 4
    #: also re-certify with the library's full-basis SOS SDP (slow: seconds per knot)
    library_sdp: bool = False


@dataclass
class WallsConfig:
    """Section-5.5 pipeline configuration (``conf/walls/config.yaml``)."""

    out_dir: str = "results/walls"
    robot: RobotConfig = MISSING
    scene: SceneConfig = field(default_factory=SceneConfig)
    sequence: SequenceConfig = field(default_factory=SequenceConfig)
    nlp: NLPConfig = field(default_factory=NLPConfig)
    weights: WeightsConfig = field(default_factory=WeightsConfig)
    verify: ChecksConfig = field(default_factory=ChecksConfig)
    #: diagonal of the disturbance metric Q_w (thesis: identity)
    Q_w: list[float] = field(default_factory=lambda: [1.0] * 6)

    def checks(self) -> list[Check]:
        names = set(self.robot.contacts)
        return [
            ("sequence.stances", set(self.sequence.stances) <= names,
             f"contacts of the robot ({sorted(names)})"),
            ("Q_w", len(self.Q_w) == 6 and min(self.Q_w) > 0, "six positive entries"),
        ]


ConfigStore.instance().store(name="walls_schema", node=WallsConfig)


# ----------------------------------------------------------------------------- inputs
def _frames(cfg: WallsConfig) -> list[str]:
    r = cfg.robot
    frames = [c.frame for c in r.contacts.values()] + list(r.wall_clearance) + list(r.upright)
    if r.foot_separation is not None:
        frames += [str(r.foot_separation[0]), str(r.foot_separation[1])]
    return frames


def build_robot(cfg: WallsConfig) -> WholeBody:
    """The robot with its nominal posture and the frames the constraints use."""
    r = cfg.robot
    return WholeBody.from_urdf(r.urdf, _frames(cfg), r.srdf, r.reference, dict(r.joints),
                               tuple(r.locked))


def wall_distance(cfg: WallsConfig, robot: WholeBody) -> float:
    """``scene.inner_y``, or the mean lateral reach of the hands' contact points in the reach
    posture (nominal base, ``robot.reach_joints``) less ``scene.reach_margin`` (cm)."""
    if cfg.scene.inner_y is not None:
        return float(cfg.scene.inner_y)
    r = cfg.robot
    q = nominal_configuration(robot.model, r.srdf, r.reference, {**r.joints, **r.reach_joints})
    ys = [abs(robot.points(q, r.contacts[h].frame, r.contacts[h].points)[:, 1]).mean()
          for h in r.hands]
    return round(float(np.mean(ys)) - cfg.scene.reach_margin, 2)


def build_scene(cfg: WallsConfig, robot: WholeBody) -> WallsScene:
    """Walls, floor and the contact sequence from the config."""
    s = cfg.scene
    geom = WallsGeometry(wall_distance(cfg, robot), s.thickness, tuple(s.x), s.height,
                         None if s.gap_x is None else tuple(s.gap_x),
                         None if s.gap_y is None else tuple(s.gap_y))
    surfaces = walls_surfaces(geom, tuple(s.hand_z))
    contacts = []
    for name, c in cfg.robot.contacts.items():
        stances = cfg.sequence.stances.get(name, [])
        if not stances:
            continue
        regions = cfg.sequence.regions.get(name)
        regs = tuple(None if (math.isinf(a) and math.isinf(b)) else (a, b)
                     for a, b in regions) if regions else ()
        contacts.append(ContactSpec(
            name, c.frame, c.surface, np.array(c.points, dtype=float), c.mu, c.num_edges,
            c.max_force, tuple(tuple(st) for st in stances), regs, c.flat,
            None if c.approach is None else np.array(c.approach, dtype=float), c.approach_cos,
            c.swing_clearance))
    return WallsScene(cfg.sequence.num_knots, surfaces, tuple(contacts), geom)


def build_limits(cfg: WallsConfig) -> Limits:
    """Bounds of the NLP."""
    r, n = cfg.robot, cfg.nlp
    sep = None if r.foot_separation is None else (
        str(r.foot_separation[0]), str(r.foot_separation[1]), float(r.foot_separation[2]))
    return Limits(tuple(n.dt), tuple(n.duration), r.knees, r.knee_min, r.knee_min_first,
                  n.joint_velocity, n.base_velocity, n.swing_clearance, dict(r.wall_clearance),
                  sep, dict(r.upright))


def solver_options(cfg: WallsConfig) -> SolverOptions:
    """IPOPT and certificate settings."""
    n = cfg.nlp
    return SolverOptions(max_iter=n.max_iter, tol=n.tol, max_cpu_time=n.max_cpu_time,
                         linear_solver=n.linear_solver, fixed_multipliers=n.fixed_multipliers,
                         min_diag=n.min_diag, backoff=n.backoff, min_eps=n.min_eps,
                         keep_phase2_eps=n.keep_phase2_eps,
                         print_level=n.print_level)


# ----------------------------------------------------------------------------- evaluation
def evaluate(cfg: WallsConfig, robot: WholeBody, scene: WallsScene, traj: Trajectory,
             Q_w: np.ndarray) -> tuple[dict, np.ndarray]:
    """Independent checks of one phase: metrics (``<phase>.`` prefix added by the caller)
    and the exact margin per knot."""
    mg = traj.mass * 9.81
    margin = wchecks.exact_margins(robot, scene, traj, Q_w)
    dyn = wchecks.dynamics_residuals(robot, traj)
    contact_err = wchecks.contact_errors(robot, scene, traj)
    lp_in, lp_out = wchecks.force_lp_check(robot, scene, traj, traj.eps, margin, Q_w)
    boxes = {k: (v[:3], v[3:]) for k, v in cfg.robot.sim_boxes.items()}
    pen, where = replay_penetration(robot, scene, traj.q, cfg.robot.urdf,
                                    cfg.verify.replay_samples, boxes)
    feet = [c for c in scene.active(0) if c.surface == "ground"]
    P = [robot.points(traj.q[0], c.frame, c.points).mean(axis=0) for c in feet]
    width = float(np.linalg.norm((P[0] - P[-1])[:2])) if len(P) > 1 else 0.0
    m = {
        "min_margin_n": float(margin.min()),
        "min_margin_over_mg": float(margin.min() / mg),
        "knots_below_1n": int((margin < 1.0).sum()),
        "min_certified_eps_n": float(np.nanmin(traj.eps)),
        "certified_le_exact": bool(np.all(traj.eps <= margin + 1e-6 * mg)),
        "certificate_excess_n": float(np.max(traj.eps - margin)),
        "stance_width_m": width,
        "final_com_acc_mps2": float(np.linalg.norm(traj.comdd[-1])),
        "max_dynamics_residual": float(dyn.max_euler),
        "pinocchio_com_error_m": dyn.com,
        "pinocchio_momentum_error": dyn.momentum,
        "max_contact_error_m": float(max(contact_err.values())),
        "lp_feasible_at_099_eps": lp_in,
        "lp_infeasible_at_101_margin": lp_out,
        "max_penetration_m": pen,
        "max_penetration_at": where,
        "ipopt_iterations": int(traj.stats.get("iterations", 0)),
        "ipopt_status": str(traj.stats.get("status", "")),
        "duration_s": float(traj.t[-1]),
    }
    return m, margin


def _recertify(robot: WholeBody, scene: WallsScene, traj: Trajectory, Q_w: np.ndarray,
               library: bool) -> np.ndarray:
    """SDP re-certification of the final motion (this package's reduced SDP, or the
    library's full-basis one)."""
    if library:
        return wchecks.recertify(robot, scene, traj, Q_w)
    out = []
    for i in range(traj.num_knots):
        data = knot_wrench_data(robot, scene, traj, i, 1.0, Q_w)
        out.append(certificate_sdp(CertificateLayout(bool(data.hand_rays)), data).eps)
    return np.array(out) * traj.mass * 9.81


# ----------------------------------------------------------------------------- run
def run(cfg: WallsConfig, writer: ResultWriter) -> dict:
    """The three phases, the checks, tables and figures; returns the flat metrics."""
    Q_w = np.diag(np.asarray(cfg.Q_w, dtype=float))
    with stage("setup"):
        robot = build_robot(cfg)
        scene = build_scene(cfg, robot)
        if cfg.robot.mass_range is not None:
            lo, hi = cfg.robot.mass_range
            if not lo <= robot.mass <= hi:
                raise ValueError(f"robot mass {robot.mass:.2f} kg outside {cfg.robot.mass_range}")
        limits, opts = build_limits(cfg), solver_options(cfg)
        weights = Weights(**vars(cfg.weights))
    with stage("reach"):
        reach_check(robot, scene, limits, weights, opts)
    with stage("phase1"):
        from cwslib.walls.pipeline import initial_guess

        guess = initial_guess(robot, scene.num_knots, cfg.sequence.advance)
        initial = initial_trajectory(robot, scene, limits, weights, opts, guess)
    with stage("phase2"):
        certs, best, t_sdp = knot_multipliers(robot, scene, initial, opts, Q_w)
        initial.eps = best
    with stage("phase3"):
        optimized = optimized_trajectory(robot, scene, limits, weights, opts, initial, certs,
                                         Q_w)
    metrics: dict[str, Any] = {
        "robot_mass_kg": robot.mass,
        "n_vars": int(optimized.stats["n_vars"]),
        "n_constraints": int(optimized.stats["n_constraints"]),
        "n_vars_initial": int(initial.stats["n_vars"]),
        "wall_inner_y_m": scene.geometry.inner_y,
        "num_knots": scene.num_knots,
        "fixed_multipliers": cfg.nlp.fixed_multipliers,
        "linear_solver": cfg.nlp.linear_solver,
        "phase1_solve_s": initial.stats["solve_time_s"] + initial.stats["build_time_s"],
        "phase2_sdp_s": t_sdp,
        "phase3_solve_s": optimized.stats["solve_time_s"] + optimized.stats["build_time_s"],
        "certificate_residual": float(optimized.stats["certificate_residual"]),
    }
    metrics["solve_time_s"] = (metrics["phase1_solve_s"] + metrics["phase2_sdp_s"]
                               + metrics["phase3_solve_s"])
    for phase, traj in zip(PHASES, (initial, optimized), strict=True):
        with stage(f"checks/{phase}"):
            m, margin = evaluate(cfg, robot, scene, traj, Q_w)
            metrics.update({f"{phase}.{k}": v for k, v in m.items()})
        with stage(f"tables/{phase}"):
            writer.table(f"knots_{phase}", wtables.knots_table(traj, margin))
            writer.table(f"contacts_{phase}", wtables.contacts_table(robot, scene, traj))
            writer.table(f"joints_{phase}", wtables.joints_table(traj))
            frames = tuple(c.frame for c in scene.contacts)
            writer.table(f"skeleton_{phase}", wtables.skeleton_table(robot, traj, frames))
            writer.table(f"forces_{phase}", wtables.forces_table(robot, scene, traj))
    with stage("checks/recertify"):
        eps_sdp = _recertify(robot, scene, optimized, Q_w, cfg.verify.library_sdp)
        metrics["optimized.min_eps_sdp_n"] = float(np.nanmin(eps_sdp))
        metrics["optimized.eps_sdp_ge_eps_nlp"] = bool(
            np.all(eps_sdp >= optimized.eps - 1e-4 * robot.mass * 9.81))
        writer.table("recertify", pd.DataFrame({
            "knot": np.arange(scene.num_knots), "eps_nlp": optimized.eps, "eps_sdp": eps_sdp}))
    i, o = "initial.", "optimized."
    metrics["stance_width_ratio"] = metrics[o + "stance_width_m"] / metrics[i + "stance_width_m"]
    metrics["final_com_acc_ratio"] = (metrics[o + "final_com_acc_mps2"]
                                      / max(metrics[i + "final_com_acc_mps2"], 1e-9))
    metrics["min_margin_gain_n"] = metrics[o + "min_margin_n"] - metrics[i + "min_margin_n"]
    writer.table("scene", wtables.scene_table(scene))
    with stage("figures"):
        from experiments.plots.walls import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/walls", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "walls")


if __name__ == "__main__":
    launch(main)
