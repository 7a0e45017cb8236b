"""The chapter-4 figures (experiments/plots/walking.py) drawn from tables only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from experiments.plots import walking as wp

FLAT = ["fig4_5_flat_com_xy", "fig4_6_flat_margin", "fig4_7_flat_com_xyz", "fig4_8_flat_cam"]
TERRAIN = ["fig4_9_terrain_course", "fig4_10a_terrain_zmp_margin",
           "fig4_10b_terrain_zmp_forces", "fig4_11_terrain_cws_margin",
           "fig4_12_terrain_cws_forces", "fig4_13_terrain_com_xy", "fig4_14_terrain_com_xyz",
           "fig4_15_terrain_com_3d", "fig4_16_terrain_cam"]
MIN_PNG_BYTES = 10_000


# ----------------------------------------------------------------------------- synthetic tables
def _feet(ground: str) -> pd.DataFrame:
    """Four footsteps; on the terrain the two middle ones are tilted 15 deg (pitch / roll)."""
    s, c = np.sin(np.radians(15)), np.cos(np.radians(15))
    tilt = ground == "terrain"
    rows = [("left", 0.0, 0.1, 0.0, (0, 0, 1)), ("right", 0.0, -0.1, 0.0, (0, 0, 1)),
            ("right", 0.3, -0.1, 0.2 * tilt, (-s, 0, c) if tilt else (0, 0, 1)),
            ("left", 0.3, 0.1, 0.2 * tilt, (0, s, c) if tilt else (0, 0, 1))]
    return pd.DataFrame([{"step": i, "side": side, "px": x, "py": y, "pz": z, "nx": n[0],
                          "ny": n[1], "nz": n[2], "half_length": 0.1, "half_width": 0.05,
                          "mu": 0.4 if tilt else 1.0}
                         for i, (side, x, y, z, n) in enumerate(rows)])


def _stance(k: int) -> list[int]:
    """Footsteps in contact at knot ``k`` (30 knots: double, single, double, single, double)."""
    return [0, 1] if k < 8 else [0] if k < 14 else [0, 2] if k < 18 else [2] if k < 24 else [2, 3]


def write_tables(tables: Path, grounds: tuple[str, ...] = ("flat", "terrain")) -> None:
    """Small tables with the columns of experiments/walking.py."""
    tables.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(7)
    n, dt = 30, 0.1
    t = dt * np.arange(n)
    for g in grounds:
        feet = _feet(g)
        feet.to_csv(tables / f"{g}_footsteps.csv", index=False)
        corners = wp.sole_corners(feet)
        rows = []
        for k in range(n):
            for j, (s, p) in enumerate((i, q) for i in _stance(k) for q in corners[i]):
                f = feet.iloc[s]
                rows.append([k, t[k], j, *p, f.nx, f.ny, f.nz, 1.0, 0.0, 0.0, f.mu, 4])
        contacts = pd.DataFrame(rows, columns="knot,t,contact,px,py,pz,nx,ny,nz,tx,ty,tz,mu,"
                                              "num_edges".split(","))
        contacts.to_csv(tables / f"{g}_contacts.csv", index=False)
        for p in wp.PLANNERS:
            cols = {"knot": np.arange(n), "t": t}
            for name in ("com", "comd", "comdd", "kO", "kOd", "pw"):
                for ax in "xyz":
                    cols[f"{name}_{ax}"] = 0.01 * rng.standard_normal(n)
            cols["com_x"] = np.linspace(0.0, 0.3, n)
            cols["com_y"] = 0.05 * np.sin(t)
            cols["com_z"] = 0.88 + 0.02 * np.sin(t)
            margin = 40 + 20 * np.cos(t)
            if g == "terrain" and p == "zmp":
                margin[[10, 20]] = [-5.0, -30.0]
            cols["margin"] = margin
            cols["friction_violation"] = np.where(margin < -10, 3.0, 0.0)
            cols["normalized_cam"] = 0.0 if p == "zmp" else np.abs(0.05 * np.sin(2 * t))
            pd.DataFrame(cols).to_csv(tables / f"{g}_{p}.csv", index=False)
            worst = int(np.argmin(margin))
            at = contacts[contacts["knot"] == worst]
            f = np.tile([5.0, 2.0, 200.0], (len(at), 1))
            if p == "zmp":
                f[0] = [0.0, 0.0, -10.0]  # a pulling force: outside its cone
            wf = at[["knot", "t", "contact", "px", "py", "pz", "nx", "ny", "nz", "mu"]].copy()
            wf[["fx", "fy", "fz"]] = f
            wf.to_csv(tables / f"{g}_{p}_worst_forces.csv", index=False)
        if g == "terrain":
            pd.DataFrame({"x": [0.3, 0.3], "y": [-0.1, 0.1], "z": [0.2, 0.2], "roll": [0.0, 0.0],
                          "pitch": [-np.radians(15)] * 2, "yaw": [0.0, np.pi / 2],
                          "sx": [0.39] * 2, "sy": [0.39] * 2, "sz": [0.146] * 2}
                         ).to_csv(tables / "terrain_blocks.csv", index=False)
    pd.DataFrame({"ground": [g for g in grounds for _ in wp.PLANNERS],
                  "planner": list(wp.PLANNERS) * len(grounds)}
                 ).to_csv(tables / "cases.csv", index=False)


def _assert_pngs(paths: list[Path], figures: Path, names: list[str]) -> None:
    assert [p.name for p in paths] == [f"{n}.png" for n in names]
    assert sorted(p.name for p in figures.glob("*.png")) == sorted(f"{n}.png" for n in names)
    for p in paths:
        assert p.stat().st_size > MIN_PNG_BYTES, p


# ----------------------------------------------------------------------------- plot_all
def test_plot_all_writes_every_figure(tmp_path: Path):
    write_tables(tmp_path / "tables")
    paths = wp.plot_all(tmp_path / "tables", tmp_path / "figures")
    _assert_pngs(paths, tmp_path / "figures", FLAT + TERRAIN)


@pytest.mark.parametrize(("grounds", "names"), [(("flat",), FLAT), (("terrain",), TERRAIN)])
def test_plot_all_skips_absent_grounds(tmp_path: Path, grounds, names):
    write_tables(tmp_path / "tables", grounds)
    paths = wp.plot_all(tmp_path / "tables", tmp_path / "figures")
    _assert_pngs(paths, tmp_path / "figures", names)


def test_plot_all_skips_a_figure_with_a_missing_table(tmp_path: Path):
    write_tables(tmp_path / "tables", ("terrain",))
    (tmp_path / "tables" / "terrain_zmp_worst_forces.csv").unlink()
    (tmp_path / "tables" / "terrain_blocks.csv").unlink()  # optional: scenes without blocks
    paths = wp.plot_all(tmp_path / "tables", tmp_path / "figures")
    _assert_pngs(paths, tmp_path / "figures",
                 [n for n in TERRAIN if n != "fig4_10b_terrain_zmp_forces"])


def test_empty_tables_folder_draws_nothing(tmp_path: Path):
    (tmp_path / "tables").mkdir()
    assert wp.plot_all(tmp_path / "tables", tmp_path / "figures") == []


def test_module_entry_point_redraws_from_tables(run_pipeline, tmp_path: Path):
    write_tables(tmp_path / "results" / "walking" / "tables", ("flat",))
    proc = run_pipeline("plots.walking", str(tmp_path / "results" / "walking"), cwd=tmp_path,
                        timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert len(proc.stdout.split()) == len(FLAT)
    for n in FLAT:
        assert (tmp_path / "results" / "walking" / "figures" / f"{n}.png").exists()


# ----------------------------------------------------------------------------- geometry
def test_double_support_intervals():
    rows = [[k, 0.1 * k, j] for k in range(30) for j in range(4 * len(_stance(k)))]
    contacts = pd.DataFrame(rows, columns=["knot", "t", "contact"])
    spans = wp.double_support_intervals(contacts)
    assert np.allclose(spans, [(0.0, 0.75), (1.35, 1.75), (2.35, 2.9)])


def test_sole_corners_follow_the_surface():
    feet = _feet("terrain")
    corners = wp.sole_corners(feet)
    n = feet[["nx", "ny", "nz"]].to_numpy()
    centre = feet[["px", "py", "pz"]].to_numpy()
    assert np.allclose(corners.mean(axis=1), centre)
    assert np.allclose(np.einsum("kij,kj->ki", corners - centre[:, None], n), 0.0)
    edge_x = corners[:, 0] - corners[:, 1]  # along the sole's x axis: 2 half_length
    assert np.allclose(np.linalg.norm(edge_x, axis=1), 0.2)
    assert np.allclose(edge_x[:, 1], 0.0)  # world x projected on the surface: no y part


def test_block_top_face_is_centred_and_tilted():
    b = pd.Series({"x": 0.4, "y": -0.4, "z": 0.2, "roll": 0.0, "pitch": -np.radians(15),
                   "yaw": -np.pi / 2, "sx": 0.39, "sy": 0.39, "sz": 0.146})
    faces = wp.block_faces(b)
    top = faces[-1]
    assert np.allclose(top.mean(axis=0), [0.4, -0.4, 0.2])
    normal = np.cross(top[1] - top[0], top[2] - top[1])
    normal *= np.sign(normal[2]) / np.linalg.norm(normal)
    s, c = np.sin(np.radians(15)), np.cos(np.radians(15))
    assert np.allclose(normal, [0.0, s, c], atol=1e-12)  # the footstep normal on that block
    assert np.allclose(faces[-2].mean(axis=0), [0.4, -0.4, 0.2] - 0.146 * normal)


def test_zmp_height_overshoot_finds_the_peak_and_the_level_after_it():
    t = np.linspace(0.0, 10.0, 101)
    z = np.where(t < 5, 1.0 + 0.08 * t, np.maximum(1.2, 1.4 - 0.1 * (t - 5)))
    tp, zmax, settled = wp.zmp_height_overshoot(pd.DataFrame({"t": t, "com_z": z}))
    assert (tp, zmax) == (t[50], z[50])
    assert settled == pytest.approx(1.2)


def test_friction_cone_half_angle():
    p, n = np.array([0.1, 0.2, 0.3]), np.array([0.0, 0.6, 0.8])
    tri = wp.friction_cone_faces(p, n, 0.4, height=0.1, sides=8)
    assert tri.shape == (8, 3, 3)
    axis = tri[:, 1] - p
    cos = axis @ n / np.linalg.norm(axis, axis=1)
    assert np.allclose(cos, 1.0 / np.sqrt(1.0 + 0.4**2))


# ----------------------------------------------------------------------------- pipeline
@pytest.mark.slow
def test_quick_pipeline_writes_every_figure(run_pipeline, tmp_path: Path):
    out = tmp_path / "results" / "walking"
    proc = run_pipeline("walking", "profile=quick", f"out_dir={out}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for n in FLAT + TERRAIN:
        assert (out / "figures" / f"{n}.png").stat().st_size > MIN_PNG_BYTES, n
    # the sole rectangles drawn from the footsteps table are the planner's contact corners
    for g in ("flat", "terrain"):
        corners = wp.sole_corners(pd.read_csv(out / "tables" / f"{g}_footsteps.csv"))
        contacts = pd.read_csv(out / "tables" / f"{g}_contacts.csv")
        d = np.linalg.norm(contacts[["px", "py", "pz"]].to_numpy()[:, None]
                           - corners.reshape(-1, 3)[None], axis=2)
        assert d.min(axis=1).max() < 1e-6
