"""The section-5.3 grasp pipeline end to end (quick profile), re-checked independently."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cwslib.contacts import Contact
from cwslib.grasp.quality import epsilon_metric


@pytest.fixture(scope="module")
def quick_run(quick_pipeline) -> Path:
    return quick_pipeline("grasp")


@pytest.mark.slow
def test_grid_found_and_alternation_monotone(quick_run: Path):
    m = json.loads((quick_run / "metrics.json").read_text())
    for geom in ("sphere", "ellipsoid", "cylinder", "polyhedron"):
        for cone in ("lin", "soc"):
            assert m[f"force_closure.{geom}.{cone}.found"] is True
    assert m["sphere_lin.eps_final"] >= m["sphere_lin.eps_initial"]
    assert m["sphere_lin.eps_monotone"] is True
    assert m["polyhedron.eps_final"] >= m["polyhedron.eps_initial"]


@pytest.mark.slow
def test_published_linearized_grasps_recheck(quick_run: Path):
    """Rebuild each linearized grasp from its table and recompute the exact epsilon."""
    from experiments.grasp import geometries

    for path in sorted((quick_run / "tables").glob("force_closure_*_lin_contacts.csv")):
        Q_w = geometries()[path.name.split("_")[2]][2]  # the thesis code's Q_w of the object
        t = pd.read_csv(path)
        cs = [Contact(r[["px", "py", "pz"]].to_numpy(float), r[["nx", "ny", "nz"]].to_numpy(float),
                      r["mu"], int(r["num_edges"]), tangent=r[["tx", "ty", "tz"]].to_numpy(float))
              for _, r in t.iterrows()]
        eps = float(epsilon_metric(cs, Q_w, reference_point=np.zeros(3)))
        assert eps > 0
        assert eps == pytest.approx(t["exact_eps"].iloc[0], rel=1e-6)


@pytest.mark.slow
def test_quick_run_writes_the_contract_tables_and_figures(quick_run: Path):
    t = pd.read_csv(quick_run / "tables" / "force_closure_sphere_soc_contacts.csv")
    assert list(t.columns) == ["iteration", "contact", "px", "py", "pz", "nx", "ny", "nz",
                               "tx", "ty", "tz", "mu", "num_edges", "max_force", "sos_eps",
                               "exact_eps"]
    assert t["num_edges"].isna().all()  # empty for second-order cones
    it = pd.read_csv(quick_run / "tables" / "iterations.csv")
    assert {"sphere_lin", "polyhedron"} <= set(it["case"])
    figs = {p.name for p in (quick_run / "figures").glob("*.png")}
    assert {"fig5_8_force_closure_grid.png", "fig5_16_sphere_epsilon.png",
            "fig5_14_15_sphere_alternation.png", "fig5_20_polyhedron_epsilon.png"} <= figs


@pytest.mark.slow
def test_sphere_alternation_table_recheck(quick_run: Path):
    """Every accepted iteration's grasp, rebuilt from its rows, has the exact epsilon the
    table states (recomputed with Q_w and torques about the sphere's centre)."""
    from cwslib.grasp.examples import SPHERE_Q_W

    t = pd.read_csv(quick_run / "tables" / "sphere_lin_contacts.csv")
    for _, g in t.groupby("iteration"):
        cs = [Contact(r[["px", "py", "pz"]].to_numpy(float),
                      r[["nx", "ny", "nz"]].to_numpy(float), r["mu"], int(r["num_edges"]),
                      tangent=r[["tx", "ty", "tz"]].to_numpy(float)) for _, r in g.iterrows()]
        P = g[["px", "py", "pz"]].to_numpy(float)
        np.testing.assert_allclose(np.linalg.norm(P, axis=1), 0.04, atol=1e-6)
        eps = float(epsilon_metric(cs, SPHERE_Q_W, reference_point=np.zeros(3)))
        assert eps == pytest.approx(g["exact_eps"].iloc[0], rel=1e-6)
        assert g["sos_eps"].iloc[0] <= eps * (1 + 1e-6)


def test_scaling_metrics_closed_form_and_missing_points(tmp_path: Path):
    from experiments.config import ConfigError
    from experiments.grasp_common import sweep_grid
    from experiments.grasp_scaling_metrics import (
        ScalingCollectConfig,
        collect_scaling,
        scaling_metrics,
    )

    rows = [{"sweep": "contacts", "num_contacts": n, "num_facets": 30, "seed": s,
             "success": True, "num_sdp": 10, "time_per_sdp_s": 0.05 * n + 0.01,
             "sdp_time_total_s": 10 * (0.05 * n + 0.01), "max_psd_size": 20, "num_psd": n}
            for n in range(3, 11) for s in range(2)]
    rows += [{"sweep": "facets", "num_contacts": 4, "num_facets": f, "seed": 0,
              "success": True, "num_sdp": 12, "time_per_sdp_s": 0.2 if f < 50 else 0.3,
              "sdp_time_total_s": 2.4, "max_psd_size": 20, "num_psd": 8}
             for f in range(10, 101, 10)]
    m = scaling_metrics(pd.DataFrame(rows))
    assert m["scaling.contacts_time_slope_s"] == pytest.approx(0.05)
    assert m["scaling.contacts_time_r2"] == pytest.approx(1.0)
    assert m["scaling.contacts_sdp_calls_ratio"] == pytest.approx(1.0)
    assert m["scaling.facets_time_ratio"] == pytest.approx(1.5)
    assert m["scaling.facets_psd_sizes_constant"] is True
    grid = sweep_grid("contacts")
    assert {c for c, _, _ in grid} == set(range(3, 11)) and {f for _, f, _ in grid} == {30}
    assert {f for _, f, _ in sweep_grid("facets")} == set(range(10, 101, 10))
    with pytest.raises(ConfigError, match="scaling.points_dir"):
        collect_scaling(ScalingCollectConfig(points_dir=str(tmp_path)))


@pytest.mark.slow
def test_scaling_job_writes_a_point(run_pipeline, tmp_path: Path):
    proc = run_pipeline("grasp_scaling", "num_contacts=3", "num_facets=10",
                        f"out_dir={tmp_path}", f"hydra.run.dir={tmp_path / 'hydra'}",
                        timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rec = json.loads((tmp_path / "single" / "c3_f10_s0.json").read_text())
    assert rec["success"] is True and rec["num_sdp"] >= 1 and rec["time_per_sdp_s"] > 0
    assert rec["epsilon"] > 0 and rec["num_psd"] >= 3
    bad = run_pipeline("grasp_scaling", "num_facets=11", f"out_dir={tmp_path}",
                       f"hydra.run.dir={tmp_path / 'hydra'}", timeout=300)
    assert bad.returncode == 2 and "num_facets" in bad.stderr


@pytest.mark.slow
def test_sweep_jobs_write_into_their_hydra_folder(run_pipeline, tmp_path: Path):
    """Without ``out_dir=`` a multirun job writes under its own Hydra job folder, never into
    ``results/``, and ``experiments.grasp`` finds the point there."""
    from experiments.grasp_scaling_metrics import find_point

    sweeps = tmp_path / "multirun"
    proc = run_pipeline("grasp_scaling", "--multirun", "num_contacts=3", "num_facets=10",
                        "hydra.launcher.n_jobs=1", f"hydra.sweep.dir={sweeps}", cwd=tmp_path,
                        timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    record = sweeps / "0" / "results" / "grasp_scaling" / "single" / "c3_f10_s0.json"
    assert json.loads(record.read_text())["num_contacts"] == 3
    assert not (tmp_path / "results").exists()
    assert find_point(tmp_path / "multirun", "single", 3, 10, 0) == record
    assert find_point(tmp_path, "single", 3, 10, 1) == tmp_path / "single" / "c3_f10_s1.json"


def test_negative_facet_candidates_is_named():
    from conftest import hydra_config, hydra_config_error

    from experiments.config import validate

    full = hydra_config("grasp")
    validate(full)
    assert full.optimization.binary_search_facet_candidates == 2
    err = hydra_config_error("grasp", "optimization.binary_search_facet_candidates=-1")
    assert "binary_search_facet_candidates" in err.key


@pytest.mark.parametrize("key,value", [("soc_trust_radius", "0"), ("soc_objective_weight", "-1"),
                                       ("soc_stall_iterations", "0"), ("soc_rtol", "-0.1"),
                                       ("soc_l0_refreshes", "-1")])
def test_bad_soc_step2_setting_is_named(key, value):
    from conftest import hydra_config_error

    err = hydra_config_error("grasp", f"optimization.{key}={value}")
    assert key in err.key
