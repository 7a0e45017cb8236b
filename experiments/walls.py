"""Section 5.5 pipeline: whole-body trajectory between two walls maximizing the CWS margin.

``python -m experiments.walls`` (dvc stage ``walls``) plans TALOS (the Atlas stand-in) walking
between two walls with the thesis code's contact sequence (:func:`cwslib.walls.plan_walls`, the
one orchestration, also timed by ``benchmarks/walls.py``): phase 1 an unoptimized motion
(margin >= 0), phase 2 the SOS multipliers of every knot (Eq. 5.19), phase 3 the motion
maximizing the certified margin (Eq. 5.51-5.57). The settings are the library's dataclasses
(:class:`~cwslib.walls.WallsRobot`, :class:`~cwslib.walls.WallsGeometry`,
:class:`~cwslib.walls.SolverOptions`, :class:`~cwslib.walls.Weights`), declared once. Every
run re-checks both motions independently (exact margin, pinocchio dynamics, contacts, a force
LP at the worst disturbance, an SDP re-certification, a pybullet replay) and writes
``results/walls/`` (tables: :mod:`experiments.walls_tables`).
``profile=quick`` is the same code path with fewer knots and fixed multipliers.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import hydra
import numpy as np
import pandas as pd
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig

from cwslib.robots import robot_urdf_path
from cwslib.walls import (
    ContactSpec,
    SolverOptions,
    Trajectory,
    WallsGeometry,
    WallsPlan,
    WallsRobot,
    WallsScene,
    Weights,
    WholeBody,
    hand_reach,
    plan_walls,
    walls_surfaces,
)
from cwslib.walls import checks as wchecks
from cwslib.walls.certificate import CertificateLayout
from cwslib.walls.clearance import ClearanceSettings, collision_model
from cwslib.walls.collision import CollisionSettings, SceneCollisions, scene_collisions
from cwslib.walls.dynamic_replay import DynamicReplaySettings
from cwslib.walls.multipliers import certificate_sdp
from cwslib.walls.phases import knot_wrench_data
from cwslib.walls.replay import replay_penetration
from cwslib.walls.torques import knot_torques
from experiments import walls_tables as wtables
from experiments.app import launch, run_app
from experiments.config import Check, schema_of
from experiments.io import ResultWriter, StageError, stage
from experiments.walls_tables import knot_forces

__all__ = ["WallsConfig", "build_scene", "disturbance_metric", "plan", "plan_metrics",
           "run", "PHASES"]

#: Phases of the results (file suffixes and metric prefixes).
PHASES = ("initial", "optimized")


# ----------------------------------------------------------------------------- config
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
class ChecksConfig:
    """Independent checks."""

    #: pybullet replay: samples per interval (its depth is the shortest way out of a wall)
    replay_samples: int = 4
    #: the clearance replay (depth past the faces that look at the robot)
    clearance: ClearanceSettings = field(default_factory=ClearanceSettings)
    #: also re-certify with the library's full-basis SOS SDP (slow: seconds per knot)
    library_sdp: bool = False


@dataclass
class WallsConfig:
    """Section-5.5 pipeline configuration (``conf/walls/config.yaml``): the robot
    (:class:`~cwslib.walls.WallsRobot`, group ``conf/walls/robot``), the walls
    (:class:`~cwslib.walls.WallsGeometry`), the NLP (:class:`~cwslib.walls.SolverOptions`) and
    its cost weights (:class:`~cwslib.walls.Weights`, Eq. 5.57) are the library's settings."""

    out_dir: str = "results/walls"
    robot: WallsRobot = MISSING
    scene: WallsGeometry = field(default_factory=WallsGeometry)
    sequence: SequenceConfig = field(default_factory=SequenceConfig)
    nlp: SolverOptions = field(default_factory=SolverOptions)
    weights: Weights = field(default_factory=Weights)
    verify: ChecksConfig = field(default_factory=ChecksConfig)
    #: every link off the walls and the floor (beyond the thesis; cwslib.walls.collision)
    collision: CollisionSettings = field(default_factory=CollisionSettings)
    #: pybullet torque-controlled replay of the optimized motion (experiments.walls_dynamic)
    dynamic_replay: DynamicReplaySettings = field(default_factory=DynamicReplaySettings)
    #: diagonal of the disturbance metric Q_w (thesis: identity)
    Q_w: list[float] = field(default_factory=lambda: [1.0] * 6)

    def checks(self) -> list[Check]:
        names = set(self.robot.contacts)
        return [
            ("robot.urdf", lambda: robot_urdf_path(self.robot.urdf),
             "must name a robot or a URDF file"),
            ("sequence.stances", set(self.sequence.stances) <= names,
             f"contacts of the robot ({', '.join(sorted(names))}), got "
             f"{', '.join(sorted(self.sequence.stances))}"),
            _stances_within(self.sequence),
            _ground_at_every_knot(self.robot, self.sequence),
            ("Q_w", len(self.Q_w) == 6 and min(self.Q_w) > 0, "six positive entries"),
        ]


