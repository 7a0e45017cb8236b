"""The Sec. 5.3.5 reachability pipeline: config validation before any solve, shards, and the
quick profile end to end with its tables re-checked independently."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from conftest import hydra_config, hydra_config_error

from cwslib.ik import REACHABLE, IKSettings, IKSolver, kinematic_chain
from cwslib.robots import robot_data_dir
from experiments import grasp_reachability as gr
from experiments.config import ConfigError, validate

ROOT = Path(__file__).resolve().parents[1]

METRICS = ("samples", "reachable_frac", "unreachable_frac", "unknown_frac", "within5_frac",
           "mean_bmi_time_s", "fk_error_max_m", "unreachable_ipopt_reached",
           "unknown_boundary_distance_median_m")
COLUMNS = ["target", "x", "y", "z", "status", "sdp_calls", "time_s", "fk_error_m",
           "ipopt_reached", "boundary_distance_m", *[f"q_{k}" for k in range(6)]]


def config(*overrides: str) -> gr.ReachabilityConfig:
    """The quick-profile config with ``overrides`` (not validated)."""
    return hydra_config("grasp_reachability", "profile=quick", *overrides)


def config_error(*overrides: str) -> ConfigError:
    """The error ``validate`` raises on the quick-profile config with ``overrides``."""
    return hydra_config_error("grasp_reachability", "profile=quick", *overrides)


# ----------------------------------------------------------------------------- config
def test_profiles_and_robots_validate():
    for prof in ("quick", "full"):
        validate(hydra_config("grasp_reachability", f"profile={prof}"))
    cfg = config("robot=irb140")
    validate(cfg)
    chain = gr.build_chain(cfg.robot)
    assert chain.dof == 6 and chain.base_position() == pytest.approx([0, 0, 0.1095])


def test_unknown_frame_is_named():
    err = config_error("robot.ee_frame=palm_center")
    assert err.key == "robot.ee_frame" and "palm_center" in str(err)


def test_box_beyond_any_reach_is_named():
    err = config_error("robot.box.centre=[5.0,0.0,0.0]")
    assert err.key == "robot.box.centre" and "beyond any reach" in str(err)


def test_prismatic_joint_is_named(tmp_path):
    urdf = tmp_path / "slider.urdf"
    urdf.write_text("""<robot name="slider">
  <link name="base"/><link name="carriage"/><link name="arm"/>
  <joint name="rail" type="prismatic"><parent link="base"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="pivot" type="revolute"><parent link="carriage"/><child link="arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>""")
    err = config_error(f"robot.urdf={urdf}", "robot.ee_frame=arm")
    assert err.key == "robot.urdf" and "'rail' is prismatic" in str(err)


def test_bad_values_are_named():
    assert config_error("shard=5").key == "shard"
    assert config_error("ik.tol=0").key == "ik.tol"
    assert config_error("robot.box.size=-1").key == "robot.box.size"
    assert config_error("+robot.joints=[{name: j, axis: [0, 0, 1]}]").key == "robot.urdf"


def test_config_error_exits_before_any_solve(tmp_path, run_pipeline):
    proc = run_pipeline("grasp_reachability", "profile=quick", "robot.ee_frame=nowhere",
                        f"out_dir={tmp_path / 'out'}", cwd=tmp_path, timeout=300)
    assert proc.returncode == 2
    assert "robot.ee_frame" in proc.stderr and "nowhere" in proc.stderr
    assert not (tmp_path / "out").exists()


# ----------------------------------------------------------------------------- shards
def test_missing_or_stale_shards_are_refused(tmp_path):
    cfg = config(f"shards_dir={tmp_path}", "run_missing_shards=false")
    with pytest.raises(ConfigError, match="missing") as exc:
        gr.collect(cfg)
    assert exc.value.key == "shards_dir"
    for k in range(cfg.shards):
        gr.shard_path(cfg, k).write_text(json.dumps({"fingerprint": "old", "rows": []}))
    with pytest.raises(ConfigError, match="another configuration"):
        gr.collect(cfg)


