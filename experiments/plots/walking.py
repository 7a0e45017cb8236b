"""Figures of the chapter-4 pipeline (thesis Sec. 4.3, Fig. 4-5 to 4-16), drawn from its tables.

``python -m experiments.plots.walking [results/walking]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving. A figure whose tables are absent (its ground was not
selected in the config) is skipped.

Tables read (written by :mod:`experiments.walking`): ``<ground>_<planner>.csv`` (per knot),
``<ground>_contacts.csv`` (active sole corners per knot), ``<ground>_footsteps.csv``,
``terrain_blocks.csv`` and ``<ground>_<planner>_worst_forces.csv``.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from experiments.plots.common import draw_available, redraw_main, save_figure  # noqa: E402
from experiments.plots.walking_scene import (  # noqa: E402
    SIDE_COLOR,
    TOP_FACE,
    block_faces,
    equal_3d,
    force_title,
    forces_3d,
    friction_cone_faces,
    scene_axes,
    sole_corners,
    terrain_scene,
    xyz,
)

__all__ = [
    "PLANNERS",
    "FIGURES",
    "double_support_intervals",
    "sole_corners",
    "block_faces",
    "friction_cone_faces",
    "plot_fig4_5",
    "plot_fig4_6",
    "plot_fig4_7",
    "plot_fig4_8",
    "plot_fig4_9",
    "plot_fig4_10a",
    "plot_fig4_10b",
    "plot_fig4_11",
    "plot_fig4_12",
    "plot_fig4_13",
    "plot_fig4_14",
    "plot_fig4_15",
    "plot_fig4_16",
    "plot_cam_sweep",
    "plot_all",
    "zmp_height_overshoot",
    "HUMAN_CAM",
]

log = logging.getLogger(__name__)

PLANNERS = ("cws_polytope", "cws_ellipsoid", "zmp")
_CWS = PLANNERS[:2]
_STYLE = {
    "cws_polytope": {"color": "tab:blue", "label": "CWS planner, polytope CoM region"},
    "cws_ellipsoid": {"color": "tab:orange", "label": "CWS planner, ellipsoidal CoM region"},
    "zmp": {"color": "0.3", "ls": "--", "label": "ZMP planner"},
}
_DOUBLE_SUPPORT_CONTACTS = 8  # four sole corners per foot, both feet down
_MARGIN_LABEL = r"CWS margin $\epsilon$ (N)"
_CAM_LABEL = r"normalized CAM $\|k_G\| / (M V H)$"
#: Human walking, each axis of the normalized CAM (Popovic, Hofmann & Herr, ICRA 2004).
HUMAN_CAM = 0.02
_HUMAN_LABEL = (r"human walking: $|k_G| / (M V H) < 0.02$ per axis (Popovic, Hofmann & Herr, "
                "ICRA 2004;\nsame normalization as Herr & Popovic 2008, the thesis's Fig. 4-3); "
                "our curves are the Euclidean norm, at least each axis")
_DPI = 120


# ----------------------------------------------------------------------------- tables
def _csv(tables: Path, name: str) -> pd.DataFrame:
    return pd.read_csv(tables / f"{name}.csv")


def _plans(tables: Path, ground: str, planners: tuple[str, ...] = PLANNERS
           ) -> dict[str, pd.DataFrame]:
    return {p: _csv(tables, f"{ground}_{p}") for p in planners}


def _optional(tables: Path, name: str) -> pd.DataFrame | None:
    path = tables / f"{name}.csv"
    return pd.read_csv(path) if path.exists() else None


def double_support_intervals(contacts: pd.DataFrame) -> list[tuple[float, float]]:
    """Time spans of the double-support phases.

    Parameters
    ----------
    contacts : DataFrame
        ``<ground>_contacts.csv``: one row per active contact per knot.

    Returns
    -------
    list of (float, float)
        ``(start, end)`` in seconds of each run of consecutive knots with 8 active contacts,
        widened by half a knot spacing on each side (clipped to the walk).
    """
    per_knot = contacts.groupby("knot").agg(t=("t", "first"), n=("contact", "size"))
    t = per_knot["t"].to_numpy(float)
    ds = (per_knot["n"] == _DOUBLE_SUPPORT_CONTACTS).to_numpy().astype(int)
    if len(t) == 0:
        return []
    half = 0.5 * float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], ds, [0]])))
    return [(max(t[a] - half, t[0]), min(t[b - 1] + half, t[-1]))
            for a, b in zip(edges[::2], edges[1::2], strict=True)]


# ----------------------------------------------------------------------------- drawing
def _save(fig: plt.Figure, figures: Path, name: str) -> Path:
    return save_figure(fig, figures, name, _DPI)


def _legend_below(fig: plt.Figure, ax: plt.Axes, ncol: int = 4) -> None:
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=ncol,
               fontsize=8)


def _shade_double_support(ax: plt.Axes, contacts: pd.DataFrame) -> None:
    for i, (a, b) in enumerate(double_support_intervals(contacts)):
        ax.axvspan(a, b, color="0.88", lw=0, zorder=0, label="double support" if i == 0 else None)


def _footsteps_xy(ax: plt.Axes, footsteps: pd.DataFrame) -> None:
    seen = set()
    for side, corners in zip(footsteps["side"], sole_corners(footsteps), strict=True):
        c = SIDE_COLOR.get(side, "0.5")
        ax.add_patch(Polygon(corners[:, :2], closed=True, fc=c, ec=c, alpha=0.25, lw=1.2,
                             label=None if side in seen else f"{side} footstep"))
        seen.add(side)


def _blocks_xy(ax: plt.Axes, blocks: pd.DataFrame | None) -> None:
    for i, (_, b) in enumerate(() if blocks is None else blocks.iterrows()):
        top = block_faces(b)[TOP_FACE]
        ax.add_patch(Polygon(top[:, :2], closed=True, fc="0.93", ec="0.6", lw=0.6, zorder=0,
                             label="cinderblock (top face)" if i == 0 else None))


def _lines_over_time(ax: plt.Axes, plans: dict[str, pd.DataFrame], column: str) -> None:
    for p, df in plans.items():
        ax.plot(df["t"], df[column], lw=1.3, **_STYLE[p])


def _margin_axes(ax: plt.Axes, plans: dict[str, pd.DataFrame], contacts: pd.DataFrame) -> None:
    _shade_double_support(ax, contacts)
    for p, df in plans.items():
        style = dict(_STYLE[p], label=f"{_STYLE[p]['label']} (min {df['margin'].min():.1f})")
        ax.plot(df["t"], df["margin"], lw=1.3, **style)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xlabel="t (s)", ylabel=_MARGIN_LABEL)


# ----------------------------------------------------------------------------- flat ground
def plot_fig4_5(tables: Path, figures: Path) -> Path:
    """Fig. 4-5: flat-ground CoM horizontal path, CWS (both regions) vs ZMP, with footsteps."""
    plans = _plans(tables, "flat")
    fig, ax = plt.subplots(figsize=(12, 4), layout="constrained")
    _footsteps_xy(ax, _csv(tables, "flat_footsteps"))
    for p, df in plans.items():
        ax.plot(df["com_x"], df["com_y"], lw=1.4, **_STYLE[p])
    ax.autoscale_view()
    ax.set(xlabel="x (m)", ylabel="y (m)",
           title="Fig. 4-5: CoM horizontal trajectory, flat ground walking")
    _legend_below(fig, ax, ncol=5)
    return _save(fig, figures, "fig4_5_flat_com_xy")


def plot_fig4_6(tables: Path, figures: Path) -> Path:
    """Fig. 4-6: flat-ground CWS margin over time; double support shaded (the spikes)."""
    fig, ax = plt.subplots(figsize=(11, 4.2), layout="constrained")
    _margin_axes(ax, _plans(tables, "flat"), _csv(tables, "flat_contacts"))
    ax.set_title("Fig. 4-6: contact wrench set margin, flat ground walking "
                 "(ZMP plan scored for reference)")
    _legend_below(fig, ax)
    return _save(fig, figures, "fig4_6_flat_margin")


def _com_xyz(axes, plans: dict[str, pd.DataFrame]) -> None:
    for ax, c in zip(axes, "xyz", strict=True):
        _lines_over_time(ax, plans, f"com_{c}")
        ax.set_ylabel(f"CoM {c} (m)")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")


def plot_fig4_7(tables: Path, figures: Path) -> Path:
    """Fig. 4-7: flat-ground CoM x, y, z over time, CWS vs ZMP."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True, layout="constrained")
    _com_xyz(axes, _plans(tables, "flat"))
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 4-7: CoM trajectory for flat ground walking")
    return _save(fig, figures, "fig4_7_flat_com_xyz")


