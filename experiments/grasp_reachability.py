"""Section 5.3.5 reachability (Fig. 5-12, 5-13): IK of targets in a box as BMIs.

Targets are sampled uniformly in a cube placed across the arm's outer reach boundary
(``robot.box``; seeds in config). Each is an IK BMI in maximal coordinates (Eq. 5.23-5.26,
:mod:`cwslib.ik`) solved by Algorithm 4 with three outcomes: reachable (converged; the
recovered joint angles are checked with pinocchio's forward kinematics), unreachable (the
relaxation is infeasible: a certificate) and unknown. Every target is cross-checked by
multi-start IPOPT IK (``ipopt_reached``; a certified target must never be reached), and the
outer reach boundary is estimated by IPOPT along rays from the first joint's origin
(``boundary_distance_m``, positive outside).

The targets run as a Hydra multirun of shards (joblib here, ``hydra/launcher=submitit_slurm``
on a cluster; the profile sets the sweep ``shard=range(0,<shards>)``), each writing
``<shards_dir>/shard_<k>.json`` (``outputs/``, git-ignored); the plain run collects them::

    python -m experiments.grasp_reachability --multirun     # the shards of the profile
    python -m experiments.grasp_reachability                # collect, boundary, figures

and writes ``results/grasp_reachability/``: ``tables/targets.csv``
(``target,x,y,z,status,sdp_calls,time_s,fk_error_m,ipopt_reached,boundary_distance_m,q_*``),
``tables/robot.json``, ``tables/boundary.csv``, ``tables/thesis_formulation.csv`` (the same
first targets with the thesis code's formulation, without the axis equalities), the metrics
and the figures of :mod:`experiments.plots.grasp_reachability`. With
``run_missing_shards: true`` (quick profile) the plain run solves missing shards itself.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import hydra
import numpy as np
import pandas as pd
import pinocchio as pin
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig

from cwslib.ik import (
    REACHABLE,
    UNKNOWN,
    UNREACHABLE,
    IKSettings,
    IKSolver,
    JointSpec,
    KinematicChain,
    KinematicsError,
    ReachNLP,
    boundary_distance,
    kinematic_chain,
    place_base,
    reach_boundary,
    serial_model,
)
from cwslib.robots import robot_data_dir
from experiments.app import launch, run_app, validated_config
from experiments.config import Check, ConfigError, schema_of
from experiments.io import ResultWriter, atomic_write_text, progress, stage

__all__ = ["ReachabilityConfig", "RobotConfig", "build_chain", "run", "sample_targets",
           "solve_shard"]

PIPELINE = "grasp_reachability"


# ----------------------------------------------------------------------------- config
@dataclass
class BoxConfig:
    """The sample cube (Fig. 5-12): centre in the world and side length."""

    centre: list[float] = field(default_factory=lambda: [0.75, 0.0, 0.3])
    size: float = 0.6

    def checks(self) -> list[Check]:
        return [("centre", len(self.centre) == 3, "an [x, y, z]"),
                ("size", self.size > 0, f"must be > 0, got {self.size}")]


@dataclass
class RobotConfig:
    """The arm (``conf/grasp_reachability/robot/*.yaml``): a URDF of example-robot-data or an
    explicit joint list, the base placement, the end-effector frame and point, the box."""

    name: str = MISSING
    urdf: str | None = None
    joints: list[JointSpec] = field(default_factory=list)
    base_xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    base_rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    ee_frame: str = "tool0"
    ee_point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    box: BoxConfig = field(default_factory=BoxConfig)

    def checks(self) -> list[Check]:
        out: list[Check] = [
            ("urdf", (self.urdf is None) != (not self.joints),
             "give either urdf (relative to example-robot-data robots/) or joints, not both"),
            ("base_xyz", len(self.base_xyz) == 3, "an [x, y, z]"),
            ("base_rpy", len(self.base_rpy) == 3, "a [roll, pitch, yaw]"),
            ("ee_point", len(self.ee_point) == 3, "an [x, y, z]"),
        ]
        if all(ok for _, ok, _ in out):
            try:
                build_chain(self)
            except FileNotFoundError as exc:
                out.append(("urdf", False, str(exc)))
            except KinematicsError as exc:
                key = "ee_frame" if exc.key == self.ee_frame else (
                    "joints" if self.joints else "urdf")
                out.append((key, False, str(exc)))
        return out


@dataclass
class IpoptConfig:
    """Multi-start IPOPT: the reach check per target and the boundary rays."""

    starts: int = 5
    reach_tol_m: float = 1e-5
    boundary_grid: int = 12
    boundary_starts: int = 3

    def checks(self) -> list[Check]:
        return [("starts", self.starts >= 1, "must be >= 1"),
                ("reach_tol_m", self.reach_tol_m > 0, "must be > 0"),
                ("boundary_grid", self.boundary_grid >= 2, "must be >= 2"),
                ("boundary_starts", self.boundary_starts >= 1, "must be >= 1")]


@dataclass
class ReachabilityConfig:
    """Reachability pipeline configuration (``conf/grasp_reachability/config.yaml``)."""

    out_dir: str = "results/grasp_reachability"
    shards_dir: str = "outputs/grasp_reachability_shards"
    samples: int = 10000
    seed: int = 0
    shards: int = 8
    shard: int | None = None
    run_missing_shards: bool = False
    thesis_samples: int = 0
    robot: RobotConfig = field(default_factory=RobotConfig)
    #: Algorithm 4 (thesis code: tol 1e-3, alpha 0.01, 200 iterations, 3 restarts)
    ik: IKSettings = field(default_factory=IKSettings)
    ipopt: IpoptConfig = field(default_factory=IpoptConfig)

    def checks(self) -> list[Check]:
        out: list[Check] = [
            ("samples", self.samples >= 1, f"must be >= 1, got {self.samples}"),
            ("shards", 1 <= self.shards <= max(self.samples, 1), "in [1, samples]"),
            ("shard", self.shard is None or 0 <= self.shard < self.shards,
             f"in [0, shards = {self.shards}) or null, got {self.shard}"),
            ("thesis_samples", 0 <= self.thesis_samples <= self.samples, "in [0, samples]"),
        ]
        return out + [_plausible_box(self.robot)]


ConfigStore.instance().store(name="grasp_reachability_schema",
                              node=schema_of(ReachabilityConfig))


def _plausible_box(robot: RobotConfig) -> Check:
    """``robot.box.centre``: some of the box within the chain's largest possible reach."""
    key = "robot.box.centre"
    try:
        chain = build_chain(robot)
    except (KinematicsError, FileNotFoundError):
        return (key, True, "")  # reported by the robot's own checks
    c, h = np.asarray(robot.box.centre, float), 0.5 * robot.box.size
    base = chain.base_position()
    nearest = np.clip(base, c - h, c + h)
    gap = float(np.linalg.norm(nearest - base)) - chain.max_reach()
    return (key, gap <= 0.0, f"the box around {c.round(4).tolist()} (side {robot.box.size} m) is "
            f"{gap:.3f} m beyond any reach of {robot.name} (at most {chain.max_reach():.3f} m "
            f"from its first joint at {base.round(4).tolist()})")


# ----------------------------------------------------------------------------- robot
def build_chain(robot: RobotConfig) -> KinematicChain:
    """The kinematic chain of the configured arm (URDF or joint list, base placed)."""
    if robot.urdf is not None:
        path = robot_data_dir() / robot.urdf
        if not path.is_file():
            raise FileNotFoundError(f"no URDF {path}")
        model = place_base(pin.buildModelFromUrdf(str(path)), robot.base_xyz, robot.base_rpy)
    else:
        model = serial_model(robot.joints, robot.base_xyz, robot.base_rpy, tip_frame="flange")
    return kinematic_chain(model, robot.ee_frame, robot.ee_point)


def robot_record(robot: RobotConfig, chain: KinematicChain) -> dict:
    """``tables/robot.json``: URDF path (relative to example-robot-data ``robots/``), base
    placement, end-effector frame and point, and the chain's joints."""
    return {"name": robot.name, "urdf": robot.urdf, "base_xyz": list(robot.base_xyz),
            "base_rpy": list(robot.base_rpy), "ee_frame": robot.ee_frame,
            "ee_point": list(robot.ee_point), "box_centre": list(robot.box.centre),
            "box_size": robot.box.size,
            "joints": [{"name": j.name, "lower": j.lower, "upper": j.upper} for j in chain.joints]}


# ----------------------------------------------------------------------------- shards
def sample_targets(cfg: ReachabilityConfig) -> np.ndarray:
    """``samples`` targets uniform in the box (seeded by ``seed``)."""
    c, h = np.asarray(cfg.robot.box.centre, float), 0.5 * cfg.robot.box.size
    return c + np.random.default_rng(cfg.seed).uniform(-h, h, (cfg.samples, 3))


def fingerprint(cfg: ReachabilityConfig) -> str:
    """Hash of everything a shard's rows depend on (stale shards are refused)."""
    key = {"robot": asdict(cfg.robot), "samples": cfg.samples, "seed": cfg.seed,
           "shards": cfg.shards, "ik": asdict(cfg.ik), "ipopt": asdict(cfg.ipopt),
           "thesis_samples": cfg.thesis_samples}
    return hashlib.sha1(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:16]


def shard_path(cfg: ReachabilityConfig, k: int) -> Path:
    """Where shard ``k`` writes its rows."""
    return Path(hydra.utils.to_absolute_path(cfg.shards_dir)) / f"shard_{k:03d}.json"


def target_row(solver: IKSolver, nlp: ReachNLP, cfg: ReachabilityConfig, index: int,
               target: np.ndarray) -> dict:
    """BMI outcome, recovered angles and the IPOPT reach check of one target."""
    chain = solver.chain
    res = solver.solve(target, seed=cfg.seed + index)
    rng = np.random.default_rng([cfg.seed, index])
    starts = [chain.random_angles(rng) for _ in range(cfg.ipopt.starts)]
    if np.all(np.isfinite(res.angles)):
        starts.insert(0, np.clip(res.angles, chain.lower, chain.upper))
    reach = nlp.distance(target, starts, stop_below=cfg.ipopt.reach_tol_m)
    row = {"target": index, "x": target[0], "y": target[1], "z": target[2],
           "status": res.status, "sdp_calls": res.sdp_calls, "time_s": res.time_s,
           "fk_error_m": res.fk_error_m if res.status == REACHABLE else np.nan,
           "ipopt_reached": bool(reach.value <= cfg.ipopt.reach_tol_m),
           "ipopt_distance_m": reach.value, "gap": res.gap, "message": res.bmi.message}
    for j, q in enumerate(res.angles):
        row[f"q_{j}"] = q if res.status == REACHABLE else np.nan
    return row


def solve_shard(cfg: ReachabilityConfig, k: int) -> dict:
    """Solve the targets ``k, k + shards, ...`` (and the thesis-formulation comparison)."""
    chain = build_chain(cfg.robot)
    solver = IKSolver(chain, cfg.ik)
    nlp = ReachNLP(chain)
    targets = sample_targets(cfg)
    idx = range(k, cfg.samples, cfg.shards)
    rows = [target_row(solver, nlp, cfg, i, targets[i])
            for i in progress(idx, f"reachability shard {k}")]
    thesis = IKSolver(chain, replace(cfg.ik, axis_cuts=False))
    trows = []
    for i in range(k, cfg.thesis_samples, cfg.shards):
        r = thesis.solve(targets[i], seed=cfg.seed + i)
        trows.append({"target": i, "status": r.status, "sdp_calls": r.sdp_calls,
                      "time_s": r.time_s})
    return {"fingerprint": fingerprint(cfg), "shard": k, "rows": rows, "thesis_rows": trows}


def write_shard(cfg: ReachabilityConfig, k: int) -> Path:
    """Solve shard ``k`` and write it atomically."""
    record = solve_shard(cfg, k)
    path = shard_path(cfg, k)
    atomic_write_text(path, json.dumps(record, default=float) + "\n")
    return path


def collect(cfg: ReachabilityConfig) -> tuple[pd.DataFrame, pd.DataFrame]:
    """All shards' rows in target order (missing or stale shards: solved here when
    ``run_missing_shards``, else an error naming the multirun command)."""
    rows, trows = [], []
    fp = fingerprint(cfg)
    for k in range(cfg.shards):
        path = shard_path(cfg, k)
        rec = json.loads(path.read_text()) if path.exists() else None
        if rec is None or rec.get("fingerprint") != fp:
            if not cfg.run_missing_shards:
                why = "missing" if rec is None else "from another configuration"
                raise ConfigError("shards_dir", f"shard {path} is {why}: run `python -m "
                                  f"experiments.{PIPELINE} --multirun` with the same overrides "
                                  "(or set run_missing_shards=true)")
            write_shard(cfg, k)
            rec = json.loads(path.read_text())
        rows += rec["rows"]
        trows += rec["thesis_rows"]
    df = pd.DataFrame(rows).sort_values("target").reset_index(drop=True)
    tdf = pd.DataFrame(trows, columns=["target", "status", "sdp_calls", "time_s"])
    return df, tdf.sort_values("target").reset_index(drop=True)


# ----------------------------------------------------------------------------- metrics
def _frac(mask: pd.Series) -> float:
    return float(mask.mean()) if len(mask) else 0.0


def outcome_metrics(df: pd.DataFrame, prefix: str = "") -> dict:
    """Fractions of the three outcomes, SDP calls and BMI time. "Within 5 SDP calls" (Fig.
    5-13) is read both ways: ``within5_frac`` at most 5 calls, ``within5_strict_frac`` fewer
    than 5."""
    reach = df[df["status"] == REACHABLE]
    calls = reach["sdp_calls"].to_numpy()
    return {
        f"{prefix}samples": len(df),
        f"{prefix}reachable_frac": _frac(df["status"] == REACHABLE),
        f"{prefix}unreachable_frac": _frac(df["status"] == UNREACHABLE),
        f"{prefix}unknown_frac": _frac(df["status"] == UNKNOWN),
        f"{prefix}within5_frac": _frac(reach["sdp_calls"] <= 5),
        f"{prefix}within5_strict_frac": _frac(reach["sdp_calls"] < 5),
        f"{prefix}sdp_calls_median": float(np.median(calls)) if len(calls) else 0.0,
        f"{prefix}mean_bmi_time_s": float(df["time_s"].mean()),
        f"{prefix}mean_bmi_time_reachable_s": float(reach["time_s"].mean()) if len(reach)
        else 0.0,
    }


def check_metrics(df: pd.DataFrame) -> dict:
    """The cross-checks: FK of the recovered angles, IPOPT against the certificates, the
    unknown layer's distance to the IPOPT reach boundary."""
    reach, unk = df[df["status"] == REACHABLE], df[df["status"] == UNKNOWN]
    unr = df[df["status"] == UNREACHABLE]
    bd = df["boundary_distance_m"]
    ubd = np.abs(unk["boundary_distance_m"].dropna())
    return {
        "fk_error_max_m": float(reach["fk_error_m"].max()) if len(reach) else 0.0,
        "unreachable_ipopt_reached": int(unr["ipopt_reached"].sum()),
        "reachable_ipopt_reached_frac": _frac(reach["ipopt_reached"]),
        "unknown_ipopt_reached": int(unk["ipopt_reached"].sum()),
        "unknown_count": len(unk),
        "unknown_boundary_distance_median_m": float(np.median(ubd)) if len(ubd) else 0.0,
        "unknown_boundary_distance_max_m": float(ubd.max()) if len(ubd) else 0.0,
        "unreachable_boundary_distance_min_m": float(unr["boundary_distance_m"].min())
        if len(unr) and unr["boundary_distance_m"].notna().any() else 0.0,
        "ipopt_reached_outside_boundary": int((df["ipopt_reached"] & (bd > 1e-3)).sum()),
        "boundary_nan_targets": int(bd.isna().sum()),
    }


# ----------------------------------------------------------------------------- run
def run(cfg: ReachabilityConfig, writer: ResultWriter) -> dict:
    """Collect the shards, estimate the reach boundary, write tables, metrics, figures."""
    t0 = time.perf_counter()
    with stage("shards/collect"):
        df, tdf = collect(cfg)
    chain = build_chain(cfg.robot)
    with stage("boundary"):
        nlp = ReachNLP(chain)
        pts = df[["x", "y", "z"]].to_numpy()
        bnd = reach_boundary(nlp, chain.base_position(), pts, cfg.ipopt.boundary_grid,
                             cfg.ipopt.boundary_starts, seed=cfg.seed,
                             reach_tol=cfg.ipopt.reach_tol_m)
        df["boundary_distance_m"] = boundary_distance(bnd, pts)
    qcols = [c for c in df.columns if c.startswith("q_")]
    cols = ["target", "x", "y", "z", "status", "sdp_calls", "time_s", "fk_error_m",
            "ipopt_reached", "boundary_distance_m", *qcols]
    writer.table("targets", df[cols])
    A, E = np.meshgrid(bnd.azimuths, bnd.elevations, indexing="ij")
    P = bnd.points()
    writer.table("boundary", pd.DataFrame({"azimuth": A.ravel() + bnd.azimuth0,
                                           "elevation": E.ravel(), "radius": bnd.radius.ravel(),
                                           "x": P[:, 0], "y": P[:, 1], "z": P[:, 2]}))
    writer.table("thesis_formulation", tdf)
    (writer.tables_dir / "robot.json").write_text(
        json.dumps(robot_record(cfg.robot, chain), indent=2) + "\n")
    metrics = {**outcome_metrics(df), **check_metrics(df)}
    metrics["boundary_centre_distance_min_m"] = float(np.nanmin(bnd.radius))
    metrics["boundary_centre_distance_max_m"] = float(np.nanmax(bnd.radius))
    if len(tdf):
        metrics.update(outcome_metrics(tdf, prefix="thesis_formulation."))
    metrics["collect_wall_time_s"] = time.perf_counter() - t0
    with stage("figures"):
        from experiments.plots.grasp_reachability import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/grasp_reachability", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point: one shard (``shard=k``, the multirun jobs) or the collecting run."""
    if dcfg.get("shard") is None:
        run_app(dcfg, run, PIPELINE)
        return
    cfg = validated_config(dcfg)
    t0 = time.perf_counter()
    path = write_shard(cfg, cfg.shard)
    print(f"wrote {path} in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    launch(main)
