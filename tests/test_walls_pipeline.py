"""The section-5.5 walls pipeline end to end (quick profile: 5 knots, fixed multipliers)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
PHASES = ("initial", "optimized")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def run_dir(quick_pipeline) -> Path:
    return quick_pipeline("walls")


def _contacts(rows: pd.DataFrame):
    from cwslib import Contact

    return [Contact([r.px, r.py, r.pz], [r.nx, r.ny, r.nz], r.mu, int(r.num_edges),
                    None if pd.isna(r.max_force) else float(r.max_force), [r.tx, r.ty, r.tz])
            for r in rows.itertuples()]


def test_metrics_contract_and_targets(run_dir: Path):
    m = json.loads((run_dir / "metrics.json").read_text())
    for key in ("robot_mass_kg", "n_vars", "solve_time_s"):
        assert key in m
    for p in PHASES:
        for key in ("min_margin_n", "min_margin_over_mg", "knots_below_1n", "min_certified_eps_n",
                    "stance_width_m", "final_com_acc_mps2", "max_dynamics_residual",
                    "max_penetration_m"):
            assert f"{p}.{key}" in m, key
        assert m[f"{p}.certified_le_exact"]
        assert m[f"{p}.max_dynamics_residual"] < 1e-4  # N s, m, 1/s: IPOPT tolerance
        assert m[f"{p}.max_contact_error_m"] < 1e-3
        assert m[f"{p}.lp_feasible_at_099_eps"] == m["num_knots"]
        assert m[f"{p}.lp_infeasible_at_101_margin"] == m["num_knots"]
    # quick profile (fixed multipliers): phase 3 keeps every knot's phase-2 certificate
    # (0.9 of the best eps) and raises the sum; the 0.04 m g target is the full profile's
    assert m["optimized.min_certified_eps_n"] >= 0.9 * m["initial.min_certified_eps_n"] - 1e-3
    assert m["optimized.min_margin_n"] > 0
    assert m["optimized.eps_sdp_ge_eps_nlp"]
    for name in ("fig5_27_margin", "fig5_28_postures", "com_cam", "dynamic_replay_com",
                 "torques"):
        assert (run_dir / "figures" / f"{name}.png").stat().st_size > 0


def test_torque_tables_and_metrics(run_dir: Path):
    """``torques_<phase>.csv`` has a row per knot, the best ratio never above the planned
    forces' (up to the plan's base residual) and the metrics are the table's extremes."""
    m = json.loads((run_dir / "metrics.json").read_text())
    for p in PHASES:
        t = pd.read_csv(run_dir / "tables" / f"torques_{p}.csv")
        assert list(t["knot"]) == list(range(m["num_knots"]))
        assert (t["best_ratio"] > 0).all()
        assert m[f"{p}.torque_best_ratio_max"] == pytest.approx(t["best_ratio"].max())
        assert m[f"{p}.torque_plan_ratio_max"] == pytest.approx(t["plan_ratio"].max())
        assert m[f"{p}.torque_infeasible_knots"] == int((t["best_ratio"] > 1).sum())


def test_collision_constraints_keep_penetration_under_the_bound(run_dir: Path):
    """The quick profile with the sphere constraints: no link deeper than 1 cm past a face
    (the rule of walls.penetration) in the optimized motion, by the clearance table."""
    m = json.loads((run_dir / "metrics.json").read_text())
    assert m["collision_pairs"] > 0
    for p in PHASES:
        t = pd.read_csv(run_dir / "tables" / f"clearance_{p}.csv")
        assert list(t.columns) == ["knot", "s", "link", "body", "distance_m"]
        assert set(t["body"]) <= {"ground", "left_wall", "right_wall"}
        assert t.groupby(["knot", "s"]).size().nunique() == 1  # every link at every sample
        assert t.groupby("knot")["s"].nunique().iloc[0] >= 20
        assert m[f"{p}.max_penetration_m"] == pytest.approx(max(0.0, -t["distance_m"].min()))
    assert m["optimized.max_penetration_m"] <= 0.01