def _human_band(ax: plt.Axes, top: float) -> None:
    """The human range ``+-HUMAN_CAM`` of the cited study, shaded; y from below the band to
    ``top`` (the largest value drawn)."""
    ax.axhspan(-HUMAN_CAM, HUMAN_CAM, color="tab:green", alpha=0.18, lw=0, zorder=0.5,
               label=_HUMAN_LABEL)
    for y in (-HUMAN_CAM, HUMAN_CAM):
        ax.axhline(y, color="tab:green", lw=0.8, ls="--", zorder=0.6)
    ax.set_ylim(-1.25 * HUMAN_CAM, 1.05 * max(top, HUMAN_CAM))


def _speed_text(tables: Path, ground: str) -> str:
    """`` = 0.198 m/s`` (the V of the CWS plans' normalization, ``cases.csv``), or ``""``
    when the table predates that column."""
    path = tables / "cases.csv"
    if not path.exists():
        return ""
    cases = pd.read_csv(path)
    if "walk_speed_mps" not in cases:
        return ""
    v = cases[(cases["ground"] == ground) & cases["planner"].isin(_CWS)]["walk_speed_mps"]
    return f" = {v.mean():.3f} m/s" if len(v) else ""


def plot_fig4_8(tables: Path, figures: Path) -> Path:
    """Fig. 4-8: flat-ground normalized centroidal angular momentum (CWS plans), with the
    human band (:data:`HUMAN_CAM`)."""
    fig, ax = plt.subplots(figsize=(10, 4.6), layout="constrained")
    plans = _plans(tables, "flat", _CWS)
    _shade_double_support(ax, _csv(tables, "flat_contacts"))
    _human_band(ax, max(float(df["normalized_cam"].max()) for df in plans.values()))
    _lines_over_time(ax, plans, "normalized_cam")
    ax.set(xlabel="t (s)", ylabel=_CAM_LABEL,
           title="Fig. 4-8: normalized centroidal angular momentum, flat ground\n"
                 f"(M robot mass, V mean walking speed{_speed_text(tables, 'flat')}, "
                 "H CoM height)")
    _legend_below(fig, ax, ncol=2)
    return _save(fig, figures, "fig4_8_flat_cam")


