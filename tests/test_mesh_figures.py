"""The mesh-rendered walls (Fig. 5-28) and arm-grasp (Fig. 5-21/5-22) figures, redrawn from the
committed tables (no solve), and their helpers."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("pybullet")
pytest.importorskip("pinocchio")

from experiments.plots import grasp_arm, walls  # noqa: E402
from experiments.plots.mesh_panels import box_terrain  # noqa: E402

RESULTS = Path(__file__).resolve().parents[1] / "results"


def _copy(pipeline: str, tmp_path: Path) -> tuple[Path, Path]:
    src = RESULTS / pipeline / "tables"
    if not src.is_dir():
        pytest.skip(f"no committed tables for {pipeline}")
    shutil.copytree(src, tmp_path / "tables")
    (tmp_path / "figures").mkdir()
    return tmp_path / "tables", tmp_path / "figures"


def test_box_terrain_corners():
    boxes = pd.DataFrame([{"body": "w", "xmin": 0, "ymin": 1, "zmin": 2, "xmax": 3, "ymax": 4,
                           "zmax": 5}])
    t = box_terrain(boxes)
    assert len(t) == 8 and set(t["x"]) == {0, 3} and set(t["z"]) == {2, 5}


def test_walls_figures_from_committed_tables(tmp_path):
    tables, figures = _copy("walls", tmp_path)
    out = walls.plot_all(tables, figures)
    expected = {"fig5_27_margin.png", "fig5_28_postures.png", "com_cam.png"}
    if (tables / "dynamic_replay.csv").exists():
        expected.add("dynamic_replay_com.png")
    if (tables / "torques_optimized.csv").exists():
        expected.add("torques.png")
    assert {p.name for p in out} == expected
    from PIL import Image

    img = np.asarray(Image.open(figures / "fig5_28_postures.png").convert("RGB")).astype(int)
    dark = np.mean(img.sum(axis=-1) < 150)  # TALOS' black links are drawn
    assert dark > 0.02


def test_grasp_arm_figures_from_committed_tables(tmp_path):
    tables, figures = _copy("grasp_arm", tmp_path)
    out = grasp_arm.plot_all(tables, figures)
    assert {p.name for p in out} == {"fig5_21.png", "fig5_22.png", "fig5_23.png"}
    # the committed run keeps the link spheres out (iterations.csv has clearance_m) and
    # pybullet finds no link deeper than 1 mm (no "object" rows in penetration.csv)
    note = grasp_arm._penetration_note(tables, "final")
    assert note.startswith("Collision avoidance") and "no link deeper than 1 mm" in note
    # a run without the cuts whose final grasp puts a link inside: the note names it
    its = pd.read_csv(tables / "iterations.csv").drop(columns="clearance_m")
    its.to_csv(tables / "iterations.csv", index=False)
    pen = pd.read_csv(tables / "penetration.csv")
    extra = pd.DataFrame([{"posture": "final", "kind": "object",
                           "pair": "hand:link_2.0_0", "depth_m": 0.0117}])
    pd.concat([pen, extra]).to_csv(tables / "penetration.csv", index=False)
    note = grasp_arm._penetration_note(tables, "final")
    assert "no collision avoidance" in note and "link_2.0_0 11.7 mm" in note
    assert "no link deeper than 1 mm" in grasp_arm._penetration_note(tables, "initial")
