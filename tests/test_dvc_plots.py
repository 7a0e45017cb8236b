"""The DVC plots declared in dvc.yaml resolve to committed tables (``dvc plots show --json``,
the offline variant of ``dvc plots diff``)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PLOTS = yaml.safe_load((ROOT / "dvc.yaml").read_text()).get("plots", [])


def _dvc() -> list[str]:
    exe = Path(sys.executable).with_name("dvc")
    return [str(exe)] if exe.exists() else [shutil.which("dvc") or "dvc"]


def test_plots_are_declared_for_knots_iterations_and_sweeps():
    names = {next(iter(p)) for p in PLOTS}
    assert {"walking_terrain_margin_per_knot", "grasp_epsilon_per_iteration",
            "grasp_scaling_time_per_sdp"} <= names
    for plot in PLOTS:
        (name, spec), = plot.items()
        for table, column in spec["y"].items():
            path = ROOT / table
            assert path.exists(), f"{name}: {table} is not committed"
            header = path.read_text().splitlines()[0].split(",")
            assert column in header and spec["x"] in header, f"{name}: {table} lacks a column"


@pytest.mark.skipif(not (ROOT / ".git").exists(), reason="needs the git checkout")
def test_dvc_plots_show_lists_every_declared_plot():
    proc = subprocess.run([*_dvc(), "plots", "show", "--json"], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)["data"]
    assert set(data) == {next(iter(p)) for p in PLOTS}
    assert all(data[name] for name in data)