# ----------------------------------------------------------------------------- terrain
def plot_fig4_9(tables: Path, figures: Path) -> Path:
    """Fig. 4-9: the tilted cinderblocks, footsteps and friction cones at the sole corners."""
    fig, ax = scene_axes((13, 5.5))
    pts = terrain_scene(ax, _csv(tables, "terrain_footsteps"),
                         _optional(tables, "terrain_blocks"), _csv(tables, "terrain_contacts"))
    equal_3d(ax, pts, zoom=None)
    ax.view_init(elev=32, azim=-62)
    handles = [plt.Rectangle((0, 0), 1, 1, fc=c, alpha=0.8) for c in SIDE_COLOR.values()]
    handles += [plt.Rectangle((0, 0), 1, 1, fc="tab:blue", alpha=0.3),
                plt.Rectangle((0, 0), 1, 1, fc="#d9cbb0")]
    fig.legend(handles, ["left footstep", "right footstep", "friction cone at a sole corner",
                         "cinderblock"], fontsize=8, loc="lower center", ncol=4)
    fig.suptitle("Fig. 4-9: tilted cinderblock terrain with the given footsteps")
    return _save(fig, figures, "fig4_9_terrain_course")


def plot_fig4_10a(tables: Path, figures: Path) -> Path:
    """Fig. 4-10a: the ZMP plan's CWS margin on the terrain; negative knots marked."""
    zmp = _csv(tables, "terrain_zmp")
    fig, ax = plt.subplots(figsize=(11, 4.2), layout="constrained")
    _margin_axes(ax, {"zmp": zmp}, _csv(tables, "terrain_contacts"))
    neg = zmp[zmp["margin"] < 0]
    ax.plot(neg["t"], neg["margin"], "rx", ms=6, label=f"negative margin ({len(neg)} knots)")
    slip = zmp[zmp["friction_violation"] > 0]
    ax.plot(slip["t"], slip["margin"], "o", mfc="none", mec="k", ms=8,
            label=f"no forces in the true (circular) cones ({len(slip)} knots)")
    worst = zmp.loc[zmp["margin"].idxmin()]
    ax.annotate(f"worst knot {int(worst['knot'])}\n(Fig. 4-10b)", (worst["t"], worst["margin"]),
                xytext=(12, -4), textcoords="offset points", fontsize=8)
    ax.set_title("Fig. 4-10a: CWS margin of the ZMP planner's motion on the terrain course")
    _legend_below(fig, ax)
    return _save(fig, figures, "fig4_10a_terrain_zmp_margin")


