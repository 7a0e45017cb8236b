"""Figures of the walls trajectory (thesis Sec. 5.5.2, Fig. 5-27 and 5-28).

``python -m experiments.plots.walls [results/walls]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving. A figure whose tables are absent is skipped.

Tables read (written by :mod:`experiments.walls`), per phase ``initial`` / ``optimized``:

* ``knots_<phase>.csv``: ``knot, t, com_*, kG_*, w_*, margin, certified_eps, ...``; the first
  knot is static, so its ``w_fz`` is ``m g``;
* ``contacts_<phase>.csv``: ``knot, contact, px, py, pz, nx, ny, nz, ..., max_force``;
* ``forces_<phase>.csv``: ``knot, contact, px, py, pz, fx, fy, fz``;
* ``skeleton_<phase>.csv``: ``knot, index, joint, parent, x, y, z`` (joint positions);
* ``scene.csv``: ``body, xmin, ymin, zmin, xmax, ymax, zmax`` (walls, floor boxes);
* ``dynamic_replay.csv``: ``t, com_x.., com_ref_x..`` (the pybullet replay of the optimized
  motion, :mod:`experiments.walls_dynamic`), its outcome in ``metrics.json``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import ScalarFormatter  # noqa: E402

from experiments.plots.common import draw_available, redraw_main, save_figure  # noqa: E402

__all__ = ["FIGURES", "PHASES", "plot_fig5_27", "plot_fig5_28", "plot_com_cam",
           "plot_dynamic_replay", "plot_torques", "plot_all"]

PHASES = ("initial", "optimized")
_STYLE = {"initial": ("tab:gray", "unoptimized"), "optimized": ("tab:blue", "optimized")}


def _read(tables: Path, name: str) -> pd.DataFrame:
    return pd.read_csv(Path(tables) / f"{name}.csv")


def plot_fig5_27(tables: Path, figures: Path) -> Path:
    """Fig. 5-27: exact margin and certified eps per knot, both phases (right axis: / m g)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    mg = None
    for phase in PHASES:
        k = _read(tables, f"knots_{phase}")
        mg = float(k["w_fz"].iloc[0])
        color, label = _STYLE[phase]
        ax.plot(k["knot"], k["margin"], "o-", color=color, label=f"{label}: exact margin")
        ax.plot(k["knot"], k["certified_eps"], "s--", color=color, mfc="none",
                label=f"{label}: certified eps")
    ax.axhline(0.04 * mg, color="tab:red", lw=0.8, ls=":", label="0.04 m g")
    ax.set(xlabel="knot", ylabel="CWS margin (N)", title="Contact wrench set margin per knot")
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    right = ax.secondary_yaxis("right", functions=(lambda y: y / mg, lambda f: f * mg))
    right.set_ylabel("margin / (m g)")
    ax.xaxis.get_major_locator().set_params(integer=True)
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="lower center", ncol=3)
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    return save_figure(fig, Path(figures), "fig5_27_margin")


def _knot_view(tables: Path, phase: str) -> tuple[np.ndarray, pd.DataFrame, pd.DataFrame, float]:
    """Configurations, contacts, forces and m g of one phase."""
    from experiments.scenes.walls import configs

    return (configs(_read(tables, f"joints_{phase}")), _read(tables, f"contacts_{phase}"),
            _read(tables, f"forces_{phase}"),
            float(_read(tables, f"knots_{phase}")["w_fz"].iloc[0]))


def _renders(tables: Path, knots: np.ndarray, camera) -> dict:  # noqa: ANN001 - Camera
    """``(phase, knot) -> image`` of TALOS from its meshes between the walls."""
    from experiments.plots.mesh_panels import box_terrain
    from experiments.plots.render import robot_scene, robot_urdf

    scene = _read(tables, "scene")
    floor = scene[~scene.body.astype(str).str.endswith("wall")]
    ground = (float(floor.xmin.min()), float(floor.xmax.max()), float(floor.ymin.min()),
              float(floor.ymax.max()))
    out = {}
    with robot_scene(robot_urdf("talos"), box_terrain(scene), ground) as rs:
        for phase in PHASES:
            Q = _knot_view(tables, phase)[0]
            for k in knots:
                rs.set_configuration(Q[k])
                out[(phase, int(k))] = rs.render(camera)
    return out


