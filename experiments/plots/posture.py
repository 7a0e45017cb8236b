"""Figures of the static posture optimization (thesis Sec. 5.4, Fig. 5-25 and 5-26).

``python -m experiments.plots.posture [results/posture]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving. A figure whose tables are absent is skipped.

Tables read (written by :mod:`experiments.posture`), per case ``humanoid`` / ``quadruped``:

* ``<case>_skeleton.csv``: ``posture,joint,parent,x,y,z``, the world position of every joint
  frame (and contact frame); ``parent`` is the index of the parent row (``-1`` for the root).
  The index is the ``index`` column when present, else ``joint`` when it is numeric, else the
  0-based row position within the posture. A parent that is not found is not drawn.
* ``<case>_joints.csv`` (optional): ``posture,joint,index,q``, the configuration ``q``
  (pinocchio order, free-flyer base first); with it and the robot named in ``cases.csv`` the
  robot is rendered from its URDF meshes (:mod:`experiments.plots.render`), else drawn as its
  skeleton.
* ``<case>_contacts.csv``: ``posture`` and the common per-contact columns
  ``contact,px,py,pz,nx,ny,nz,tx,ty,tz,mu,num_edges,max_force`` (``max_force`` empty for an
  unbounded friction cone); the figures read ``posture,contact,px..nz,mu,max_force``.
* ``<case>_support.csv``: ``posture,vertex,x,y``, the static support region (counter-clockwise).
* ``<case>_com.csv``: ``posture,x,y,z,margin_m,certified_eps_m``.
* ``<case>_terrain.csv`` (optional): ``body,vertex,x,y,z``, convex terrain bodies; the ground
  plane ``z = 0`` is implicit.
* ``cases.csv`` (optional): ``case,robot,..``, the robot of each case (titles, meshes).
* ``push.csv``: ``case,posture,direction_deg,force_n,mode``, the push-test failure force.
"""

from __future__ import annotations

import logging
import textwrap
from collections.abc import Callable
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy.spatial import ConvexHull, QhullError

from experiments.plots.common import (
    draw_available,
    optional_table,
    read_table,
    redraw_main,
    save_figure,
)
from experiments.plots.posture_scene import (
    PostureView,
    draw_panel,
    legend_handles,
    skeleton_segments,
)
from experiments.plots.render import (
    Camera,
    configurations,
    robot_scene,
    robot_urdf,
    side_camera,
    view_camera,
)

__all__ = [
    "CASES",
    "FIGURES",
    "POSTURES",
    "hull_faces",
    "skeleton_segments",
    "plot_postures",
    "plot_fig5_25",
    "plot_fig5_26",
    "plot_push_polar",
    "plot_all",
]

log = logging.getLogger(__name__)

CASES = ("humanoid", "quadruped")
POSTURES = ("initial", "optimized")
_FIGURE = {"humanoid": "Fig. 5-25", "quadruped": "Fig. 5-26"}
_STAND_IN = {"humanoid": "Atlas", "quadruped": "Little Dog"}
_ROBOT_NAMES = {"talos": "TALOS", "solo12": "Solo-12", "go1": "Unitree Go1"}
_WHAT = {"humanoid": "postures, CoM projection (red dots) and static support region (blue)",
         "quadruped": "on stepping stones: support region (blue), CoM projection (red dots), "
                      "contact facet normals (red arrows)"}
_NAMES = {"humanoid": "fig5_25_humanoid_postures", "quadruped": "fig5_26_quadruped_postures"}
_PANEL_TITLES = {"view": "", "top": "top view (x-y)", "side": "side view from -y (x-z)",
                 "front": "front view from +x (y-z)"}
_VIEW_ANGLES = {"humanoid": (22.0, -55.0), "quadruped": (28.0, -60.0)}  # elevation, azimuth
_VIEW_PIXELS = 1000  # the perspective image, cropped to the scene
_SIDE_PIXELS = 640  # pixels along the largest side of the scene box, telephoto views
_POSTURE_STYLE = {"initial": {"color": "0.45", "ls": "--"},
                  "optimized": {"color": "tab:blue", "ls": "-"}}
_MODE_MARKERS = ("o", "s", "^", "D", "v", "P", "X")


# ----------------------------------------------------------------------------- tables
def _of(df: pd.DataFrame | None, posture: str) -> pd.DataFrame:
    if df is None:
        return pd.DataFrame()
    return df[df["posture"].astype(str) == posture].reset_index(drop=True)