def plot_fig4_10b(tables: Path, figures: Path) -> Path:
    """Fig. 4-10b: friction cones and contact forces at the ZMP plan's worst knot."""
    forces = _csv(tables, "terrain_zmp_worst_forces")
    fig = plt.figure(figsize=(8, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    pts = forces_3d(ax, forces, _optional(tables, "terrain_footsteps"),
                     _optional(tables, "terrain_contacts"))
    equal_3d(ax, pts, pad=0.02)
    ax.set_title("Fig. 4-10b: friction cones and contact forces, ZMP planner,\n"
                 + force_title(forces), fontsize=10)
    return _save(fig, figures, "fig4_10b_terrain_zmp_forces")


def plot_fig4_11(tables: Path, figures: Path) -> Path:
    """Fig. 4-11: CWS margin on the terrain for both CWS plans (always positive)."""
    fig, ax = plt.subplots(figsize=(11, 4.2), layout="constrained")
    _margin_axes(ax, _plans(tables, "terrain", _CWS), _csv(tables, "terrain_contacts"))
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.set_title("Fig. 4-11: contact wrench set margin on the terrain course (CWS planners)")
    _legend_below(fig, ax, ncol=3)
    return _save(fig, figures, "fig4_11_terrain_cws_margin")


def plot_fig4_12(tables: Path, figures: Path) -> Path:
    """Fig. 4-12: friction cones and contact forces for both CWS plans.

    Drawn at the ZMP plan's worst knot (the thesis's same time sample) when the pipeline
    wrote ``terrain_<planner>_forces_at_zmp_worst.csv``, else at the plan's own worst knot;
    the title says which.
    """
    ref = _optional(tables, "terrain_zmp_worst_forces")
    footsteps = _optional(tables, "terrain_footsteps")
    contacts = _optional(tables, "terrain_contacts")
    fig = plt.figure(figsize=(15, 7), layout="constrained")
    for i, (p, tag) in enumerate(zip(_CWS, "ab", strict=True)):
        forces = _optional(tables, f"terrain_{p}_forces_at_zmp_worst")
        if forces is None:
            forces = _csv(tables, f"terrain_{p}_worst_forces")
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        equal_3d(ax, forces_3d(ax, forces, footsteps, contacts), pad=0.02)
        ax.set_title(f"({tag}) {_STYLE[p]['label']},\n{force_title(forces, ref)}", fontsize=10)
    fig.suptitle("Fig. 4-12: friction cones (blue) and contact forces (red arrows) on the "
                 "terrain course")
    return _save(fig, figures, "fig4_12_terrain_cws_forces")


def plot_fig4_13(tables: Path, figures: Path) -> Path:
    """Fig. 4-13: horizontal CoM paths on the terrain (three planners) with footsteps."""
    fig, ax = plt.subplots(figsize=(12, 4.2), layout="constrained")
    _blocks_xy(ax, _optional(tables, "terrain_blocks"))
    _footsteps_xy(ax, _csv(tables, "terrain_footsteps"))
    for p, df in _plans(tables, "terrain").items():
        ax.plot(df["com_x"], df["com_y"], lw=1.4, **_STYLE[p])
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="y (m)",
           title="Fig. 4-13: horizontal CoM trajectories on the terrain course "
                 "(footsteps projected)")
    _legend_below(fig, ax, ncol=3)
    return _save(fig, figures, "fig4_13_terrain_com_xy")


def zmp_height_overshoot(zmp: pd.DataFrame) -> tuple[float, float, float]:
    """``(t, z_max, z_settled)``: the ZMP plan's highest CoM point and the height at which it
    next settles (the first knot after the peak whose step is below 0.1 mm)."""
    z, t = zmp["com_z"].to_numpy(float), zmp["t"].to_numpy(float)
    k = int(np.argmax(z))
    flat = np.flatnonzero(np.abs(np.diff(z[k:])) < 1e-4)
    settled = float(z[k + flat[0]]) if flat.size else float(z[-1])
    return float(t[k]), float(z[k]), settled


def _note_overshoot(ax: plt.Axes, zmp: pd.DataFrame, cws: pd.DataFrame) -> None:
    """Annotate the ZMP baseline's CoM-height overshoot on a z panel."""
    t, zmax, settled = zmp_height_overshoot(zmp)
    z_cws = float(np.interp(t, cws["t"], cws["com_z"]))
    ax.annotate(f"ZMP baseline overshoot: CoM z {zmax:.3f} m at t = {t:.1f} s,\n"
                f"+{zmax - settled:.2f} m over the {settled:.3f} m it settles at,\n"
                f"+{zmax - z_cws:.2f} m over this CWS plan (the ZMP plan's height\n"
                "tracks the nominal profile: mean sole height + H)",
                (t, zmax), xytext=(0.02, 0.97), textcoords="axes fraction", va="top",
                fontsize=7, arrowprops={"arrowstyle": "->", "color": "0.3", "lw": 0.8})


def plot_fig4_14(tables: Path, figures: Path) -> Path:
    """Fig. 4-14: terrain CoM x, y, z over time; (a) polytope, (b) ellipsoid, each with ZMP."""
    plans = _plans(tables, "terrain")
    fig, axes = plt.subplots(3, 2, figsize=(13, 7.5), sharex=True, sharey="row",
                             layout="constrained")
    for j, (p, tag) in enumerate(zip(_CWS, "ab", strict=True)):
        _com_xyz(axes[:, j], {p: plans[p], "zmp": plans["zmp"]})
        axes[0, j].set_title(f"({tag}) {_STYLE[p]['label']}")
        axes[0, j].legend(fontsize=8)
        _note_overshoot(axes[2, j], plans["zmp"], plans[p])
    fig.suptitle("Fig. 4-14: CoM trajectory in x, y, z on the terrain course")
    return _save(fig, figures, "fig4_14_terrain_com_xyz")


def plot_fig4_15(tables: Path, figures: Path) -> Path:
    """Fig. 4-15: the terrain course with the three CoM trajectories."""
    fig, ax = scene_axes((13, 6))
    pts = [terrain_scene(ax, _csv(tables, "terrain_footsteps"),
                          _optional(tables, "terrain_blocks"))]
    for p, df in _plans(tables, "terrain").items():
        com = xyz(df, "com_")
        ax.plot(*com.T, lw=2.0, zorder=5, **_STYLE[p])
        pts.append(com)
    equal_3d(ax, np.concatenate(pts), zoom=None)
    ax.view_init(elev=24, azim=-68)
    fig.legend(fontsize=8, loc="lower center", ncol=3)
    fig.suptitle("Fig. 4-15: CoM trajectories on the terrain course")
    return _save(fig, figures, "fig4_15_terrain_com_3d")


def plot_fig4_16(tables: Path, figures: Path) -> Path:
    """Fig. 4-16: normalized CAM on the terrain; (a) polytope, (b) ellipsoid region."""
    contacts = _csv(tables, "terrain_contacts")
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2), sharey=True, layout="constrained")
    for ax, (p, df), tag in zip(axes, _plans(tables, "terrain", _CWS).items(), "ab",
                                strict=True):
        _shade_double_support(ax, contacts)
        _human_band(ax, float(df["normalized_cam"].max()))
        ax.plot(df["t"], df["normalized_cam"], lw=1.3, **_STYLE[p])
        ax.set(xlabel="t (s)", title=f"({tag}) {_STYLE[p]['label']}, "
                                     f"max {df['normalized_cam'].max():.2f}")
    axes[0].set_ylabel(_CAM_LABEL)
    h, lab = axes[0].get_legend_handles_labels()
    h1, lab1 = axes[1].get_legend_handles_labels()
    fig.legend(h + h1[-1:], lab + lab1[-1:], loc="outside lower center", ncol=2, fontsize=8)
    fig.suptitle("Fig. 4-16: normalized centroidal angular momentum on the terrain course "
                 "(the human band is flat-ground walking)")
    return _save(fig, figures, "fig4_16_terrain_cam")


