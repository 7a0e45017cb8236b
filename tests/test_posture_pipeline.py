"""The section-5.4 posture pipeline end to end (push test off: physics is checked elsewhere)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest


@pytest.fixture(scope="module")
def quick_run(quick_pipeline) -> Path:
    return quick_pipeline("posture", "push.enabled=false")


@pytest.mark.slow
def test_margins_grow_and_certificates_hold(quick_run: Path):
    m = json.loads((quick_run / "metrics.json").read_text())
    for case in ("humanoid", "quadruped"):
        assert m[f"{case}.margin_optimized_m"] > 1.5 * m[f"{case}.margin_initial_m"] > 0
        assert m[f"{case}.certified_eps_m"] <= m[f"{case}.margin_optimized_m"] + 1e-6
    assert m["quadruped.facets_switched"] >= 1


@pytest.mark.slow
def test_support_tables_match_the_reported_margin(quick_run: Path):
    import numpy as np
    import pandas as pd

    from cwslib.polygon import polygon_signed_distance

    for case in ("humanoid", "quadruped"):
        sup = pd.read_csv(quick_run / "tables" / f"{case}_support.csv")
        com = pd.read_csv(quick_run / "tables" / f"{case}_com.csv")
        for posture in ("initial", "optimized"):
            V = sup[sup["posture"] == posture][["x", "y"]].to_numpy()
            row = com[com["posture"] == posture].iloc[0]
            d = polygon_signed_distance(V, np.array([row["x"], row["y"]]))
            assert d == pytest.approx(row["margin_m"], abs=1e-6)


@pytest.mark.slow
def test_contact_table_rebuilds_the_support_region(quick_run: Path):
    """The contacts table has the common per-contact columns, enough to rebuild the cones:
    the quadruped's (unbounded cones, so the region does not depend on the mass) give its
    published support region again, by the independent LP of cwslib.checks."""
    import numpy as np
    import pandas as pd

    from cwslib.checks import support_region_lp
    from cwslib.contact_sets import CONTACT_COLUMNS
    from cwslib.contacts import Contact
    from cwslib.polygon import polygon_signed_distance

    for case in ("humanoid", "quadruped"):
        table = pd.read_csv(quick_run / "tables" / f"{case}_contacts.csv")
        assert list(table.columns) == ["posture", *CONTACT_COLUMNS]
    com = pd.read_csv(quick_run / "tables" / "quadruped_com.csv")
    for posture, rows in table.groupby("posture"):
        assert rows["max_force"].isna().all()
        cs = [Contact(r[["px", "py", "pz"]].to_numpy(float), r[["nx", "ny", "nz"]].to_numpy(float),
                      r["mu"], int(r["num_edges"]), tangent=r[["tx", "ty", "tz"]].to_numpy(float))
              for _, r in rows.iterrows()]
        row = com[com["posture"] == posture].iloc[0]
        d = polygon_signed_distance(support_region_lp(cs, 10.0), np.array([row["x"], row["y"]]))
        assert d == pytest.approx(row["margin_m"], abs=1e-6), posture


@pytest.mark.parametrize(("override", "key"), [
    ("humanoid.robot.contacts.left_hand.max_force=-5",
     "humanoid.robot.contacts.left_hand.max_force"),
    ("quadruped.terrain.ground_mu=-0.1", "quadruped.terrain.ground_mu"),
    ("quadruped.robot.contacts.FL.radius=-0.01", "quadruped.robot.contacts.FL.radius"),
    ("terrain@humanoid.terrain=stones", "humanoid.terrain.hand"),
    ("humanoid.terrain.hand.lower=[0,0]", "humanoid.terrain.hand.lower"),
])
def test_bad_config_names_the_key(run_pipeline, tmp_path: Path, override: str, key: str):
    proc = run_pipeline("posture", override, f"out_dir={tmp_path / 'out'}", cwd=tmp_path,
                        timeout=300)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert key in proc.stderr
    assert not (tmp_path / "out").exists()


def test_unknown_frame_is_reported_before_any_solve(run_pipeline, tmp_path: Path):
    proc = run_pipeline("posture", "humanoid.enabled=false",
                        "quadruped.robot.contacts.FL.frame=FL_FOOTX",
                        f"out_dir={tmp_path / 'out'}", cwd=tmp_path, timeout=300)
    assert proc.returncode != 0
    assert "FL_FOOTX" in proc.stderr and "quadruped" in proc.stderr
    assert not (tmp_path / "out" / "metrics.json").exists()


@pytest.mark.slow
def test_another_quadruped_runs_from_config_only(run_pipeline, tmp_path: Path):
    """Go1 (example-robot-data) on the stepping stones, chosen by the robot= group only."""
    out = tmp_path / "results" / "posture"
    proc = run_pipeline("posture", "profile=quick", "humanoid.enabled=false",
                        "robot@quadruped.robot=go1", "push.n_directions=2", f"out_dir={out}",
                        cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    m = json.loads((out / "metrics.json").read_text())
    assert "humanoid.margin_initial_m" not in m
    assert m["quadruped.margin_optimized_m"] > m["quadruped.margin_initial_m"] > 0
    assert m["quadruped.certified_eps_m"] <= m["quadruped.margin_optimized_m"] + 1e-6
    assert m["quadruped.push_optimized_worst_n"] > 0  # it stands in pybullet
    import pandas as pd

    cases = pd.read_csv(out / "tables" / "cases.csv")
    assert cases["robot"].tolist() == ["go1"]
