"""The grasp figures (experiments/plots/grasp.py) redrawn from tables, and what the before/after
panels report."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest

from experiments.plots import grasp as gp

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "results" / "grasp" / "tables"


def _contacts(points, normals) -> pd.DataFrame:
    rows = zip(points, normals, strict=True)
    return pd.DataFrame([{"contact": i, "px": p[0], "py": p[1], "pz": p[2], "nx": n[0],
                          "ny": n[1], "nz": n[2]} for i, (p, n) in enumerate(rows)])


def test_contact_changes_reports_moves_and_facets():
    n = [(0, 0, 1), (1, 0, 0)]
    a = _contacts([(0, 0, 0), (0.01, 0, 0)], n)
    assert gp.contact_changes(a, a) == "no contact moved (all < 0.1 mm)"
    b = _contacts([(0.002, 0, 0), (0.01, 0, 0)], n)
    assert gp.contact_changes(a, b, tri=object()) == (
        "contacts moved 2.0, 0.0 mm; every contact stays on its initial facet")
    c = _contacts([(0.002, 0, 0), (0.01, 0, 0)], [(0, 0, 1), (0, 1, 0)])
    assert gp.contact_changes(a, c, tri=object()).endswith("1 contact(s) changed facet")


@pytest.mark.skipif(not (TABLES / "iterations.csv").exists(), reason="no committed grasp tables")
def test_plot_all_from_the_committed_tables(tmp_path: Path):
    shutil.copytree(TABLES, tmp_path / "tables")
    out = gp.plot_all(tmp_path / "tables", tmp_path / "figures")
    names = {p.stem for p in out}
    assert {"fig5_14_15_sphere_alternation", "fig5_16_sphere_epsilon",
            "fig5_18_19_polyhedron_binary_search", "fig5_20_polyhedron_epsilon"} <= names
    assert all(p.stat().st_size > 10_000 for p in out)