# ----------------------------------------------------------------------------- CAM sweep
def plot_cam_sweep(tables: Path, figures: Path) -> Path:
    """The CAM explanation (``cam_sweep.csv``): flat ground, polytope CoM region; per CoM box
    half size (x = y) and CAM weight ``c_s``, the largest normalized CAM (left, with the human
    band), the smallest CWS margin (middle) and the CAM bound over the actual ``|k_G|_1``
    (medians over the knots, right)."""
    df = _csv(tables, "cam_sweep")
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4), layout="constrained")
    cols = (("max_normalized_cam", "largest " + _CAM_LABEL),
            ("min_margin", "smallest " + _MARGIN_LABEL),
            ("cam_bound_over_actual", r"CAM bound $s$ / actual $|k_G|_1$ (medians)"))
    weights = sorted(df["cam_weight"].unique())
    for ax, (col, label) in zip(axes, cols, strict=True):
        for i, w in enumerate(weights):
            d = df[df["cam_weight"] == w].sort_values("half_size_xy_m")
            ax.plot(d["half_size_xy_m"], d[col], "o-", color=plt.cm.viridis(i / max(
                len(weights) - 1, 1)), label=f"CAM weight $c_s$ = {w:g}")
        ax.set(xlabel="CoM box half size in x and y (m)", ylabel=label)
        ax.grid(alpha=0.3)
    axes[0].axhspan(0, HUMAN_CAM, color="tab:green", alpha=0.18, lw=0, label="human < 0.02")
    axes[0].set_ylim(bottom=0)
    axes[2].axhline(1.0, color="0.4", lw=0.8, ls="--")
    axes[0].legend(fontsize=8)
    v = df["walk_speed_mps"]
    speed = (f"{v.min():.3f}" if np.isclose(v.min(), v.max()) else
             f"{v.min():.3f}-{v.max():.3f}")
    fig.suptitle("Flat-ground CWS plan (polytope CoM region) per CoM box and CAM weight "
                 f"(V = {speed} m/s; the margin's 5 N floor is planner.min_margin)")
    return _save(fig, figures, "cam_sweep")