def _stances_within(seq: SequenceConfig) -> Check:
    """Every stance ends at a knot of ``sequence.num_knots``."""
    beyond = [f"{name} {list(s)}" for name, v in seq.stances.items() for s in v
              if len(s) == 2 and s[1] >= seq.num_knots]
    return ("sequence.num_knots", not beyond,
            f"{seq.num_knots} knots (0 to {seq.num_knots - 1}) but sequence.stances ends "
            f"beyond the last knot: {'; '.join(beyond)}")


def _ground_at_every_knot(robot: WallsRobot, seq: SequenceConfig) -> Check:
    """At every knot an unbounded (ground) contact is in a stance (the certificate needs one)."""
    def unbounded(k: int) -> bool:
        return any(robot.contacts[n].max_force is None and any(a <= k <= b for a, b in v)
                   for n, v in seq.stances.items() if n in robot.contacts)

    missing = [k for k in range(seq.num_knots) if not unbounded(k)]
    return ("sequence.stances", not missing,
            f"no unbounded (ground) contact in a stance at knots {missing}")


ConfigStore.instance().store(name="walls_schema", node=schema_of(WallsConfig))


# ----------------------------------------------------------------------------- inputs
def build_scene(cfg: WallsConfig, robot: WholeBody) -> WallsScene:
    """Walls, floor and the contact sequence from the config (``scene.inner_y`` null: the
    hands' lateral reach in ``robot.reach_joints`` less ``scene.reach_margin``)."""
    geom = cfg.scene
    if geom.inner_y is None:
        geom = geom.placed(hand_reach(robot, cfg.robot))
    contacts = []
    for name, c in cfg.robot.contacts.items():
        stances = cfg.sequence.stances.get(name, [])
        if not stances:
            continue
        regions = cfg.sequence.regions.get(name)
        regs = tuple(None if (math.isinf(a) and math.isinf(b)) else (a, b)
                     for a, b in regions) if regions else ()
        contacts.append(ContactSpec.of(name, c, tuple(tuple(st) for st in stances), regs))
    return WallsScene(cfg.sequence.num_knots, walls_surfaces(geom), tuple(contacts), geom)


# ----------------------------------------------------------------------------- evaluation
def clearance_metrics(table: pd.DataFrame) -> dict[str, Any]:
    """``min_clearance_m``, ``max_penetration_m`` (past the faces that look at the robot,
    0 when nothing enters) and where, of a :func:`~experiments.walls_tables.clearance_table`."""
    low, where = wtables.worst_clearance(table)
    return {"min_clearance_m": low, "max_penetration_m": max(0.0, -low),
            "max_penetration_at": where}


