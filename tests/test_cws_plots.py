"""The chapter-3 figures (experiments/plots/cws.py) redrawn from the committed tables."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from experiments.plots import cws as cp

TABLES = Path(__file__).resolve().parents[1] / "results" / "cws" / "tables"


def test_offset_label_names_the_component_and_unit():
    assert cp._offset_label(0) == r"$f_x - (\dot h - w_g)_x$ (N)"
    assert cp._offset_label(4) == r"$\tau_y - (\dot h - w_g)_y$ (Nm)"


@pytest.mark.skipif(not (TABLES / "fig3_5_slice.csv").exists(), reason="no committed tables")
def test_plot_all_from_the_committed_tables(tmp_path: Path):
    shutil.copytree(TABLES, tmp_path / "tables")
    out = cp.plot_all(tmp_path / "tables", tmp_path / "figures")
    assert [p.stem for p in out] == ["fig3_4_cws_slice_support_region", "fig3_5_cws_margin",
                                     "margins_by_set"]
    assert all(p.stat().st_size > 10_000 for p in out)