# ----------------------------------------------------------------------------- all
def _need(ground: str, *names: str, planners: tuple[str, ...] = PLANNERS) -> tuple[str, ...]:
    return tuple(f"{ground}_{p}" for p in planners) + tuple(f"{ground}_{n}" for n in names)


#: Every figure with the tables it cannot do without (optional tables are used when present).
FIGURES: dict[str, tuple[Callable[[Path, Path], Path], tuple[str, ...]]] = {
    "fig4_5": (plot_fig4_5, _need("flat", "footsteps")),
    "fig4_6": (plot_fig4_6, _need("flat", "contacts")),
    "fig4_7": (plot_fig4_7, _need("flat")),
    "fig4_8": (plot_fig4_8, _need("flat", "contacts", planners=_CWS)),
    "fig4_9": (plot_fig4_9, ("terrain_footsteps", "terrain_contacts")),
    "fig4_10a": (plot_fig4_10a, _need("terrain", "contacts", planners=("zmp",))),
    "fig4_10b": (plot_fig4_10b, ("terrain_zmp_worst_forces",)),
    "fig4_11": (plot_fig4_11, _need("terrain", "contacts", planners=_CWS)),
    "fig4_12": (plot_fig4_12, tuple(f"terrain_{p}_worst_forces" for p in _CWS)),
    "fig4_13": (plot_fig4_13, _need("terrain", "footsteps")),
    "fig4_14": (plot_fig4_14, _need("terrain")),
    "fig4_15": (plot_fig4_15, _need("terrain", "footsteps")),
    "fig4_16": (plot_fig4_16, _need("terrain", "contacts", planners=_CWS)),
    "cam_sweep": (plot_cam_sweep, ("cam_sweep",)),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every chapter-4 figure whose tables exist.

    Parameters
    ----------
    tables : Path
        Folder of the pipeline's CSV tables.
    figures : Path
        Output folder (created).

    Returns
    -------
    list of Path
        The PNGs written, in thesis order; figures with a missing table are skipped.
    """
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "walking")