def evaluate(cfg: WallsConfig, robot: WholeBody, scene: WallsScene, traj: Trajectory,
             Q_w: np.ndarray, clearance: pd.DataFrame) -> tuple[dict, np.ndarray]:
    """Independent checks of one phase: metrics (``<phase>.`` prefix added by the caller)
    and the exact margin per knot; ``clearance`` is the phase's clearance table."""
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
        "final_margin_n": float(margin[-1]),  # Sec. 5.5: the last knot's wrench vs the CWS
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
        **clearance_metrics(clearance),
        "pybullet_depth_m": pen,
        "pybullet_depth_at": where,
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
def collisions(cfg: WallsConfig, robot: WholeBody, scene: WallsScene) -> SceneCollisions | None:
    """The robot's link spheres (:func:`cwslib.robots.link_spheres.fit_link_spheres` on its
    collision model) in the scene; ``None`` when ``collision.enabled`` is false."""
    if not cfg.collision.enabled:
        return None
    from cwslib.robots.link_spheres import fit_link_spheres

    geom = collision_model(robot.model, cfg.robot.urdf)
    spheres = fit_link_spheres(robot.model, geom, n_spheres=cfg.collision.n_spheres)
    return scene_collisions(robot, scene, geom, spheres, cfg.collision)


def plan(cfg: WallsConfig, robot: WholeBody, scene: WallsScene,
         progress: Callable[[str], None] | None = None) -> WallsPlan:
    """The one orchestration (:func:`cwslib.walls.plan_walls`) with the config's settings."""
    return plan_walls(robot, scene, cfg.robot, cfg.nlp, cfg.weights, disturbance_metric(cfg),
                      cfg.sequence.advance, progress=progress,
                      collisions=collisions(cfg, robot, scene))


def disturbance_metric(cfg: WallsConfig) -> np.ndarray:
    """``Q_w`` (diagonal)."""
    return np.diag(np.asarray(cfg.Q_w, dtype=float))


def _planned(cfg: WallsConfig, robot: WholeBody, scene: WallsScene) -> WallsPlan:
    """:func:`plan` with each failure tagged by its step (``reach``, ``phase1`` ...)."""
    step = ["reach"]
    try:
        return plan(cfg, robot, scene, progress=lambda s: step.__setitem__(0, s))
    except Exception as exc:  # noqa: BLE001 - re-raised with the step attached
        raise StageError(step[0], exc) from exc


def plan_metrics(cfg: WallsConfig, robot: WholeBody, scene: WallsScene,
                 result: WallsPlan) -> dict[str, Any]:
    """Sizes, settings and per-phase times of the plan."""
    initial, optimized = result.initial, result.optimized
    m: dict[str, Any] = {
        "robot_mass_kg": robot.mass,
        "n_vars": int(optimized.stats["n_vars"]),
        "n_constraints": int(optimized.stats["n_constraints"]),
        "n_vars_initial": int(initial.stats["n_vars"]),
        "wall_inner_y_m": scene.geometry.inner_y,
        "num_knots": scene.num_knots,
        "fixed_multipliers": cfg.nlp.fixed_multipliers,
        "linear_solver": cfg.nlp.linear_solver,
        "phase1_solve_s": initial.stats["solve_time_s"] + initial.stats["build_time_s"],
        "phase2_sdp_s": result.sdp_time_s,
        "phase3_solve_s": optimized.stats["solve_time_s"] + optimized.stats["build_time_s"],
        "certificate_residual": float(optimized.stats["certificate_residual"]),
        "collision_pairs": int(optimized.stats.get("collision_pairs", 0)),
    }
    m["solve_time_s"] = m["phase1_solve_s"] + m["phase2_sdp_s"] + m["phase3_solve_s"]
    return m


