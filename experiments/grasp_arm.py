"""Section 5.3.5 arm + hand grasp optimization on a cylinder (Fig. 5-21 to 5-23).

The UR5 with the Allegro right hand on its flange (:mod:`cwslib.grasp_arm.model`) grasps a
cylinder (r 0.04 m, half-height 0.1 m, mu 2, 4 cone edges, ``Q_w = diag(10, 10, 10, 500, 500,
500)``: the thesis code's values) with three fingertips (thumb, index, middle). The Allegro
fingertips are spheres (r 0.012 m in the URDF): a fingertip touches the side when its centre is
at ``r + 0.012`` from the axis, and the contact normal is radial, so the cone axis needs no
orientation constraint on the finger (the thesis' Robotiq fingertips are flat faces). The robot is
placed so that the cylinder sits at ``object.offset_in_palm`` from the palm at the start
posture; every position is in the object frame (centre at the origin, axis z). The start is a
force-closure grasp near one end (the "tip" grasp, :func:`cwslib.grasp_arm.start.tip_start`);
Algorithm 1 with the kinematic BMI constraints in the contact step
(:func:`cwslib.grasp_arm.alternation.arm_grasp_alternation`) then moves it, every iteration
re-verified outside the BMI (pinocchio FK, qhull eps, SOS <= exact, joint limits) and, with
``collision.enabled``, kept collision-free: every arm and hand link's spheres outside the
cylinder at the start and at every accepted iteration (:mod:`cwslib.grasp_arm.collision`).
Both the start and the final grasp are then held in pybullet against a growing disturbance in
12 directions (:mod:`cwslib.grasp_arm.hold`). The profile ``full`` moves the arm and the hand,
``quick`` only the hand (the tests).

Writes ``results/grasp_arm/``: ``tables/contacts.csv`` (the common contact columns plus
``iteration,sos_eps,exact_eps``), ``tables/joints.csv`` (``iteration,joint,q``),
``tables/iterations.csv``, ``tables/penetration.csv`` (pybullet overlaps of the start and
final postures), ``tables/hold.csv`` (the hold test), ``tables/robot.json``, the metrics
and the figures of :mod:`experiments.plots.grasp_arm`.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field

import hydra
import numpy as np
import pandas as pd
import pinocchio as pin
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig
from tqdm import tqdm

from cwslib.contact_sets import contacts_table_rows
from cwslib.errors import SolverError
from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp_arm.alternation import (
    ArmGraspIteration,
    ArmGraspResult,
    ArmGraspSettings,
    arm_grasp_alternation,
)
from cwslib.grasp_arm.collision import BallSet, arm_hand_balls
from cwslib.grasp_arm.hold import (
    DIRECTION_NAMES,
    HoldSettings,
    hold_test,
    planned_forces,
    world_gravity,
    wrench_directions,
)
from cwslib.grasp_arm.model import ArmHand, compose_arm_hand, place_in_object_frame
from cwslib.grasp_arm.penetration import penetration_report
from cwslib.grasp_arm.start import tip_start
from cwslib.ik.chain import KinematicsError, kinematic_chain
from cwslib.ik.models import placement
from cwslib.robots.models import data_path
from experiments.app import launch, run_app
from experiments.config import Check, schema_of
from experiments.grasp_arm_seeds import (
    ARM_SUMMARIZED,
    ArmSeedsConfig,
    arm_seed_paths,
    collect_arm_seeds,
)
from experiments.grasp_seeds_metrics import seeds_metrics
from experiments.io import log, stage

__all__ = ["ArmGraspConfig", "build_setup", "run"]

PIPELINE = "grasp_arm"


# ----------------------------------------------------------------------------- config
@dataclass
class RobotConfig:
    """The arm, the hand, their mounting and the contact fingertips."""

    arm_urdf: str = "ur_description/urdf/ur5_joint_limited_robot.urdf"
    hand_urdf: str = "allegro_hand_description/urdf/allegro_right_hand.urdf"
    flange: str = "tool0"
    mount_xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.095])
    mount_rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    palm: str = "palm_link"
    tips: list[str] = field(default_factory=lambda: ["link_15.0_tip", "link_3.0_tip",
                                                     "link_7.0_tip"])
    tip_point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    tip_radius: float = 0.012
    arm_posture: list[float] = field(default_factory=lambda: [0.0, -1.2, 1.6, -0.4, 1.5708,
                                                              0.0])
    finger_links: list[list[str]] = field(default_factory=list)

    def checks(self) -> list[Check]:
        out: list[Check] = [
            ("mount_xyz", len(self.mount_xyz) == 3, "an [x, y, z]"),
            ("mount_rpy", len(self.mount_rpy) == 3, "a [roll, pitch, yaw]"),
            ("tip_point", len(self.tip_point) == 3, "an [x, y, z]"),
            ("tip_radius", self.tip_radius >= 0, f"must be >= 0, got {self.tip_radius}"),
            ("tips", len(self.tips) >= 2, "at least two fingertip frames"),
        ]
        if not all(ok for _, ok, _ in out):
            return out
        try:
            robot = compose(self)
        except FileNotFoundError as exc:
            key = "arm_urdf" if self.arm_urdf in str(exc) else "hand_urdf"
            return out + [(key, False, str(exc))]
        except KinematicsError as exc:
            return out + [(_key_of(self, exc.key), False, str(exc))]
        out.append(("arm_posture", len(self.arm_posture) == len(robot.arm_joints),
                    f"{len(robot.arm_joints)} angles, one per arm joint {robot.arm_joints}"))
        return out


def _key_of(robot: RobotConfig, key: str) -> str:
    """The config key of a :class:`KinematicsError` key (a frame or a joint name)."""
    if key.startswith("tips["):
        return "tips"
    if key in ("flange", "palm"):
        return key
    try:
        arm = pin.buildModelFromUrdf(data_path(robot.arm_urdf))
        if arm.existJointName(key):
            return "arm_urdf"
    except Exception:  # noqa: BLE001 - the hand's then
        pass
    return "hand_urdf"


@dataclass
class ObjectConfig:
    """The cylinder (thesis code: r 0.04, half-height 0.1, mu 2, 4 edges, Q_w)."""

    radius: float = 0.04
    half_height: float = 0.1
    band: float = 0.09
    offset_in_palm: list[float] = field(default_factory=lambda: [0.08, -0.045, 0.05])
    axis_in_palm: list[float] = field(default_factory=lambda: [0.0, 1.0, 0.0])
    mu: float = 2.0
    num_edges: int = 4
    Q_w_diag: list[float] = field(default_factory=lambda: [10.0, 10.0, 10.0, 500.0, 500.0,
                                                           500.0])

    def checks(self) -> list[Check]:
        return [("radius", self.radius > 0, "must be > 0"),
                ("half_height", self.half_height > 0, "must be > 0"),
                ("band", 0 < self.band <= self.half_height, "in (0, half_height]"),
                ("offset_in_palm", len(self.offset_in_palm) == 3, "an [x, y, z]"),
                ("axis_in_palm", len(self.axis_in_palm) == 3 and any(self.axis_in_palm),
                 "a nonzero [x, y, z]"),
                ("mu", self.mu > 0, "must be > 0"),
                ("num_edges", self.num_edges >= 3, "must be >= 3"),
                ("Q_w_diag", len(self.Q_w_diag) == 6 and min(self.Q_w_diag) > 0,
                 "six positive entries")]

    def geometry(self) -> Cylinder:
        """The cylinder in the object frame (centre at the origin, axis z)."""
        return Cylinder(np.zeros(3), self.radius, 2.0 * self.half_height,
                        band=(-self.band, self.band))


@dataclass
class StartConfig:
    """The tip grasp's fingertip targets (object frame) and least-squares settings."""

    angles_deg: list[float] = field(default_factory=lambda: [-20.0, 170.0, 170.0])
    heights_m: list[float] = field(default_factory=lambda: [0.06, 0.08, 0.05])
    target_weight: float = 0.3
    starts: int = 12
    #: seed of the multi-start least squares; ``None``: the pipeline's ``seed`` (the per-seed
    #: runs hold it at 0, so they share the tip start and differ in Algorithm 4 only)
    seed: int | None = None

    def checks(self) -> list[Check]:
        return [("heights_m", len(self.heights_m) == len(self.angles_deg),
                 "one height per angle"),
                ("starts", self.starts >= 1, "must be >= 1"),
                ("target_weight", self.target_weight > 0, "must be > 0")]