def test_dynamic_replay_metrics(run_dir: Path):
    m = json.loads((run_dir / "metrics.json").read_text())
    assert isinstance(m["dynamic_replay.completed"], bool)
    assert m["dynamic_replay.max_com_error_m"] >= 0
    assert m["dynamic_replay.completed"] == ("dynamic_replay.time_to_failure_s" not in m)
    d = pd.read_csv(run_dir / "tables" / "dynamic_replay.csv")
    assert d["t"].iloc[-1] >= m["dynamic_replay.duration_s"]


def test_table_margin_is_cws_margin_of_the_contact_table(run_dir: Path):
    from cwslib import cws_margin

    for p in PHASES:
        knots = pd.read_csv(run_dir / "tables" / f"knots_{p}.csv")
        contacts = pd.read_csv(run_dir / "tables" / f"contacts_{p}.csv")
        for row in knots.itertuples():
            cs = _contacts(contacts[contacts.knot == row.knot])
            w = [row.w_fx, row.w_fy, row.w_fz, row.w_tx, row.w_ty, row.w_tz]
            eps = cws_margin(cs, w, [row.pw_x, row.pw_y, row.pw_z])
            assert eps == pytest.approx(row.margin, abs=1e-4)
            assert row.certified_eps <= row.margin + 1e-3


def test_pinocchio_dynamics_match_casadi_at_the_solution(run_dir: Path):
    from cwslib.walls.robot import WholeBody

    robot = WholeBody.from_urdf("talos", ["left_sole_link"], "talos_data/srdf/talos.srdf",
                                "half_sitting")
    kf = robot.knot_function()
    m = robot.mass
    for p in PHASES:
        joints = pd.read_csv(run_dir / "tables" / f"joints_{p}.csv")
        knots = pd.read_csv(run_dir / "tables" / f"knots_{p}.csv")
        Q = joints[[f"q_{k}" for k in range(robot.nq)]].to_numpy()
        V = joints[[f"v_{k}" for k in range(robot.nv)]].to_numpy()
        for i, (q, v) in enumerate(zip(Q, V, strict=True)):
            r, h, _, _ = (np.asarray(x).ravel() for x in kf(q, v))
            assert np.abs(r - robot.com(q)).max() <= 1e-8
            assert np.abs(h - robot.momentum(q, v)).max() <= 1e-8
            row = knots.iloc[i]
            com = row[["com_x", "com_y", "com_z"]].to_numpy(float)
            kG = row[["kG_x", "kG_y", "kG_z"]].to_numpy(float)
            comd = row[["comd_x", "comd_y", "comd_z"]].to_numpy(float)
            assert np.abs(com - robot.com(q)).max() <= 1e-6
            assert np.abs(np.concatenate([m * comd, kG]) - robot.momentum(q, v)).max() <= 1e-5


def test_wall_out_of_reach_names_knot_and_contact(run_dir: Path, tmp_path: Path,
                                                 run_pipeline):
    out = tmp_path / "results" / "walls"
    shutil.copytree(run_dir, out)
    before = (out / "metrics.json").read_text()
    proc = run_pipeline("walls", "profile=quick", f"out_dir={out}", "scene.inner_y=1.5",
                        cwd=tmp_path)
    assert proc.returncode == 1
    assert "knot 0" in proc.stderr and "hand" in proc.stderr and "reach" in proc.stderr
    assert (out / "metrics.json").read_text() == before
    assert sorted(p.name for p in (out / "tables").iterdir()) == sorted(
        p.name for p in (run_dir / "tables").iterdir())


def test_bad_config_names_the_key(tmp_path: Path, run_pipeline):
    proc = run_pipeline("walls", "profile=quick", f"out_dir={tmp_path / 'out'}",
                        "robot.contacts.left_hand.mu=-1", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "robot.contacts.left_hand.mu" in proc.stderr
    assert not (tmp_path / "out").exists()