def _phase_results(cfg: WallsConfig, robot: WholeBody, scene: WallsScene, result: WallsPlan,
                   writer: ResultWriter) -> dict[str, Any]:
    """Checks and tables of both phases and the SDP re-certification of the optimized one."""
    Q_w, metrics = disturbance_metric(cfg), {}
    geom = collision_model(robot.model, cfg.robot.urdf)
    for phase, traj in zip(PHASES, (result.initial, result.optimized), strict=True):
        with stage(f"checks/{phase}"):
            clear = wtables.clearance_table(robot, scene, traj, geom, cfg.verify.clearance)
            writer.table(f"clearance_{phase}", clear)
            m, margin = evaluate(cfg, robot, scene, traj, Q_w, clear)
            metrics.update({f"{phase}.{k}": v for k, v in m.items()})
        with stage(f"tables/{phase}"):
            writer.table(f"knots_{phase}", wtables.knots_table(traj, margin))
            writer.table(f"contacts_{phase}", wtables.contacts_table(robot, scene, traj))
            writer.table(f"joints_{phase}", wtables.joints_table(traj))
            frames = tuple(c.frame for c in scene.contacts)
            writer.table(f"skeleton_{phase}", wtables.skeleton_table(robot, traj, frames))
            forces = wtables.forces_table(robot, scene, traj)
            writer.table(f"forces_{phase}", forces)
        with stage(f"torques/{phase}"):
            torques = pd.DataFrame([asdict(k) for k in knot_torques(
                robot, scene, traj, knot_forces(forces, traj.num_knots))])
            writer.table(f"torques_{phase}", torques)
            metrics.update(torque_metrics(phase, torques))
    optimized = result.optimized
    with stage("checks/recertify"):
        eps_sdp = _recertify(robot, scene, optimized, Q_w, cfg.verify.library_sdp)
        metrics["optimized.min_eps_sdp_n"] = float(np.nanmin(eps_sdp))
        metrics["optimized.eps_sdp_ge_eps_nlp"] = bool(
            np.all(eps_sdp >= optimized.eps - 1e-4 * robot.mass * 9.81))
        writer.table("recertify", pd.DataFrame({
            "knot": np.arange(scene.num_knots), "eps_nlp": optimized.eps, "eps_sdp": eps_sdp}))
    return metrics


def torque_metrics(phase: str, torques: pd.DataFrame) -> dict[str, Any]:
    """``<phase>.torque_plan_ratio_max``, ``.torque_best_ratio_max`` (the worst knot's smallest
    achievable fraction of the effort limits, :func:`cwslib.walls.torques.knot_torques`) and
    ``.torque_infeasible_knots`` (knots whose best ratio exceeds 1)."""
    worst = torques.loc[torques["best_ratio"].idxmax()]
    return {
        f"{phase}.torque_plan_ratio_max": float(torques["plan_ratio"].max()),
        f"{phase}.torque_best_ratio_max": float(worst.best_ratio),
        f"{phase}.torque_best_ratio_at": f"{worst.best_joint}@knot {int(worst.knot)}",
        f"{phase}.torque_infeasible_knots": int((torques["best_ratio"] > 1.0).sum()),
    }


def run(cfg: WallsConfig, writer: ResultWriter) -> dict:
    """Setup, :func:`plan` (reach check and the three phases), the checks, tables and figures;
    returns the flat metrics."""
    with stage("setup"):
        robot = WholeBody.from_spec(cfg.robot)
        scene = build_scene(cfg, robot)
    result = _planned(cfg, robot, scene)
    metrics = plan_metrics(cfg, robot, scene, result)
    metrics.update(_phase_results(cfg, robot, scene, result, writer))
    i, o = "initial.", "optimized."
    metrics["stance_width_ratio"] = metrics[o + "stance_width_m"] / metrics[i + "stance_width_m"]
    metrics["final_com_acc_ratio"] = (metrics[o + "final_com_acc_mps2"]
                                      / max(metrics[i + "final_com_acc_mps2"], 1e-9))
    metrics["min_margin_gain_n"] = metrics[o + "min_margin_n"] - metrics[i + "min_margin_n"]
    writer.table("scene", wtables.scene_table(scene))
    if cfg.dynamic_replay.enabled:
        with stage("dynamic_replay"):
            from experiments.walls_dynamic import dynamic_stage

            dyn, table = dynamic_stage(cfg, robot, scene, writer.tables_dir, writer.figures_dir)
            metrics.update(dyn)
            writer.table("dynamic_replay", table)
            (writer.stage_dir / "metrics.json").write_text(json.dumps(dyn))  # for its figure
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