def plot_fig5_28(tables: Path, figures: Path, num: int = 4) -> Path:
    """Fig. 5-28: TALOS from its URDF meshes at ``num`` knots (rows: phases) between the walls,
    seen from the front (+x, a telephoto camera: one extent in m in every panel), with the
    contacts, their friction cones and the planned contact forces (0.5 m per m g)."""
    from experiments.plots.mesh_panels import (
        FOOT,
        FORCE,
        HAND,
        contact_legend,
        draw_contacts,
        line,
        panel_axes,
    )
    from experiments.plots.render import side_camera

    scene = _read(tables, "scene")
    n_knots = len(_read(tables, "knots_initial"))
    knots = np.unique(np.linspace(0, n_knots - 1, num).round().astype(int))
    lo = np.array(scene[["xmin", "ymin", "zmin"]].min(), float)
    hi = np.array(scene[["xmax", "ymax", "zmax"]].max(), float)
    lo[2], hi[2] = -0.05, 1.75
    camera = side_camera(lo, hi, "x", pixels_per_m=260.0, pad=0.02)
    images = _renders(tables, knots, camera)
    fig, axes = plt.subplots(2, len(knots), figsize=(3.2 * len(knots), 8.4), squeeze=False)
    for r, phase in enumerate(PHASES):
        _, contacts, forces, mg = _knot_view(tables, phase)
        for c, k in enumerate(knots):
            ax = axes[r, c]
            panel_axes(ax, camera, images[(phase, int(k))], "y (m)" if r else "",
                       "z (m)" if c == 0 else "")
            ct = contacts[contacts.knot == k].merge(forces[forces.knot == k][
                ["contact", "fx", "fy", "fz"]], on="contact", how="left").fillna(0.0)
            hand = ct["pz"].to_numpy(float) > 0.3
            draw_contacts(ax, camera.plane, ct[["px", "py", "pz"]].to_numpy(float),
                          ct[["nx", "ny", "nz"]].to_numpy(float), ct["mu"].to_numpy(float),
                          [HAND if h else FOOT for h in hand], 0.08,
                          ct[["fx", "fy", "fz"]].to_numpy(float), 0.5 / mg)
            ax.set_title(f"{_STYLE[phase][1]}, knot {k}", fontsize=9)
    handles = contact_legend([
        Patch(fc=(0.82, 0.70, 0.52), label="walls and floor (scene.csv)"),
        Patch(fc=FOOT, alpha=0.4, label="foot contact + friction cone (mu 2)"),
        Patch(fc=HAND, alpha=0.4, label="hand contact + friction cone (mu 1)"),
        line(FORCE, "planned contact force (0.5 m per m g)")])
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=8)
    fig.suptitle("Fig. 5-28: TALOS between the walls, seen from the front (+x); robot rendered "
                 "from its URDF meshes (pybullet TinyRenderer) at the knots' configurations",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    return save_figure(fig, Path(figures), "fig5_28_postures")


def plot_com_cam(tables: Path, figures: Path) -> Path:
    """CoM position and centroidal angular momentum per knot, both phases."""
    fig, axes = plt.subplots(2, 3, figsize=(10, 5), sharex=True)
    for phase in PHASES:
        k = _read(tables, f"knots_{phase}")
        color, label = _STYLE[phase]
        for j, a in enumerate("xyz"):
            axes[0, j].plot(k["knot"], k[f"com_{a}"], "o-", color=color, label=label)
            axes[0, j].set_ylabel(f"CoM {a} (m)")
            axes[1, j].plot(k["knot"], k[f"kG_{a}"], "o-", color=color, label=label)
            axes[1, j].set_ylabel(f"k_G {a} (kg m^2/s)")
            axes[1, j].set_xlabel("knot")
    for ax in axes.flat:
        ax.xaxis.get_major_locator().set_params(integer=True)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, Path(figures), "com_cam")