def _robot(tables: Path, case: str) -> str | None:
    cases = optional_table(tables, "cases")
    if cases is None or "robot" not in cases:
        return None
    row = cases[cases["case"].astype(str) == case]
    return None if row.empty else str(row["robot"].iloc[0])


def hull_faces(points: np.ndarray) -> list[np.ndarray]:
    """Faces (vertex arrays) of the convex hull of ``points`` (n, 3).

    Coplanar points (a flat patch) give one polygon, ordered by angle in its plane; fewer than
    three points give nothing.
    """
    P = np.asarray(points, float).reshape(-1, 3)
    if len(P) < 3:
        return []
    try:
        hull = ConvexHull(P)
    except (QhullError, ValueError):
        c = P.mean(axis=0)
        _, s, vt = np.linalg.svd(P - c)
        if s[1] <= 1e-12 * max(s[0], 1.0):  # collinear
            return []
        u, v = vt[0], vt[1]
        ang = np.arctan2((P - c) @ v, (P - c) @ u)
        return [P[np.argsort(ang)]]
    return [P[s] for s in hull.simplices]


def _cm(value) -> str:
    v = pd.to_numeric(pd.Series([value]), errors="coerce").iloc[0]
    return "n/a" if pd.isna(v) else f"{100.0 * v:.1f} cm"


# ----------------------------------------------------------------------------- rendering
def _bounds(views: list[PostureView]) -> tuple[np.ndarray, np.ndarray, float]:
    """Box around every posture (padded for the meshes around the joint frames), and its
    largest side."""
    P = np.vstack([v.points() for v in views])
    lo, hi = P.min(axis=0), P.max(axis=0)
    size = float(np.max(hi - lo)) or 1.0
    pad = 0.08 * size
    return lo - pad, hi + pad, size


def _cameras(case: str, lo: np.ndarray, hi: np.ndarray) -> dict[str, Camera]:
    elevation, azimuth = _VIEW_ANGLES.get(case, (25.0, -60.0))
    ppm = _SIDE_PIXELS / float(np.max(hi - lo))
    return {"view": view_camera(lo, hi, elevation, azimuth, width=_VIEW_PIXELS),
            "top": side_camera(lo, hi, "z", ppm), "side": side_camera(lo, hi, "y", ppm),
            "front": side_camera(lo, hi, "x", ppm)}


def _render(urdf: Path | None, configs: dict[str, np.ndarray] | None, terrain, lo, hi,
            cameras: dict[str, Camera]) -> dict[tuple[str, str], np.ndarray]:
    """``(posture, panel) -> image``; empty when the robot cannot be rendered (no joints
    table, unknown robot, no pybullet), so that the panels fall back to the skeleton."""
    if urdf is None or not configs:
        return {}
    try:
        with robot_scene(urdf, terrain, (lo[0], hi[0], lo[1], hi[1])) as scene:
            out = {}
            for posture, q in configs.items():
                scene.set_configuration(q)
                out.update({(posture, k): scene.render(c) for k, c in cameras.items()})
            return out
    except (ImportError, ValueError, RuntimeError) as exc:  # pybullet missing, q mismatch
        log.warning("robot not rendered (%s): skeleton only", exc)
        return {}


# ----------------------------------------------------------------------------- figures
def _caption(case: str, views: dict[str, PostureView], meshes: bool) -> str:
    robot = ("Robot rendered from its URDF meshes (pybullet TinyRenderer) at the configuration "
             "of the joints table" if meshes else "Robot drawn as its skeleton (no joints "
             "table)")
    lines = [f"{robot}; skeleton, contacts with friction cones and facet normals, static "
             "support region (ground) and CoM projection overlaid. Top view: the dashed "
             "circle around the CoM projection has the margin as radius. Side/front/top "
             "views: telephoto (near-orthographic) cameras, axes in m."]
    for posture, v in views.items():
        if v.contacts.empty:
            continue
        N = v.contacts[["nx", "ny", "nz"]].to_numpy(float)
        tilt = np.degrees(np.arccos(np.clip(N[:, 2] / np.linalg.norm(N, axis=1), -1, 1)))
        cone = np.degrees(np.arctan(v.contacts["mu"].to_numpy(float)))
        if np.any(tilt > 1.0):
            steep = int(np.sum(tilt > cone + 1e-9))
            angles, counts = np.unique(np.round(tilt).astype(int), return_counts=True)
            tilts = ", ".join(f"{c} x {a}°" for a, c in sorted(zip(angles, counts, strict=True),
                                                                key=lambda ac: -ac[0]))
            lines.append(f"{posture}: contact normals tilted from the vertical by {tilts}; "
                         f"{steep} of {len(tilt)} steeper than their friction cone (atan μ = "
                         f"{', '.join(sorted({f'{c:.1f}°' for c in cone}))})")
    return "\n".join(textwrap.fill(line, 190) for line in lines)


