"""The section-5.4 posture pipeline end to end (push test off: physics is checked elsewhere)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("posture")
    out = work / "results" / "posture"
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.posture", "profile=quick", "push.enabled=false",
         f"out_dir={out}"],
        cwd=work, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


def test_margins_grow_and_certificates_hold(run_dir: Path):
    m = json.loads((run_dir / "metrics.json").read_text())
    for case in ("humanoid", "quadruped"):
        assert m[f"{case}.margin_optimized_m"] > 1.5 * m[f"{case}.margin_initial_m"] > 0
        assert m[f"{case}.certified_eps_m"] <= m[f"{case}.margin_optimized_m"] + 1e-6
    assert m["quadruped.facets_switched"] >= 1


def test_support_tables_match_the_reported_margin(run_dir: Path):
    import numpy as np
    import pandas as pd

    from cwslib.polygon import polygon_signed_distance

    for case in ("humanoid", "quadruped"):
        sup = pd.read_csv(run_dir / "tables" / f"{case}_support.csv")
        com = pd.read_csv(run_dir / "tables" / f"{case}_com.csv")
        for posture in ("initial", "optimized"):
            V = sup[sup["posture"] == posture][["x", "y"]].to_numpy()
            row = com[com["posture"] == posture].iloc[0]
            d = polygon_signed_distance(V, np.array([row["x"], row["y"]]))
            assert d == pytest.approx(row["margin_m"], abs=1e-6)


@pytest.mark.parametrize(("override", "key"), [
    ("humanoid.robot.contacts.left_hand.max_force=-5",
     "humanoid.robot.contacts.left_hand.max_force"),
    ("quadruped.terrain.ground_mu=-0.1", "quadruped.terrain.ground_mu"),
    ("quadruped.robot.contacts.FL.radius=-0.01", "quadruped.robot.contacts.FL.radius"),
    ("terrain@humanoid.terrain=stones", "humanoid.terrain.hand"),
])
def test_bad_config_names_the_key(tmp_path: Path, override: str, key: str):
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.posture", override, f"out_dir={tmp_path / 'out'}"],
        cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
        text=True, timeout=300,
    )
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert key in proc.stderr
    assert not (tmp_path / "out").exists()


def test_unknown_frame_is_reported_before_any_solve(tmp_path: Path):
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.posture", "humanoid.enabled=false",
         "quadruped.robot.contacts.FL.frame=FL_FOOTX", f"out_dir={tmp_path / 'out'}"],
        cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
        text=True, timeout=300,
    )
    assert proc.returncode != 0
    assert "FL_FOOTX" in proc.stderr and "quadruped" in proc.stderr
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_another_quadruped_runs_from_config_only(tmp_path: Path):
    """Go1 (example-robot-data) on the stepping stones, chosen by the robot= group only."""
    out = tmp_path / "results" / "posture"
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.posture", "profile=quick", "humanoid.enabled=false",
         "robot@quadruped.robot=go1", "push.n_directions=2", f"out_dir={out}"],
        cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
        text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    m = json.loads((out / "metrics.json").read_text())
    assert "humanoid.margin_initial_m" not in m
    assert m["quadruped.margin_optimized_m"] > m["quadruped.margin_initial_m"] > 0
    assert m["quadruped.certified_eps_m"] <= m["quadruped.margin_optimized_m"] + 1e-6
    assert m["quadruped.push_optimized_n"] > 0  # it stands in pybullet
    import pandas as pd

    cases = pd.read_csv(out / "tables" / "cases.csv")
    assert cases["robot"].tolist() == ["go1"]