def plot_dynamic_replay(tables: Path, figures: Path) -> Path:
    """CoM of the pybullet torque-controlled replay against the plan's, per axis, with the
    knot times and the fall (if any; from ``metrics.json`` next to the tables)."""
    import json

    d = _read(tables, "dynamic_replay")
    knots = _read(tables, "knots_optimized")
    mpath = Path(tables).parent / "metrics.json"
    m = json.loads(mpath.read_text()) if mpath.is_file() else {}
    fall = m.get("dynamic_replay.time_to_failure_s")
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4), sharex=True)
    for j, a in enumerate("xyz"):
        ax = axes[j]
        ax.plot(d["t"], d[f"com_ref_{a}"], color="tab:blue", label="planned (optimized)")
        ax.plot(d["t"], d[f"com_{a}"], color="tab:orange", ls="--", label="pybullet, tracked")
        for t in knots["t"]:
            ax.axvline(t, color="0.85", lw=0.6, zorder=0)
        if fall is not None:
            ax.axvline(fall, color="tab:red", lw=1.0, label=f"falls at t = {fall:.2f} s")
        ax.set(xlabel="t (s)", ylabel=f"CoM {a} (m)")
    done = m.get("dynamic_replay.completed")
    err = m.get("dynamic_replay.max_com_error_m")
    title = "Dynamic replay (torque control, whole-body inverse dynamics)"
    if done is not None and err is not None:
        title += f": {'completes' if done else 'falls'}, max CoM error {err:.3f} m"
    fig.suptitle(title, fontsize=9)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=3)
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    return save_figure(fig, Path(figures), "dynamic_replay_com")


def plot_torques(tables: Path, figures: Path) -> Path:
    """Joint-torque demand per knot as a fraction of the effort limits (``torques_<phase>.csv``):
    with the planned forces and with the best force distribution (an LP); above 1 no
    controller can track the knot on this robot."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for phase in PHASES:
        t = _read(tables, f"torques_{phase}")
        color, label = _STYLE[phase]
        ax.plot(t["knot"], t["best_ratio"], "o-", color=color,
                label=f"{label}: best force distribution")
        ax.plot(t["knot"], t["plan_ratio"], "x:", color=color, alpha=0.7,
                label=f"{label}: planned forces")
    ax.axhline(1.0, color="tab:red", lw=1.0, label="effort limit")
    ax.set(xlabel="knot", ylabel="max |tau_j| / limit_j", yscale="log",
           title="Joint torques the motion asks (RNEA at the knots, free-flyer rows balanced)")
    ax.title.set_fontsize(9)
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(ScalarFormatter())
    ax.tick_params(axis="y", which="minor", labelsize=7)
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, ncol=3, loc="lower center")
    fig.tight_layout(rect=(0, 0.14, 1, 1))
    return save_figure(fig, Path(figures), "torques")


FIGURES = {
    "fig5_27": (plot_fig5_27, [f"knots_{p}" for p in PHASES]),
    "fig5_28": (plot_fig5_28, ["scene"] + [f"{t}_{p}" for t in ("joints", "contacts", "forces",
                                                                  "knots") for p in PHASES]),
    "com_cam": (plot_com_cam, [f"knots_{p}" for p in PHASES]),
    "dynamic_replay": (plot_dynamic_replay, ["dynamic_replay", "knots_optimized"]),
    "torques": (plot_torques, [f"torques_{p}" for p in PHASES]),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every figure whose tables exist."""
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "walls")