@dataclass
class CollisionConfig:
    """The link spheres kept out of the cylinder (:mod:`cwslib.grasp_arm.collision`)."""

    enabled: bool = True
    n_spheres: int = 4
    #: geometries left out (default, empty: the contact fingertips' spheres, ``<tip>_0``)
    exclude: list[str] = field(default_factory=list)
    #: balls on a contact tip's link closer than this to its sphere centre are left out
    tip_exclusion_m: float = 0.01

    def checks(self) -> list[Check]:
        return [("n_spheres", self.n_spheres >= 1, "must be >= 1"),
                ("tip_exclusion_m", self.tip_exclusion_m >= 0, "must be >= 0")]


@dataclass
class ArmGraspConfig:
    """Arm grasp pipeline configuration (``conf/grasp_arm/config.yaml``)."""

    out_dir: str = "results/grasp_arm"
    seed: int = 0
    move_arm: bool = True
    robot: RobotConfig = field(default_factory=RobotConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    start: StartConfig = field(default_factory=StartConfig)
    #: Algorithm 1's loop and Algorithm 4 in the contact step (thesis code: res_tol 0.001,
    #: 150 iterations, alpha 0.05, up to 50 alternations)
    alternation: ArmGraspSettings = field(default_factory=ArmGraspSettings)
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    #: the pybullet hold test of the initial and final grasps (cwslib.grasp_arm.hold)
    hold: HoldSettings = field(default_factory=HoldSettings)
    penetration_depth_m: float = 1e-3
    #: the per-seed runs (issue 20, :mod:`experiments.grasp_arm_seeds`)
    seeds: ArmSeedsConfig = field(default_factory=ArmSeedsConfig)

    def checks(self) -> list[Check]:
        return [("start.angles_deg", len(self.start.angles_deg) == len(self.robot.tips),
                 f"one target per fingertip ({len(self.robot.tips)})"),
                ("penetration_depth_m", self.penetration_depth_m >= 0, "must be >= 0")]


ConfigStore.instance().store(name="grasp_arm_schema", node=schema_of(ArmGraspConfig))


# ----------------------------------------------------------------------------- setup
def compose(robot: RobotConfig) -> ArmHand:
    """The arm + hand model of the config (not yet placed)."""
    arm = pin.buildModelFromUrdf(data_path(robot.arm_urdf))
    hand = pin.buildModelFromUrdf(data_path(robot.hand_urdf))
    pts = np.tile(np.asarray(robot.tip_point, dtype=float), (len(robot.tips), 1))
    return compose_arm_hand(arm, hand, robot.flange, placement(robot.mount_xyz, robot.mount_rpy),
                            robot.tips, pts, robot.tip_radius, robot.palm)


@dataclass(frozen=True)
class Setup:
    """The placed robot, the start-posture reference, the cylinder and the joint sets."""

    robot: ArmHand
    reference: np.ndarray
    geometry: Cylinder
    finger_joints: list[str]
    free: list[str]
    balls: BallSet | None = None


def build_setup(cfg: ArmGraspConfig) -> Setup:
    """Compose, place the robot in the object frame, list the finger and free joints."""
    robot = compose(cfg.robot)
    q0 = robot.configuration(dict(zip(robot.arm_joints, cfg.robot.arm_posture, strict=True)))
    robot = place_in_object_frame(robot, q0, cfg.object.offset_in_palm, cfg.object.axis_in_palm)
    fingers: list[str] = []
    for f, pt in zip(robot.tips, robot.tip_points, strict=True):
        for j in kinematic_chain(robot.model, f, pt).joints:
            if j.name in robot.hand_joints and j.name not in fingers:
                fingers.append(j.name)
    free = fingers + (list(robot.arm_joints) if cfg.move_arm else [])
    balls = None
    if cfg.collision.enabled:
        balls = arm_hand_balls(robot, data_path(cfg.robot.arm_urdf),
                               data_path(cfg.robot.hand_urdf), cfg.robot.flange,
                               placement(cfg.robot.mount_xyz, cfg.robot.mount_rpy),
                               cfg.collision.n_spheres,
                               cfg.collision.exclude or list(cfg.robot.tips),
                               cfg.collision.tip_exclusion_m)
    return Setup(robot, q0, cfg.object.geometry(), fingers, free, balls)


# ----------------------------------------------------------------------------- tables
def contact_rows(res: ArmGraspResult, forces: dict[int, np.ndarray] | None = None
                 ) -> pd.DataFrame:
    """``contacts.csv``: accepted iterations' contacts (object frame) with both metrics and the
    planned fingertip forces on the object (``fx, fy, fz``, N; the hold test's)."""
    rows = []
    for h in res.accepted:
        extra = {"sos_eps": h.sos_eps, "exact_eps": h.exact_eps}
        F = (forces or {}).get(h.iteration)
        if F is not None:
            extra.update({"fx": F[:, 0], "fy": F[:, 1], "fz": F[:, 2]})
        rows += contacts_table_rows(h.contacts, iteration=h.iteration, extra=extra)
    return pd.DataFrame(rows)


def joint_rows(res: ArmGraspResult, robot: ArmHand) -> pd.DataFrame:
    """``joints.csv``: ``iteration,joint,q`` of every accepted posture."""
    return pd.DataFrame([{"iteration": h.iteration, "joint": n, "q": float(h.q[robot.idx_q(n)])}
                         for h in res.accepted for n in robot.joints])


def skeleton_rows(res: ArmGraspResult, robot: ArmHand) -> pd.DataFrame:
    """``skeleton.csv``: the link segments of every accepted posture (for the figures)."""
    rows = []
    for h in res.accepted:
        for k, (part, a, b) in enumerate(robot.skeleton(h.q)):
            rows.append({"iteration": h.iteration, "segment": k, "part": part,
                         "x0": a[0], "y0": a[1], "z0": a[2], "x1": b[0], "y1": b[1], "z1": b[2]})
    return pd.DataFrame(rows)


def iteration_rows(res: ArmGraspResult) -> pd.DataFrame:
    """``iterations.csv``: every iteration (rejected ones carry the incumbent)."""
    rows = []
    for h in res.history:
        z = [c.position[2] for c in h.contacts]
        rows.append({"iteration": h.iteration, "accepted": h.accepted, "sos_eps": h.sos_eps,
                     "exact_eps": h.exact_eps, "contact_height_m": h.contact_height_m,
                     "contact_centroid_z_m": float(np.mean(z)),
                     "fk_error_m": h.check.fk_error_m,
                     "normal_error_deg": h.check.normal_error_deg,
                     "sos_excess_rel": h.check.sos_excess_rel,
                     "joint_limit_violation": h.check.joint_limit_violation,
                     "clearance_m": h.check.clearance_m,
                     "bmi_status": h.bmi_status, "num_sdp": h.num_sdp, "attempts": h.attempts,
                     "time_s": h.time_s, "note": h.note})
    return pd.DataFrame(rows)


def _penetration(cfg: ArmGraspConfig, setup: Setup, res: ArmGraspResult) -> pd.DataFrame:
    rows = []
    for tag, h in (("initial", res.accepted[0]), ("final", res.accepted[-1])):
        rep = penetration_report(setup.robot, h.q, data_path(cfg.robot.arm_urdf),
                                 data_path(cfg.robot.hand_urdf), setup.geometry,
                                 cfg.robot.finger_links, cfg.penetration_depth_m)
        for kind, d in (("object", rep.object), ("hand_arm", rep.hand_arm),
                        ("fingers", rep.fingers)):
            rows += [{"posture": tag, "kind": kind, "pair": k, "depth_m": v}
                     for k, v in d.items()]
        rows.append({"posture": tag, "kind": "frame_mismatch", "pair": "fingertips",
                     "depth_m": rep.frame_mismatch_m})
    return pd.DataFrame(rows, columns=["posture", "kind", "pair", "depth_m"])


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def planned(cfg: ArmGraspConfig, setup: Setup, res: ArmGraspResult) -> dict[int, np.ndarray]:
    """The planned fingertip forces of every accepted iteration
    (:func:`cwslib.grasp_arm.hold.planned_forces`; an iteration without any is left out)."""
    g = world_gravity(setup.robot)
    out = {}
    for h in res.accepted:
        try:
            out[h.iteration] = planned_forces(h.contacts, setup.geometry.centre, g, cfg.hold)
        except ValueError as exc:
            log.warning("iteration %d: %s", h.iteration, exc)
    return out


def hold_rows(cfg: ArmGraspConfig, setup: Setup, res: ArmGraspResult,
              forces: dict[int, np.ndarray]) -> tuple[pd.DataFrame, dict]:
    """``hold.csv`` (``grasp,direction,fx..tz`` the unit-``Q_w`` direction, ``held_n`` the held
    disturbance's ``Q_w`` norm, ``censored``) and the hold metrics of the initial and the
    optimized grasp (:func:`cwslib.grasp_arm.hold.hold_test`)."""
    D = wrench_directions(np.diag(cfg.object.Q_w_diag))
    g = world_gravity(setup.robot)
    rows, m = [], {}
    for tag, h in (("initial", res.accepted[0]), ("optimized", res.accepted[-1])):
        F = forces.get(h.iteration)
        if F is None:
            m[f"hold.{tag}.worst_n"] = 0.0
            continue
        r = hold_test(setup.robot, h.q, data_path(cfg.robot.hand_urdf), setup.geometry, F, g,
                      cfg.object.mu, D, cfg.hold)
        for name, d, held, cens in zip(DIRECTION_NAMES, D, r.held, r.censored, strict=True):
            rows.append({"grasp": tag, "direction": name,
                         **dict(zip(("fx", "fy", "fz", "tx", "ty", "tz"), d.tolist(),
                                    strict=True)),
                         "held_n": float(held), "censored": bool(cens)})
        m[f"hold.{tag}.worst_n"] = r.worst
        m[f"hold.{tag}.worst_direction"] = DIRECTION_NAMES[int(np.argmin(r.held))]
        m[f"hold.{tag}.settled"] = r.settled
        m[f"hold.{tag}.censored"] = int(r.censored.sum())
    a, b = m["hold.initial.worst_n"], m["hold.optimized.worst_n"]
    if a > 0:  # no ratio when the initial grasp holds nothing
        m["hold.worst_ratio"] = b / a
    return pd.DataFrame(rows), m


def metrics_of(res: ArmGraspResult, pen: pd.DataFrame) -> dict:
    """The contract metrics (every accepted posture's checks, the penetration summary)."""
    acc = res.accepted
    first, last = acc[0], acc[-1]

    def deepest(tag: str, kinds: tuple[str, ...]) -> float:
        sel = pen[(pen["posture"] == tag) & pen["kind"].isin(kinds)]
        return float(sel["depth_m"].max()) if len(sel) else 0.0

    return {
        "eps_initial": first.exact_eps, "eps_final": last.exact_eps,
        "sos_eps_initial": first.sos_eps, "sos_eps_final": last.sos_eps,
        "contact_height_initial_m": first.contact_height_m,
        "contact_height_final_m": last.contact_height_m,
        "contact_centroid_z_initial_m": float(np.mean([c.position[2] for c in first.contacts])),
        "contact_centroid_z_final_m": float(np.mean([c.position[2] for c in last.contacts])),
        "iterations": len(acc) - 1,
        "iterations_run": len(res.history) - 1,
        "stop_reason": res.stop_reason,
        "wall_time_s": res.wall_time_s,
        "num_sdp": int(sum(h.num_sdp for h in res.history)),
        "fk_contact_error_max_m": max(h.check.fk_error_m for h in acc),
        "normal_error_max_deg": max(h.check.normal_error_deg for h in acc),
        "sos_excess_rel_max": max(h.check.sos_excess_rel for h in acc),
        "joint_limit_violation_max": max(h.check.joint_limit_violation for h in acc),
        "penetration_object_initial_m": deepest("initial", ("object",)),
        "penetration_object_final_m": deepest("final", ("object",)),
        "penetration_self_final_m": deepest("final", ("hand_arm", "fingers")),
        "penetration_object_max_m": max(deepest("initial", ("object",)),
                                        deepest("final", ("object",))),
        "clearance_min_m": _finite(min(h.check.clearance_m for h in acc)),
        "eps_ratio": last.exact_eps / first.exact_eps,
        "pybullet_frame_mismatch_max_m": float(
            pen.loc[pen["kind"] == "frame_mismatch", "depth_m"].max()),
    }


# ----------------------------------------------------------------------------- run
def run(cfg: ArmGraspConfig, writer) -> dict:  # noqa: ANN001 - ResultWriter
    """Start, alternation, verification, penetration report, tables, figures."""
    t0 = time.perf_counter()
    if cfg.seeds.enabled and not cfg.seeds.job:
        with stage("seeds/check"):  # every per-seed run is there before anything is solved
            arm_seed_paths(cfg.seeds)
    setup = build_setup(cfg)
    with stage("start"):
        st = tip_start(setup.robot, setup.reference, setup.finger_joints, setup.geometry,
                       cfg.start.angles_deg, cfg.start.heights_m,
                       target_weight=cfg.start.target_weight, starts=cfg.start.starts,
                       seed=cfg.seed if cfg.start.seed is None else cfg.start.seed,
                       balls=setup.balls,
                       margin=cfg.alternation.collision_margin_m)
    if st.distance_error_m > 1e-4:
        raise SolverError("grasp_arm start", "not touching",
                          f"the tip start does not touch the cylinder (fingertip "
                          f"distance error {st.distance_error_m:.3g} m): move object.offset_in_"
                          "palm or the start targets")
    if st.clearance_m < 0:
        raise SolverError("grasp_arm start", "in collision",
                          f"the tip start has a link sphere {-st.clearance_m:.3g} m inside the "
                          "cylinder: move object.offset_in_palm or the start targets")
    with stage("alternation"):
        tty = sys.stderr.isatty()
        bar = tqdm(total=cfg.alternation.max_iterations + 1, desc="grasp_arm", disable=not tty)

        def progress(h: ArmGraspIteration) -> None:
            bar.update(1)
            bar.set_postfix(eps=f"{h.exact_eps:.4f}", z=f"{h.contact_height_m:.3f}")
            if not tty:
                log.info("grasp_arm iteration %d: exact eps %.4f, mean contact height %.3f m",
                         bar.n, h.exact_eps, h.contact_height_m)

        o = cfg.object
        res = arm_grasp_alternation(setup.robot, setup.free, st.q, setup.geometry,
                                    np.diag(o.Q_w_diag), o.mu, o.num_edges,
                                    cfg.alternation, seed=cfg.seed, progress=progress,
                                    balls=setup.balls)
        bar.close()
    with stage("penetration"):
        pen = _penetration(cfg, setup, res)
    forces = planned(cfg, setup, res)
    with stage("hold"):
        hold, hold_metrics = hold_rows(cfg, setup, res, forces)
    writer.table("contacts", contact_rows(res, forces))
    writer.table("hold", hold)
    writer.table("joints", joint_rows(res, setup.robot))
    writer.table("iterations", iteration_rows(res))
    writer.table("penetration", pen)
    writer.table("skeleton", skeleton_rows(res, setup.robot))
    record = {"arm_urdf": cfg.robot.arm_urdf, "hand_urdf": cfg.robot.hand_urdf,
              "flange": cfg.robot.flange, "mount_xyz": list(cfg.robot.mount_xyz),
              "mount_rpy": list(cfg.robot.mount_rpy), "tips": list(cfg.robot.tips),
              "tip_point": list(cfg.robot.tip_point), "tip_radius": cfg.robot.tip_radius,
              "base_xyz": setup.robot.base.translation.tolist(),
              "base_rotation": setup.robot.base.rotation.tolist(),
              "free_joints": setup.free, "cylinder": {"radius": o.radius,
                                                      "half_height": o.half_height,
                                                      "band": o.band}}
    (writer.tables_dir / "robot.json").write_text(json.dumps(record, indent=2) + "\n")
    metrics = metrics_of(res, pen)
    metrics.update(hold_metrics)
    metrics["start_distance_error_m"] = st.distance_error_m
    metrics["start_clearance_m"] = _finite(st.clearance_m)
    metrics["collision_spheres"] = 0 if setup.balls is None else len(setup.balls)
    metrics["move_arm"] = cfg.move_arm
    with stage("figures"):
        from experiments.plots.grasp_arm import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    metrics["total_wall_time_s"] = time.perf_counter() - t0
    metrics = {k: v for k, v in metrics.items() if v is not None}
    if cfg.seeds.enabled and not cfg.seeds.job:
        with stage("seeds/collect"):
            seeds = collect_arm_seeds(cfg.seeds, metrics, cfg.seed)
        writer.table("seeds", seeds)
        metrics.update(seeds_metrics(seeds, ARM_SUMMARIZED))
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/grasp_arm", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point (a per-seed job, ``seeds.job``, writes into ``<out_dir>/s<seed>``)."""
    if dcfg.seeds.job:
        dcfg.out_dir = f"{dcfg.out_dir}/s{dcfg.seed}"
    run_app(dcfg, run, PIPELINE)


if __name__ == "__main__":
    launch(main)