def plot_postures(case: str, tables: Path, figures: Path) -> Path:
    """Initial and optimized posture of ``case``, one row each (Fig. 5-25 / 5-26): the robot
    in perspective, and top, side and front views."""
    tables, figures = Path(tables), Path(figures)
    skel, cont = read_table(tables, f"{case}_skeleton"), read_table(tables, f"{case}_contacts")
    sup, com = read_table(tables, f"{case}_support"), read_table(tables, f"{case}_com")
    terrain = optional_table(tables, f"{case}_terrain")
    joints = optional_table(tables, f"{case}_joints")
    present = set(skel["posture"].astype(str))
    postures = [p for p in POSTURES if p in present] or sorted(present)
    views = {p: PostureView(_of(skel, p), _of(cont, p), _of(sup, p), _of(com, p), terrain)
             for p in postures}
    lo, hi, size = _bounds(list(views.values()))
    cameras = _cameras(case, lo, hi)
    robot = _robot(tables, case)
    configs = None if joints is None else configurations(joints)
    images = _render(robot_urdf(robot) if robot else None, configs, terrain, lo, hi, cameras)
    height = 4.6 * len(postures) + 1.9
    fig = plt.figure(figsize=(19, height))
    grid = fig.add_gridspec(len(postures), 4, width_ratios=[1.3, 1, 1, 1], wspace=0.16,
                            hspace=0.16, left=0.01, right=0.99, top=1 - 1.25 / height,
                            bottom=0.65 / height)
    for r, (posture, v) in enumerate(views.items()):
        for k, panel in enumerate(cameras):
            ax = fig.add_subplot(grid[r, k])
            draw_panel(ax, cameras[panel], v, images.get((posture, panel)),
                       "view" if panel == "view" else "top" if panel == "top" else "side",
                       size, (lo, hi))
            title = _PANEL_TITLES[panel]
            if panel == "view" and not v.com.empty:
                title = (f"{posture}: margin {_cm(v.com['margin_m'].iloc[0])}, certified "
                         f"$\\epsilon$ {_cm(v.com['certified_eps_m'].iloc[0])}")
            ax.set_title(title, fontsize=10 if panel == "view" else 9)
    bounded = any(v.bounded().any() for v in views.values())
    fig.legend(handles=legend_handles(bool(images), bounded), loc="lower center", ncol=6,
               fontsize=8, bbox_to_anchor=(0.5, 0.0))
    name = _ROBOT_NAMES.get(robot or "", robot or case)
    fig.suptitle(f"{_FIGURE[case] if case in _FIGURE else case}: {name} "
                 f"(stand-in for {_STAND_IN.get(case, case)}), {_WHAT.get(case, 'postures')}",
                 fontsize=13, y=1 - 0.12 / height, va="top")
    fig.text(0.5, 1 - 0.5 / height, _caption(case, views, bool(images)), ha="center",
             va="top", fontsize=8, color="0.25")
    return save_figure(fig, figures, _NAMES.get(case, f"{case}_postures"), dpi=100)


def plot_fig5_25(tables: Path, figures: Path) -> Path:
    """Fig. 5-25: the humanoid (TALOS, stand-in for Atlas) postures."""
    return plot_postures("humanoid", tables, figures)


def plot_fig5_26(tables: Path, figures: Path) -> Path:
    """Fig. 5-26: the quadruped (Solo-12, stand-in for Little Dog) on stepping stones."""
    return plot_postures("quadruped", tables, figures)


def _worst_line(tables: Path, case: str) -> str:
    """``worst direction a -> b N (x r), margin x m`` from ``cases.csv`` (or '')."""
    cases = optional_table(tables, "cases")
    keys = ("push_initial_worst_n", "push_optimized_worst_n", "push_worst_ratio", "margin_ratio")
    if cases is None or not set(keys) <= set(cases.columns):
        return ""
    row = cases[cases["case"].astype(str) == case]
    if row.empty:
        return ""
    a, b, r, m = (float(row[k].iloc[0]) for k in keys)
    return f"worst direction {a:.3g} -> {b:.3g} N (x{r:.2f}); margin x{m:.2f}"


