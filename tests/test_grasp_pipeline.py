"""The section-5.3 grasp pipeline end to end (quick profile), re-checked independently."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cwslib.contacts import Contact
from cwslib.grasp.quality import epsilon_metric

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    work = tmp_path_factory.mktemp("grasp")
    out = work / "results" / "grasp"
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.grasp", "profile=quick", f"out_dir={out}"],
        cwd=work, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


def test_grid_found_and_alternation_monotone(run_dir: Path):
    m = json.loads((run_dir / "metrics.json").read_text())
    for geom in ("sphere", "ellipsoid", "cylinder", "polyhedron"):
        for cone in ("lin", "soc"):
            assert m[f"force_closure.{geom}.{cone}.found"] is True
    assert m["sphere_lin.eps_final"] >= m["sphere_lin.eps_initial"]
    assert m["sphere_lin.eps_monotone"] is True
    assert m["polyhedron.eps_final"] >= m["polyhedron.eps_initial"]


def test_published_linearized_grasps_recheck(run_dir: Path):
    """Rebuild each linearized grasp from its table and recompute the exact epsilon."""
    for path in sorted((run_dir / "tables").glob("force_closure_*_lin_contacts.csv")):
        t = pd.read_csv(path)
        cs = [Contact(r[["px", "py", "pz"]].to_numpy(float), r[["nx", "ny", "nz"]].to_numpy(float),
                      r["mu"], int(r["num_edges"]), tangent=r[["tx", "ty", "tz"]].to_numpy(float))
              for _, r in t.iterrows()]
        eps = float(epsilon_metric(cs, reference_point=np.zeros(3)))
        assert eps > 0
        assert eps == pytest.approx(t["exact_eps"].iloc[0], rel=1e-6)