def test_shards_partition_the_targets(tmp_path):
    cfg = config(f"shards_dir={tmp_path}", "samples=6", "shards=3", "thesis_samples=2",
                 "ipopt.starts=1")
    recs = [gr.solve_shard(cfg, k) for k in range(cfg.shards)]
    idx = sorted(r["target"] for rec in recs for r in rec["rows"])
    assert idx == list(range(6))
    assert sorted(r["target"] for rec in recs for r in rec["thesis_rows"]) == [0, 1]
    targets = gr.sample_targets(cfg)
    row = recs[1]["rows"][0]
    assert [row["x"], row["y"], row["z"]] == pytest.approx(targets[1])


# ----------------------------------------------------------------------------- pipeline
@pytest.fixture(scope="module")
def run_dir(quick_pipeline) -> Path:
    return quick_pipeline("grasp_reachability")


@pytest.mark.slow
def test_quick_run_contract(run_dir: Path):
    m = json.loads((run_dir / "metrics.json").read_text())
    assert all(k in m for k in METRICS)
    df = pd.read_csv(run_dir / "tables" / "targets.csv")
    assert list(df.columns) == COLUMNS and len(df) == m["samples"]
    assert set(df["status"]) <= {"reachable", "unreachable", "unknown"}
    assert m["unreachable_ipopt_reached"] == 0 and m["fk_error_max_m"] <= 1e-3
    assert m["reachable_frac"] + m["unreachable_frac"] + m["unknown_frac"] == pytest.approx(1)
    robot = json.loads((run_dir / "tables" / "robot.json").read_text())
    assert robot["urdf"] == "ur_description/urdf/ur5_joint_limited_robot.urdf"
    assert {"base_xyz", "base_rpy", "ee_frame", "ee_point"} <= set(robot)
    for fig in ("fig5_12_reachability.png", "fig5_13_sdp_calls.png"):
        assert (run_dir / "figures" / fig).stat().st_size > 0


@pytest.mark.slow
def test_quick_run_recheck(run_dir: Path):
    """Pinocchio FK of the published angles reaches each reachable target; an unreachable one
    is truly out of the IK's reach: the relaxation at that target is infeasible again."""
    df = pd.read_csv(run_dir / "tables" / "targets.csv")
    robot = json.loads((run_dir / "tables" / "robot.json").read_text())
    model = pin.buildModelFromUrdf(str(robot_data_dir() / robot["urdf"]))
    chain = kinematic_chain(model, robot["ee_frame"], robot["ee_point"])
    reach = df[df["status"] == REACHABLE]
    for _, r in reach.iterrows():
        q = r[[f"q_{k}" for k in range(6)]].to_numpy(float)
        err = np.linalg.norm(chain.point_position(q) - r[["x", "y", "z"]].to_numpy(float))
        assert err == pytest.approx(r["fk_error_m"], abs=1e-9) and err <= 1e-3
        assert np.all(q >= chain.lower - 1e-9) and np.all(q <= chain.upper + 1e-9)
    solver = IKSolver(chain, IKSettings(axis_cuts=True))
    for _, r in df[df["status"] == "unreachable"].head(5).iterrows():
        assert not solver.relaxation_feasible(r[["x", "y", "z"]].to_numpy(float))
        assert r["boundary_distance_m"] > 0


@pytest.mark.slow
def test_multirun_shards_then_collect(tmp_path, run_pipeline):
    """The profile's sweep writes one shard per job; the plain run only collects them."""
    common = ["profile=quick", "samples=4", "thesis_samples=0", "ipopt.starts=1",
              f"out_dir={tmp_path / 'results' / 'grasp_reachability'}",
              f"shards_dir={tmp_path / 'shards'}"]
    proc = run_pipeline("grasp_reachability", "--multirun", "hydra.launcher.n_jobs=1",
                        *common, cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert sorted(p.name for p in (tmp_path / "shards").iterdir()) == ["shard_000.json",
                                                                      "shard_001.json"]
    proc = run_pipeline("grasp_reachability", "run_missing_shards=false", *common,
                        cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    df = pd.read_csv(tmp_path / "results" / "grasp_reachability" / "tables" / "targets.csv")
    assert list(df["target"]) == [0, 1, 2, 3]