def _hold_line(tables: Path) -> str:
    """How the joints held the postures (``push_holds.csv``), or ''."""
    holds = optional_table(tables, "push_holds")
    if holds is None or "hold" not in holds:
        return ""
    kinds = set(holds["hold"].astype(str))
    if kinds == {"feedforward"}:
        return "joints: torques = planned contact forces as feed-forward (g - J^T f) + PD"
    if kinds == {"stiff"}:
        return "joints: stiff position servos"
    return ""


def plot_push_polar(tables: Path, figures: Path) -> Path:
    """Push-test failure force per push direction, initial vs optimized, one polar per case;
    under each, the worst-direction forces and ratio beside the margin ratio."""
    push = read_table(tables, "push")
    push["case"] = push["case"].astype(str)
    cases = [c for c in CASES if c in set(push["case"])] + sorted(set(push["case"]) - set(CASES))
    modes = sorted(push["mode"].fillna("none").astype(str).unique()) if "mode" in push else []
    marker = {m: _MODE_MARKERS[i % len(_MODE_MARKERS)] for i, m in enumerate(modes)}
    fig, axes = plt.subplots(1, max(len(cases), 1), figsize=(5.2 * max(len(cases), 1), 6.0),
                             subplot_kw={"projection": "polar"}, squeeze=False)
    for ax, case in zip(axes[0], cases, strict=False):
        d = push[push["case"] == case]
        force = pd.to_numeric(d["force_n"], errors="coerce").to_numpy(float)
        finite = force[np.isfinite(force)]
        cap = float(finite.max()) if finite.size else 1.0
        for posture, g in d.groupby(d["posture"].astype(str), sort=False):
            g = g.sort_values("direction_deg")
            th = np.radians(g["direction_deg"].to_numpy(float))
            f = pd.to_numeric(g["force_n"], errors="coerce").to_numpy(float)
            f = np.where(np.isfinite(f), f, cap)
            style = _POSTURE_STYLE.get(posture, {"color": "tab:purple", "ls": "-."})
            ax.plot(np.append(th, th[:1]), np.append(f, f[:1]), lw=1.6, label=posture,
                    **style)
            gm = g["mode"].fillna("none").astype(str) if "mode" in g else None
            for m in ([] if gm is None else gm.unique()):
                sel = (gm == m).to_numpy()
                ax.scatter(th[sel], f[sel], marker=marker[m], s=22, color=style["color"],
                           zorder=3)
        robot = _robot(tables, case)
        name = (f" ({_ROBOT_NAMES.get(robot, robot)}, stand-in for {_STAND_IN[case]})"
                if robot and case in _STAND_IN else "")
        ax.set_title(f"{case}{name}:\npush failure force (N)", fontsize=10, pad=14)
        ax.set_rlim(0, 1.1 * cap)
        ax.legend(loc="upper right", bbox_to_anchor=(1.25, 1.12), fontsize=8)
        worst = _worst_line(tables, case)
        if worst:
            ax.text(0.5, -0.1, worst, transform=ax.transAxes, ha="center", va="top",
                    fontsize=8.5)
    for ax in axes[0][len(cases):]:
        ax.set_visible(False)
    for m in modes:
        axes[0][0].scatter([], [], marker=marker[m], color="0.3", label=f"mode: {m}")
    if modes:
        h, lab = axes[0][0].get_legend_handles_labels()
        mh = [(hh, ll) for hh, ll in zip(h, lab, strict=True) if ll.startswith("mode: ")]
        fig.legend(*zip(*mh, strict=True), loc="lower center", ncol=len(mh), fontsize=8)
    hold = _hold_line(tables)
    fig.suptitle("Push test: horizontal force at the CoM that breaks static equilibrium"
                 + (f"\n{hold}" if hold else ""), fontsize=11 if hold else None)
    fig.subplots_adjust(left=0.05, right=0.9, bottom=0.15, top=0.76, wspace=0.45)
    return save_figure(fig, figures, "push_polar")


# ----------------------------------------------------------------------------- all
def _case_tables(case: str) -> tuple[str, ...]:
    return tuple(f"{case}_{n}" for n in ("skeleton", "contacts", "support", "com"))


#: Every figure with the tables it cannot do without (``<case>_terrain`` is optional).
FIGURES: dict[str, tuple[Callable[[Path, Path], Path], tuple[str, ...]]] = {
    "fig5_25": (plot_fig5_25, _case_tables("humanoid")),
    "fig5_26": (plot_fig5_26, _case_tables("quadruped")),
    "push_polar": (plot_push_polar, ("push",)),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every Sec. 5.4 figure whose tables exist in ``tables``, drawn into ``figures``
    (created); returns the PNGs written, a figure with a missing table skipped."""
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "posture")
