"""The Sec. 5.4 figures (experiments/plots/posture.py) drawn from tables only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from experiments.plots import posture as pp

HUMANOID = "fig5_25_humanoid_postures"
QUADRUPED = "fig5_26_quadruped_postures"
PUSH = "push_polar"
MIN_PNG_BYTES = 10_000


# ----------------------------------------------------------------------------- synthetic tables
def _box(x0, x1, y0, y1, z0, z1) -> np.ndarray:
    return np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)], float)


def _humanoid_skeleton(lean: float) -> list[tuple]:
    """Joint names, parent = 0-based row position (contact frames appended last)."""
    rows = [("pelvis", -1, 0.0, 0.0, 0.9), ("torso", 0, lean, 0.0, 1.3),
            ("head", 1, 1.2 * lean, 0.0, 1.6),
            ("l_hip", 0, 0.0, 0.1, 0.85), ("l_knee", 3, 0.05, 0.1, 0.45),
            ("l_ankle", 4, 0.0, 0.1, 0.08),
            ("r_hip", 0, 0.0, -0.1, 0.85), ("r_knee", 6, 0.05, -0.1, 0.45),
            ("r_ankle", 7, 0.0, -0.1, 0.08),
            ("l_shoulder", 1, lean, 0.22, 1.35), ("l_elbow", 9, lean + 0.25, 0.3, 1.15),
            ("l_hand", 10, 0.55, 0.35, 0.8),
            ("r_shoulder", 1, lean, -0.22, 1.35), ("r_elbow", 12, lean + 0.1, -0.4, 1.1),
            ("r_hand", 13, 0.1, -0.55, 1.0),
            ("l_foot_toe", 5, 0.12, 0.1, 0.0), ("r_foot_toe", 8, 0.12, -0.1, 0.0)]
    return rows


def _quadruped_skeleton(dx: float) -> list[tuple]:
    """Numeric joint ids (pinocchio style, universe = 0 absent, root parent -1)."""
    rows = [(1, -1, dx, 0.0, 0.25)]
    feet = {"lf": (0.2, 0.1), "rf": (0.2, -0.1), "lh": (-0.2, 0.1), "rh": (-0.2, -0.1)}
    j = 2
    for fx, fy in feet.values():
        rows += [(j, 1, dx + fx, fy, 0.25), (j + 1, j, dx + fx + 0.05, fy, 0.18),
                 (j + 2, j + 1, fx, fy, 0.1)]
        j += 3
    return rows


def _contacts(case: str) -> list[tuple]:
    if case == "humanoid":
        feet = [(sx, sy, 0.0, 0, 0, 1, 0.8, np.nan)
                for sx in (-0.05, 0.15) for sy in (0.05, 0.15, -0.05, -0.15)]
        return feet + [(0.55, 0.35, 0.8, 0, 0, 1, 0.5, 100.0),
                       (0.1, -0.6, 1.0, 0, 1, 0, 0.5, 80.0)]
    return [(fx, fy, 0.1, 0, 0, 1, 0.6, np.nan) for fx, fy in
            ((0.2, 0.1), (0.2, -0.1), (-0.2, 0.1), (-0.2, -0.1))]


def write_tables(tables: Path, cases: tuple[str, ...] = pp.CASES, push: bool = True) -> None:
    """Small tables with the columns the figures read (experiments/posture.py writes more)."""
    tables.mkdir(parents=True, exist_ok=True)
    for case in cases:
        skel, cont, sup, com = [], [], [], []
        for posture, shift in (("initial", 0.0), ("optimized", 0.05)):
            rows = (_humanoid_skeleton(0.1 - shift) if case == "humanoid"
                    else _quadruped_skeleton(shift))
            skel += [{"posture": posture, "joint": j, "parent": p, "x": x, "y": y, "z": z}
                     for j, p, x, y, z in rows]
            cont += [{"posture": posture, "contact": f"c{i}", "px": r[0], "py": r[1],
                      "pz": r[2], "nx": r[3], "ny": r[4], "nz": r[5], "mu": r[6],
                      "max_force": r[7]} for i, r in enumerate(_contacts(case))]
            poly = ([(-0.05, -0.15), (0.15, -0.15), (0.15, 0.15), (-0.05, 0.15)]
                    if case == "humanoid" else [(-0.2, -0.1), (0.2, -0.1), (0.2, 0.1), (-0.2, 0.1)])
            sup += [{"posture": posture, "vertex": i, "x": x, "y": y}
                    for i, (x, y) in enumerate(poly)]
            com.append({"posture": posture, "x": 0.08 - shift if case == "humanoid" else shift,
                        "y": 0.01, "z": 1.0 if case == "humanoid" else 0.25,
                        "margin_m": 0.02 + shift, "certified_eps_m": 0.015 + shift})
        if case == "humanoid":
            bodies = {"table": _box(0.45, 0.8, 0.2, 0.6, 0.75, 0.8),
                      "wall": np.array([[-0.1, -0.6, 0.7], [0.4, -0.6, 0.7],
                                        [0.4, -0.6, 1.3], [-0.1, -0.6, 1.3]])}
        else:
            bodies = {f"stone{i}": _box(fx - 0.04, fx + 0.04, fy - 0.04, fy + 0.04, 0.0, 0.1)
                      for i, (fx, fy) in enumerate(((0.2, 0.1), (0.2, -0.1), (-0.2, 0.1),
                                                    (-0.2, -0.1), (0.45, 0.1)))}
        terrain = [{"body": b, "vertex": i, "x": x, "y": y, "z": z}
                   for b, V in bodies.items() for i, (x, y, z) in enumerate(V)]
        for name, rows in (("skeleton", skel), ("contacts", cont), ("support", sup),
                           ("com", com), ("terrain", terrain)):
            pd.DataFrame(rows).to_csv(tables / f"{case}_{name}.csv", index=False)
    if push:
        rows = []
        for case in cases:
            for posture, scale in (("initial", 1.0), ("optimized", 1.6)):
                for d in range(0, 360, 30):
                    f = scale * (40 + 15 * np.cos(np.radians(d)))
                    rows.append({"case": case, "posture": posture, "direction_deg": d,
                                 "force_n": np.inf if (d == 90 and scale > 1) else f,
                                 "mode": "slip" if d % 60 else "tip"})
        pd.DataFrame(rows).to_csv(tables / "push.csv", index=False)


# ----------------------------------------------------------------------------- tests
def test_plot_all_writes_every_figure(tmp_path: Path):
    write_tables(tmp_path / "tables")
    out = pp.plot_all(tmp_path / "tables", tmp_path / "figures")
    assert [p.stem for p in out] == [HUMANOID, QUADRUPED, PUSH]
    for p in out:
        assert p.exists() and p.stat().st_size > MIN_PNG_BYTES, p


@pytest.mark.parametrize("cases, push, names", [
    (("humanoid",), True, [HUMANOID, PUSH]),
    (("quadruped",), False, [QUADRUPED]),
    ((), False, []),
])
def test_plot_all_skips_absent_cases(tmp_path: Path, cases, push, names):
    write_tables(tmp_path / "tables", cases, push)
    out = pp.plot_all(tmp_path / "tables", tmp_path / "figures")
    assert [p.stem for p in out] == names
    assert all(p.stat().st_size > MIN_PNG_BYTES for p in out)


def test_terrain_table_is_optional(tmp_path: Path):
    write_tables(tmp_path / "tables", ("quadruped",), push=False)
    (tmp_path / "tables" / "quadruped_terrain.csv").unlink()
    (out,) = pp.plot_all(tmp_path / "tables", tmp_path / "figures")
    assert out.stat().st_size > MIN_PNG_BYTES


def test_missing_required_table_skips_figure(tmp_path: Path):
    write_tables(tmp_path / "tables", ("humanoid",), push=False)
    (tmp_path / "tables" / "humanoid_support.csv").unlink()
    assert pp.plot_all(tmp_path / "tables", tmp_path / "figures") == []


def test_skeleton_segments_by_position_and_by_joint_id():
    by_name = pd.DataFrame(_humanoid_skeleton(0.0), columns=["joint", "parent", "x", "y", "z"])
    assert len(pp.skeleton_segments(by_name)) == len(by_name) - 1  # every row but the root
    by_id = pd.DataFrame(_quadruped_skeleton(0.0), columns=["joint", "parent", "x", "y", "z"])
    segs = pp.skeleton_segments(by_id)
    assert len(segs) == len(by_id) - 1
    np.testing.assert_allclose(segs[0], [[0.2, 0.1, 0.25], [0.0, 0.0, 0.25]])


def test_hull_faces_box_and_flat_patch():
    assert len(pp.hull_faces(_box(0, 1, 0, 1, 0, 1))) == 12  # triangulated cube
    (patch,) = pp.hull_faces(np.array([[0, 0, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0]], float))
    assert patch.shape == (4, 3)
    assert pp.hull_faces(np.zeros((2, 3))) == []


def test_module_entry_point(run_pipeline, tmp_path: Path):
    write_tables(tmp_path / "tables", ("quadruped",), push=False)
    r = run_pipeline("plots.posture", str(tmp_path))
    assert r.returncode == 0, r.stderr[-3000:]
    assert QUADRUPED in r.stdout
    assert (tmp_path / "figures" / f"{QUADRUPED}.png").exists()


# ----------------------------------------------------------------------------- meshes
def test_camera_projection_centres_the_target_and_maps_the_plane_in_metres():
    from experiments.plots.render import side_camera, view_camera

    lo, hi = np.array([-0.3, -0.2, 0.0]), np.array([0.3, 0.2, 0.4])
    cam = view_camera(lo, hi, 25.0, -60.0, width=400)
    np.testing.assert_allclose(cam.project(np.array([cam.target])), [[200.0, 200.0]])
    side = side_camera(lo, hi, "y")
    pts = np.array([[0.1, 0.0, 0.3], [-0.2, 0.0, 0.05]])  # on the target plane y = 0
    np.testing.assert_allclose(side.plane(pts), pts[:, [0, 2]], atol=1e-9)
    x0, x1, z0, z1 = side.extent()
    assert (x0, x1) == pytest.approx((-0.35, 0.35)) and (z0, z1) == pytest.approx((-0.05, 0.45))


def _solo_joints(tables: Path) -> None:
    pin = pytest.importorskip("pinocchio")
    from experiments.posture import joint_rows
    from experiments.view import robot_models

    model, _, _ = robot_models("solo12")
    rows = []
    for posture, dx in (("initial", 0.0), ("optimized", 0.05)):
        q = pin.neutral(model)
        q[:3] = [dx, 0.0, 0.3]
        rows += joint_rows(model, q, posture)
    pd.DataFrame(rows).to_csv(tables / "quadruped_joints.csv", index=False)
    pd.DataFrame([{"case": "quadruped", "robot": "solo12"}]).to_csv(tables / "cases.csv",
                                                                     index=False)


def test_robot_rendered_from_its_meshes(tmp_path: Path):
    pytest.importorskip("pybullet")
    from experiments.plots.render import configurations, robot_scene, robot_urdf, side_camera

    tables = tmp_path / "tables"
    write_tables(tables, ("quadruped",), push=False)
    _solo_joints(tables)
    q = configurations(pd.read_csv(tables / "quadruped_joints.csv"))["initial"]
    cam = side_camera(np.array([-0.4, -0.3, 0.0]), np.array([0.4, 0.3, 0.5]), "z")
    with robot_scene(robot_urdf("solo12"), None, (-1.0, 1.0, -1.0, 1.0)) as scene:
        empty = scene.render(cam)  # the robot at its URDF origin, half under the ground
        scene.set_configuration(q)
        image = scene.render(cam)
    assert image.shape == (cam.height, cam.width, 3)
    ground = np.array([237, 237, 237])
    robot = np.abs(image.astype(int) - ground).sum(axis=2) > 30
    assert 0.05 < robot.mean() < 0.5  # the body seen from above: 12 % of this view
    assert (image != empty).any()  # q moved the robot
    (out,) = pp.plot_all(tables, tmp_path / "figures")
    assert out.stat().st_size > MIN_PNG_BYTES
