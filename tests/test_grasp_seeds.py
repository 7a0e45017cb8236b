"""Per-seed runs of the grasp pipeline's sequential-SDP cases (issue 20): perturbed starts on
the surface, the records a multirun writes, and the distribution the claim rows are judged on."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cwslib.grasp.examples import diamond_polyhedron
from cwslib.grasp.quadrics import Sphere
from cwslib.grasp.starts import perturb_contacts
from experiments.config import ConfigError
from experiments.grasp_seeds_metrics import (
    SeedsConfig,
    collect_seeds,
    seed_grid,
    seed_point_path,
    seeds_metrics,
)

ROOT = Path(__file__).resolve().parents[1]


def test_perturbed_sphere_contacts_stay_on_the_sphere_with_inward_normals():
    sphere = Sphere(np.array([0.01, -0.02, 0.03]), 0.04)
    start = [sphere.contact(sphere.centre + 0.04 * np.array(d, float), 1.0, 4)
             for d in ([1, 0, 0], [0, 1, 0], [0, 0, -1])]
    moved = perturb_contacts(start, sphere, 0.002, np.random.default_rng(3))
    for a, b in zip(start, moved, strict=True):
        r = b.position - sphere.centre
        assert np.linalg.norm(r) == pytest.approx(0.04, abs=1e-12)
        np.testing.assert_allclose(b.normal, -r / 0.04, atol=1e-12)
        assert abs(b.tangent @ b.normal) < 1e-12
        # a 2 mm tangent step projected back onto a 4 cm sphere: the arc of atan(2 / 40)
        assert np.linalg.norm(b.position - a.position) == pytest.approx(
            2 * 0.04 * np.sin(np.arctan(0.002 / 0.04) / 2), rel=1e-9)
    again = perturb_contacts(start, sphere, 0.002, np.random.default_rng(3))
    for a, b in zip(moved, again, strict=True):
        np.testing.assert_array_equal(a.position, b.position)
    same = perturb_contacts(start, sphere, 0.0, np.random.default_rng(3))
    for a, b in zip(start, same, strict=True):
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_array_equal(a.tangent, b.tangent)


def test_perturbed_diamond_contacts_stay_in_the_admissible_region():
    diamond = diamond_polyhedron()
    pts = diamond.sample_surface(6, np.random.default_rng(0))
    start = [diamond.contact(p, 1.0, 4) for p in pts]
    moved = perturb_contacts(start, diamond, 0.004, np.random.default_rng(1))
    A, b = diamond.shrunk_hrep()
    for c in moved:
        assert diamond.distance_to_surface(c.position) < 1e-12
        assert np.all(A @ c.position <= b + 1e-9)
        k = diamond.facet_index(c.position)
        np.testing.assert_allclose(c.normal, -diamond.facet_normals[k], atol=1e-12)
    with pytest.raises(ValueError, match="distance"):
        perturb_contacts(start, diamond, -1.0, np.random.default_rng(0))


def _record(path: Path, case: str, seed: int, **values: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"case": case, "seed": seed, "env.cpu": "x",
                                "run.git_rev": "abc", **values}))


def test_seed_metrics_are_the_median_and_range_over_the_runs(tmp_path: Path):
    grid = [("polyhedron", s) for s in range(5)]
    ratios = [5.9, 1.2, 0.9, 3.0, 1.1]
    for s, r in enumerate(ratios):
        _record(seed_point_path(tmp_path, "polyhedron", s), "polyhedron", s,
                **{"polyhedron.eps_ratio_by_bmi": r, "polyhedron.facets_changed_by_bmi": s % 2,
                   "polyhedron.algorithm": "joint"})
    df = collect_seeds(SeedsConfig(points_dir=str(tmp_path)), grid)
    assert set(df["metric"]) == {"polyhedron.eps_ratio_by_bmi",
                                 "polyhedron.facets_changed_by_bmi", "run.git_rev"}
    m = seeds_metrics(df)
    assert m["seeds.polyhedron.runs"] == 5
    assert m["seeds.polyhedron.eps_ratio_by_bmi.median"] == 1.2
    assert m["seeds.polyhedron.eps_ratio_by_bmi.min"] == 0.9
    assert m["seeds.polyhedron.eps_ratio_by_bmi.max"] == 5.9
    # 2 of 5 runs change a facet: the median (the claim's value) says the rule fails
    assert m["seeds.polyhedron.facets_changed_by_bmi.median"] == 0.0
    assert not any(k.startswith("seeds.sphere_lin") for k in m)


def test_a_missing_seed_record_names_the_command(tmp_path: Path):
    with pytest.raises(ConfigError, match="experiments.grasp_seeds --multirun"):
        collect_seeds(SeedsConfig(points_dir=str(tmp_path)), [("polyhedron", 0)])


def test_the_seed_grid_has_five_runs_of_every_claim_case():
    grid = seed_grid()
    cases = {c for c, _ in grid}
    assert cases == {"force_closure", "sphere_lin", "sphere_lin_thesis", "polyhedron"}
    for case in cases:
        assert sorted(s for c, s in grid if c == case) == [0, 1, 2, 3, 4]


@pytest.mark.slow
def test_quick_seed_multirun_writes_one_record_per_job(tmp_path: Path):
    out = tmp_path / "seeds"
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.grasp_seeds", "--multirun", "profile=quick",
         "seeds.case=polyhedron", "seeds.seed=0,1", f"out_dir={out}",
         f"hydra.sweep.dir={tmp_path / 'sweep'}"],
        cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
        text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    recs = {s: json.loads(seed_point_path(out, "polyhedron", s).read_text()) for s in (0, 1)}
    assert recs[0]["start.max_move_m"] == 0.0 and recs[0]["start.draws"] == 1
    # seed 1 moves each contact by 5 % of the diamond's size (before the projection)
    assert 0 < recs[1]["start.max_move_m"] <= 0.05 * 0.07 + 1e-9
    assert recs[1]["start.eps"] > 0 and recs[1]["start.eps"] != recs[0]["start.eps"]
    for r in recs.values():
        assert r["env.cpu"] and r["run.git_rev"] and r["polyhedron.eps_ratio"] >= 1.0
    df = collect_seeds(SeedsConfig(points_dir=str(out)), [("polyhedron", 0), ("polyhedron", 1)])
    assert isinstance(df, pd.DataFrame) and df["seed"].nunique() == 2


def test_arm_seeds_are_collected_with_the_pipelines_own_run(tmp_path: Path):
    from experiments.grasp_arm_seeds import (
        ARM_SUMMARIZED,
        ArmSeedsConfig,
        arm_seed_grid,
        collect_arm_seeds,
    )

    assert arm_seed_grid() == [1, 2, 3, 4]  # with the pipeline's own run: 5
    for seed, h in ((1, 0.03), (2, 0.01)):
        path = tmp_path / f"s{seed}" / "metrics.json"
        path.parent.mkdir(parents=True)
        path.write_text(json.dumps({"contact_height_final_m": h, "stop_reason": "x",
                                    "env.cpu": "y"}))
    cfg = ArmSeedsConfig(points_dir=str(tmp_path))
    df = collect_arm_seeds(cfg, {"contact_height_final_m": 0.05}, 0, grid=[1, 2])
    assert sorted(df["seed"]) == [0, 1, 2] and set(df["metric"]) == {"contact_height_final_m"}
    m = seeds_metrics(df, ARM_SUMMARIZED)
    assert m["seeds.grasp_arm.runs"] == 3
    assert m["seeds.grasp_arm.contact_height_final_m.median"] == 0.03
    assert m["seeds.grasp_arm.contact_height_final_m.max"] == 0.05
    with pytest.raises(ConfigError, match="experiments.grasp_arm --multirun"):
        collect_arm_seeds(cfg, {}, 0, grid=[3])


@pytest.mark.slow
def test_quick_arm_seed_job_writes_its_own_folder(tmp_path: Path):
    out = tmp_path / "arm_seeds"
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.grasp_arm", "--multirun", "+sweep=seeds",
         "profile=quick", "seed=3", f"out_dir={out}", f"hydra.sweep.dir={tmp_path / 'sweep'}"],
        cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
        text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    m = json.loads((out / "s3" / "metrics.json").read_text())
    assert "run.overrides" in m and "seed=3" in m["run.overrides"]
    assert not any(k.startswith("seeds.") for k in m)  # a job collects nothing
    assert not (out / "metrics.json").exists()
