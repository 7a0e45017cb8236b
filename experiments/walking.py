"""Chapter 4 pipeline: the CWS walking planner against the ZMP planner.

``python -m experiments.walking`` (dvc stage ``walking``) plans six cases, {flat, terrain} x
{cws_polytope, cws_ellipsoid, zmp}, scores every plan with the one evaluator
(:func:`cwslib.planning.evaluate_plan`), and writes ``results/walking/``: per-knot tables
(``<ground>_<planner>.csv``, ``<ground>_contacts.csv``), the footsteps and terrain, the worst
knot's contact forces, ``cases.csv``, ``metrics.json`` and the chapter-4 figures.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import hydra
import numpy as np
import pandas as pd
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig

from cwslib.contact_sets import contacts_table_rows
from cwslib.planning import (
    ContactSchedule,
    CWSPlannerWeights,
    Footstep,
    Plan,
    PlanEvaluation,
    build_schedule,
    cinderblock_course,
    cinderblock_footsteps,
    evaluate_plan,
    flat_footsteps,
    plan_cws,
    plan_zmp,
)
from cwslib.planning.evaluate import walking_speed
from cwslib.planning.footsteps import Block, surface_rotation
from cwslib.robots.humanoid import HumanoidParameters, humanoid_parameters
from experiments.app import launch, run_app
from experiments.config import Check, nonnegative, positive, positive_definite
from experiments.io import ResultWriter, progress, stage

__all__ = ["WalkingConfig", "run", "PLANNERS", "GROUNDS", "cam_metrics", "cam_sweep"]

PLANNERS = ("zmp", "cws_polytope", "cws_ellipsoid")  # zmp first: its worst knot is reused
GROUNDS = ("flat", "terrain")


# ----------------------------------------------------------------------------- config
@dataclass
class RobotConfig:
    """Robot model (any URDF; paths relative to example-robot-data's robots folder)."""

    urdf: str = "talos_data/robots/talos_reduced.urdf"
    srdf: str | None = "talos_data/srdf/talos.srdf"
    reference_posture: str = "half_sitting"
    left_sole_frame: str = "left_sole_link"
    right_sole_frame: str = "right_sole_link"
    foot_geometry_urdf: str = "talos_data/robots/talos_reduced_box.urdf"
    foot_link: str = "leg_left_6_link"


@dataclass
class ScheduleConfig:
    """Contact schedule: knot spacing and phase durations (s)."""

    dt: float = 0.05
    initial_double: float = 1.5
    single: float = 0.8
    double: float = 0.4
    final_double: float = 1.5

    def checks(self) -> list[Check]:
        return positive(self, "dt") + nonnegative(self, "initial_double", "single", "double",
                                                  "final_double")


@dataclass
class FootstepConfig:
    """One explicit footstep: sole centre, surface normal, yaw, friction."""

    side: str = "left"
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    normal: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    yaw: float = 0.0
    mu: float = 1.0

    def checks(self) -> list[Check]:
        return [
            ("side", lambda: self.side in ("left", "right"),
             f"must be left or right, got {self.side}"),
            ("position", lambda: len(self.position) == 3, "must be [x, y, z]"),
            ("normal", lambda: len(self.normal) == 3 and any(self.normal),
             "must be a non-zero [x,y,z]"),
            ("mu", lambda: self.mu >= 0, f"friction coefficient must be >= 0, got {self.mu}"),
        ]


@dataclass
class FlatConfig:
    """Straight walk on flat ground (thesis Sec. 4.3.1: 397 knots)."""

    num_steps: int = 14
    step_length: float = 0.25
    mu: float = 1.0
    footsteps: list[FootstepConfig] = field(default_factory=list)  # explicit list overrides
    schedule: ScheduleConfig = field(default_factory=ScheduleConfig)

    def checks(self) -> list[Check]:
        return [
            ("num_steps", lambda: self.num_steps >= 1, f"must be >= 1, got {self.num_steps}"),
            ("mu", lambda: self.mu >= 0, f"friction coefficient must be >= 0, got {self.mu}"),
        ]


@dataclass
class TerrainConfig:
    """The DRC tilted-cinderblock course (thesis Sec. 4.3.2: 272 knots)."""

    mu_blocks: float = 0.4
    mu_ground: float = 1.0
    columns_y: list[float] = field(default_factory=lambda: [0.0, -0.4])
    rows_x: list[float] = field(default_factory=lambda: [0.4 + 0.4 * k for k in range(7)])
    heights: list[list[float]] = field(default_factory=lambda: [
        [0.2, 0.2, 0.2, 0.2, 0.35, 0.35, 0.2], [0.2, 0.2, 0.2, 0.35, 0.5, 0.35, 0.2]])
    pitch_deg: float = -15.0
    yaw_start: list[float] = field(default_factory=lambda: [0.0, -1.5707963267948966])
    offsets: list[list[float]] | None = None  # per block step (x, y) within +-0.03 x +-0.11
    footsteps: list[FootstepConfig] = field(default_factory=list)
    schedule: ScheduleConfig = field(default_factory=lambda: ScheduleConfig(
        dt=0.1, initial_double=1.5, single=1.2, double=0.3, final_double=1.6))

    def checks(self) -> list[Check]:
        return nonnegative(self, "mu_blocks", "mu_ground") + [
            ("heights", lambda: len(self.heights) == len(self.columns_y)
             and all(len(h) == len(self.rows_x) for h in self.heights),
             "needs one list of row heights per column"),
            ("offsets", lambda: self.offsets is None or all(
                len(o) == 2 and abs(o[0]) <= 0.03 + 1e-12 and abs(o[1]) <= 0.11 + 1e-12
                for o in self.offsets),
             "each offset is [dx, dy] with |dx| <= 0.03, |dy| <= 0.11"),
        ]


@dataclass
class PlannerConfig:
    """Planner settings shared by both grounds."""

    num_edges: int = 4
    polytope_half_size: list[float] = field(default_factory=lambda: [0.3, 0.3, 0.1])
    ellipsoid_semi_axes: list[float] = field(default_factory=lambda: [0.35, 0.35, 0.12])
    cam_weight: float = 30.0
    margin_weight: float = 10.0
    acceleration_weight: float = 10.0
    min_margin: float = 5.0
    eq49_grounds: list[str] = field(default_factory=lambda: ["terrain"])
    height_smoothing_s: float = 1.0
    zmp_weight: float = 1.0
    zmp_acceleration_weight: float = 1e-3
    zmp_height_weight: float = 100.0
    Q_w: list[list[float]] | None = None
    solver: str = "CLARABEL"

    def checks(self) -> list[Check]:
        return [
            ("num_edges", lambda: self.num_edges >= 3, f"must be >= 3, got {self.num_edges}"),
            ("polytope_half_size", lambda: len(self.polytope_half_size) == 3
             and min(self.polytope_half_size) > 0, "must be three positive half sizes"),
            ("ellipsoid_semi_axes", lambda: len(self.ellipsoid_semi_axes) == 3
             and min(self.ellipsoid_semi_axes) > 0, "must be three positive semi-axes"),
            *nonnegative(self, "min_margin", "height_smoothing_s"),
            ("eq49_grounds", lambda: set(self.eq49_grounds) <= set(GROUNDS),
             f"must be a subset of {list(GROUNDS)}, got {self.eq49_grounds}"),
            ("Q_w", lambda: self.Q_w is None or (np.shape(self.Q_w) == (6, 6)
                                                 and positive_definite(self.Q_w)),
             "must be a symmetric positive definite 6x6 matrix (or null)"),
            *positive(self, "cam_weight", "margin_weight", "acceleration_weight", "zmp_weight",
                      "zmp_acceleration_weight"),
        ]


@dataclass
class CamSweepConfig:
    """The CAM explanation (issue 22): the flat-ground CWS plan (polytope CoM region) re-planned
    for every CoM box half size (x and y; z kept) and CAM weight ``c_s``, written to
    ``tables/cam_sweep.csv`` and ``figures/cam_sweep.png``; [] for either list skips it."""

    half_sizes_xy: list[float] = field(default_factory=lambda: [0.05, 0.1, 0.2, 0.3])
    cam_weights: list[float] = field(default_factory=lambda: [3.0, 30.0, 300.0])

    def checks(self) -> list[Check]:
        return [("half_sizes_xy", lambda: all(h > 0 for h in self.half_sizes_xy),
                 f"must be positive, got {self.half_sizes_xy}"),
                ("cam_weights", lambda: all(w > 0 for w in self.cam_weights),
                 f"must be positive, got {self.cam_weights}")]


@dataclass
class WalkingConfig:
    """Chapter-4 pipeline configuration (``conf/walking/config.yaml``)."""

    out_dir: str = "results/walking"
    grounds: list[str] = field(default_factory=lambda: ["flat", "terrain"])
    robot: RobotConfig = field(default_factory=RobotConfig)
    flat: FlatConfig = field(default_factory=FlatConfig)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    cam_sweep: CamSweepConfig = field(default_factory=CamSweepConfig)

    def checks(self) -> list[Check]:
        return [("grounds", lambda: len(self.grounds) > 0 and set(self.grounds) <= set(GROUNDS),
                 f"must be a non-empty subset of {list(GROUNDS)}, got {self.grounds}")]


ConfigStore.instance().store(name="walking_schema", node=WalkingConfig)


# ----------------------------------------------------------------------------- inputs
def _explicit(steps: list[FootstepConfig], robot: HumanoidParameters,
              num_edges: int) -> list[Footstep]:
    out = []
    for s in steps:
        R = surface_rotation(s.normal, (np.cos(s.yaw), np.sin(s.yaw), 0.0))
        out.append(Footstep(s.side, np.asarray(s.position, float), R, robot.sole_half_length,
                            robot.sole_half_width, s.mu, num_edges))
    return out


def footsteps_for(ground: str, cfg: WalkingConfig, robot: HumanoidParameters
                  ) -> tuple[list[Footstep], list[Block]]:
    """The ground's footsteps (explicit list or generated) and its blocks."""
    ne = cfg.planner.num_edges
    if ground == "flat":
        f = cfg.flat
        if f.footsteps:
            return _explicit(f.footsteps, robot, ne), []
        return flat_footsteps(f.num_steps, f.step_length, robot.step_width,
                              robot.sole_half_length, robot.sole_half_width, f.mu, ne), []
    t = cfg.terrain
    blocks = cinderblock_course(t.columns_y, t.rows_x, t.heights, t.pitch_deg, t.yaw_start)
    flat_blocks = [b for col in blocks for b in col]
    if t.footsteps:
        return _explicit(t.footsteps, robot, ne), flat_blocks
    steps = cinderblock_footsteps(blocks, robot.sole_half_length, robot.sole_half_width,
                                  t.mu_blocks, t.mu_ground, ne, t.offsets)
    return steps, flat_blocks


def plan_case(ground: str, planner: str, schedule: ContactSchedule, cfg: WalkingConfig,
              robot: HumanoidParameters, min_margin: float | None = None) -> Plan:
    """One planner on one ground (``min_margin`` overrides the configured margin floor)."""
    p = cfg.planner
    Q = None if p.Q_w is None else np.asarray(p.Q_w, dtype=float)
    if planner == "zmp":
        return plan_zmp(schedule, robot.mass, robot.com_height, p.zmp_weight,
                        p.zmp_acceleration_weight, p.zmp_height_weight, solver=p.solver,
                        height_smoothing=p.height_smoothing_s)
    region = planner.removeprefix("cws_")
    size = p.polytope_half_size if region == "polytope" else p.ellipsoid_semi_axes
    weights = CWSPlannerWeights(p.cam_weight, p.margin_weight, p.acceleration_weight)
    return plan_cws(schedule, robot.mass, robot.com_height, region, size, weights, Q,
                    solver=p.solver,
                    min_margin=p.min_margin if min_margin is None else min_margin,
                    height_smoothing=p.height_smoothing_s)


def eq49_metrics(ground: str, schedule: ContactSchedule, cfg: WalkingConfig,
                 robot: HumanoidParameters, Q: np.ndarray | None) -> dict[str, float]:
    """The CWS planners with Eq. (4.9) as written (margin slack >= 0, no floor).

    The thesis claims the margin "is always positive" (Fig. 4-11); with the summed objective
    of Eq. (4.36) some knots can sit on the CWS boundary, which ``planner.min_margin`` avoids.
    This re-plans with a zero floor and reports the evaluator's margin, so the claim is tested
    on the thesis's own formulation.
    """
    out: dict[str, float] = {}
    for planner in ("cws_polytope", "cws_ellipsoid"):
        with stage(f"{ground}/{planner}/eq49"):
            plan = plan_case(ground, planner, schedule, cfg, robot, min_margin=0.0)
            ev = evaluate_plan(plan, schedule, robot.com_height, Q)
        prefix = f"{ground}_eq49.{planner}."
        out[prefix + "min_margin"] = float(np.min(ev.margin))
        out[prefix + "knots_below_1e-6_n"] = int(np.sum(ev.margin < 1e-6))
    return out


# ----------------------------------------------------------------------------- tables
def knot_table(plan: Plan, ev: PlanEvaluation) -> pd.DataFrame:
    """The per-knot public table of a plan (exact column names of the contract)."""
    cols = {"knot": np.arange(len(plan.t)), "t": plan.t}
    for name, arr in (("com", plan.r), ("comd", plan.rd), ("comdd", plan.rdd),
                      ("kO", plan.kO), ("kOd", plan.kOd), ("pw", plan.pw)):
        for i, ax in enumerate("xyz"):
            cols[f"{name}_{ax}"] = arr[:, i]
    cols["margin"] = ev.margin
    cols["friction_violation"] = ev.friction_violation
    cols["normalized_cam"] = ev.normalized_cam
    return pd.DataFrame(cols)


def contacts_table(schedule: ContactSchedule) -> pd.DataFrame:
    """Every active contact at every knot: ``knot,t`` and the common per-contact columns
    (:func:`cwslib.contact_sets.contacts_table_rows`)."""
    return pd.DataFrame([row for k in range(schedule.num_knots)
                         for row in contacts_table_rows(schedule.contacts(k), knot=k,
                                                        t=schedule.t[k])])


def footsteps_table(steps: list[Footstep]) -> pd.DataFrame:
    """The footsteps: side, sole centre, normal, half sizes, friction."""
    return pd.DataFrame([{
        "step": i, "side": f.side, "px": f.position[0], "py": f.position[1],
        "pz": f.position[2], "nx": f.normal[0], "ny": f.normal[1], "nz": f.normal[2],
        "half_length": f.half_length, "half_width": f.half_width, "mu": f.mu,
    } for i, f in enumerate(steps)])


def blocks_table(blocks: list[Block]) -> pd.DataFrame:
    """The cinderblocks: top centre, rpy, size."""
    return pd.DataFrame([{"x": b.top_center[0], "y": b.top_center[1], "z": b.top_center[2],
                          "roll": b.rpy[0], "pitch": b.rpy[1], "yaw": b.rpy[2],
                          "sx": b.size[0], "sy": b.size[1], "sz": b.size[2]} for b in blocks])


def worst_forces_table(schedule: ContactSchedule, ev: PlanEvaluation, knot: int) -> pd.DataFrame:
    """Contact forces the evaluator found at ``knot``: ``knot,t``, the common per-contact
    columns (the cones) and ``fx,fy,fz``."""
    f = np.asarray(ev.forces[knot], dtype=float)
    return pd.DataFrame(contacts_table_rows(schedule.contacts(knot), knot=knot,
                                            t=schedule.t[knot],
                                            extra={"fx": f[:, 0], "fy": f[:, 1], "fz": f[:, 2]}))


# ----------------------------------------------------------------------------- run
def _planner_case(ground: str, planner: str, schedule: ContactSchedule, cfg: WalkingConfig,
                  robot: HumanoidParameters, Q: np.ndarray | None, writer: ResultWriter,
                  zmp_worst: int | None) -> tuple[Plan, PlanEvaluation, dict, dict]:
    """Plan one ``ground``/``planner`` case, re-score it (the per-knot and worst-force tables)
    and return the plan, its evaluation, its ``cases.csv`` row and its metrics."""
    with stage(f"{ground}/{planner}"):
        plan = plan_case(ground, planner, schedule, cfg, robot)
    with stage(f"{ground}/{planner}/evaluate"):
        ev = evaluate_plan(plan, schedule, robot.com_height, Q)
    writer.table(f"{ground}_{planner}", knot_table(plan, ev))
    worst = int(np.argmin(ev.margin))
    writer.table(f"{ground}_{planner}_worst_forces", worst_forces_table(schedule, ev, worst))
    if zmp_worst is not None:  # the thesis compares the plans at the same time sample (Fig. 4-12)
        writer.table(f"{ground}_{planner}_forces_at_zmp_worst",
                     worst_forces_table(schedule, ev, zmp_worst))
    summary = ev.summary()
    cam = cam_metrics(plan, ev, schedule)
    st = plan.stats
    row = {"ground": ground, "planner": planner, "knots": schedule.num_knots,
           "decision_variables": st["n_vars"], "constraints": st["n_constraints"],
           "build_time_s": st["build_time_s"], "solve_time_s": st["solve_time_s"],
           "solver_status": st["status"], **summary,
           "worst_knot": worst, "com_y_std_m": float(np.std(plan.r[:, 1])),
           "max_cam_bound_gap": float(np.min(plan.slack["cam_bound"] - ev.cam_l1))
           if "cam_bound" in plan.slack else np.nan, "walk_speed_mps": cam["walk_speed_mps"]}
    prefix = f"{ground}.{planner}."
    metrics = {prefix + k: v for k, v in summary.items()}
    double = np.array([ph == "double" for ph in schedule.phase])
    metrics[prefix + "margin_double_over_single"] = float(
        np.median(ev.margin[double]) / np.median(ev.margin[~double])) if (
        double.any() and (~double).any()) else 1.0
    metrics.update({
        prefix + "solve_time_s": st["solve_time_s"],
        prefix + "build_time_s": st["build_time_s"],
        prefix + "n_knots": schedule.num_knots,
        prefix + "n_vars": st["n_vars"],
        prefix + "com_y_std_m": row["com_y_std_m"],
        **{prefix + k: v for k, v in cam.items()},
    })
    return plan, ev, row, metrics


def cam_metrics(plan: Plan, ev: PlanEvaluation, schedule: ContactSchedule) -> dict[str, float]:
    """The numbers behind the normalized CAM (Fig. 4-8, Eq. 4.13): the walking speed V used
    (``walk_speed_mps``), the largest ``|k_G|`` per axis (``kG_max_abs_<axis>``, kg m^2/s) and,
    for the CWS plans, the tightness of the CAM bound of Eq. (4.19) / (4.35): the median over
    the knots of ``s`` over the median of the actual ``|k_G|_1`` (``cam_bound_over_actual``)."""
    kG = np.abs(plan.centroidal_angular_momentum())
    out = {"walk_speed_mps": walking_speed(plan, schedule),
           **{f"kG_max_abs_{a}": float(kG[:, i].max()) for i, a in enumerate("xyz")}}
    if "cam_bound" in plan.slack:
        out["cam_bound_median"] = float(np.median(plan.slack["cam_bound"]))
        out["cam_l1_median"] = float(np.median(ev.cam_l1))
        out["cam_bound_over_actual"] = out["cam_bound_median"] / max(out["cam_l1_median"], 1e-12)
    return out


def cam_sweep(cfg: WalkingConfig, schedule: ContactSchedule, robot: HumanoidParameters,
              Q: np.ndarray | None) -> pd.DataFrame:
    """The flat CWS plan (polytope region) for every CoM box half size x CAM weight of
    ``cfg.cam_sweep`` (:class:`CamSweepConfig`): one row per setting with the normalized CAM,
    the margin, ``k_G`` per axis, V and the bound's tightness (:func:`cam_metrics`)."""
    rows = []
    base = cfg.planner
    grid = [(h, w) for h in cfg.cam_sweep.half_sizes_xy for w in cfg.cam_sweep.cam_weights]
    for h, w in progress(grid, "walking/cam_sweep"):
        size = [h, h, base.polytope_half_size[2]]
        sub = replace(cfg, planner=replace(base, polytope_half_size=size, cam_weight=w))
        plan = plan_case("flat", "cws_polytope", schedule, sub, robot)
        ev = evaluate_plan(plan, schedule, robot.com_height, Q)
        rows.append({"half_size_xy_m": h, "cam_weight": w,
                     "max_normalized_cam": float(np.max(ev.normalized_cam)),
                     "min_margin": float(np.min(ev.margin)),
                     "median_margin": float(np.median(ev.margin)),
                     **cam_metrics(plan, ev, schedule)})
    return pd.DataFrame(rows)


def _against_zmp(ground: str, plans: dict[str, Plan], margins: dict[str, np.ndarray],
                 rows: list[dict], metrics: dict) -> None:
    """The CWS plans of ``ground`` against its ZMP plan (RMS CoM distance, lateral sway,
    margin correlation of Fig. 4-6), into ``rows`` and ``metrics``."""
    for planner, plan in plans.items():
        rms = float(np.sqrt(np.mean(np.sum((plan.r - plans["zmp"].r) ** 2, axis=1))))
        next(x for x in rows if x["ground"] == ground and x["planner"] == planner)[
            "rms_com_distance_to_zmp_m"] = rms
        if planner != "zmp":
            metrics[f"{ground}.{planner}.rms_com_to_zmp_m"] = rms
    for planner in ("cws_polytope", "cws_ellipsoid"):
        metrics[f"{ground}.{planner}.com_y_std_over_zmp"] = (
            metrics[f"{ground}.{planner}.com_y_std_m"] / metrics[f"{ground}.zmp.com_y_std_m"])
        metrics[f"{ground}.{planner}.margin_corr_zmp"] = float(
            np.corrcoef(margins[planner], margins["zmp"])[0, 1])


def run(cfg: WalkingConfig, writer: ResultWriter) -> dict:
    """All chapter-4 cases; returns the flat metrics."""
    with stage("robot"):
        r = cfg.robot
        robot = humanoid_parameters(r.urdf, r.left_sole_frame, r.right_sole_frame,
                                    r.foot_geometry_urdf, r.foot_link, r.srdf,
                                    r.reference_posture)
    metrics: dict = {"robot_mass_kg": robot.mass, "robot_com_height_m": robot.com_height}
    rows = []
    Q = None if cfg.planner.Q_w is None else np.asarray(cfg.planner.Q_w, dtype=float)
    for ground in cfg.grounds:
        with stage(f"{ground}/footsteps"):
            steps, blocks = footsteps_for(ground, cfg, robot)
            s = getattr(cfg, ground).schedule
            schedule = build_schedule(steps, s.dt, s.initial_double, s.single, s.double,
                                      s.final_double)
        writer.table(f"{ground}_contacts", contacts_table(schedule))
        writer.table(f"{ground}_footsteps", footsteps_table(steps))
        if blocks:
            writer.table(f"{ground}_blocks", blocks_table(blocks))
        plans: dict[str, Plan] = {}
        margins: dict[str, np.ndarray] = {}
        zmp_worst: int | None = None
        for planner in progress(PLANNERS, f"walking/{ground}"):
            plan, ev, row, case_metrics = _planner_case(
                ground, planner, schedule, cfg, robot, Q, writer,
                None if planner == "zmp" else zmp_worst)
            if planner == "zmp":
                zmp_worst = row["worst_knot"]
            plans[planner], margins[planner] = plan, ev.margin
            rows.append(row)
            metrics.update(case_metrics)
        _against_zmp(ground, plans, margins, rows, metrics)
        if ground in cfg.planner.eq49_grounds:
            metrics.update(eq49_metrics(ground, schedule, cfg, robot, Q))
        if ground == "flat" and cfg.cam_sweep.half_sizes_xy and cfg.cam_sweep.cam_weights:
            with stage("flat/cam_sweep"):
                writer.table("cam_sweep", cam_sweep(cfg, schedule, robot, Q))
        if ground == "flat":
            metrics["flat.cws_vs_zmp_rms_com_m"] = max(
                metrics["flat.cws_polytope.rms_com_to_zmp_m"],
                metrics["flat.cws_ellipsoid.rms_com_to_zmp_m"])
    writer.table("cases", pd.DataFrame(rows))
    with stage("figures"):
        from experiments.plots.walking import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/walking", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "walking")


if __name__ == "__main__":
    launch(main)
