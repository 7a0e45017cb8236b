"""Figures of the static posture optimization (thesis Sec. 5.4, Fig. 5-25 and 5-26).

``python -m experiments.plots.posture [results/posture]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving. A figure whose tables are absent is skipped.

Tables read (written by :mod:`experiments.posture`), per case ``humanoid`` / ``quadruped``:

* ``<case>_skeleton.csv``: ``posture,joint,parent,x,y,z``, the world position of every joint
  frame (and contact frame); ``parent`` is the index of the parent row (``-1`` for the root).
  The index is the ``index`` column when present, else ``joint`` when it is numeric, else the
  0-based row position within the posture. A parent that is not found is not drawn.
* ``<case>_contacts.csv``: ``posture`` and the common per-contact columns
  ``contact,px,py,pz,nx,ny,nz,tx,ty,tz,mu,num_edges,max_force`` (``max_force`` empty for an
  unbounded friction cone); the figures read ``posture,contact,px..nz,mu,max_force``.
* ``<case>_support.csv``: ``posture,vertex,x,y``, the static support region (counter-clockwise).
* ``<case>_com.csv``: ``posture,x,y,z,margin_m,certified_eps_m``.
* ``<case>_terrain.csv`` (optional): ``body,vertex,x,y,z``, convex terrain bodies; the ground
  plane ``z = 0`` is implicit.
* ``push.csv``: ``case,posture,direction_deg,force_n,mode``, the push-test failure force.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial import ConvexHull, QhullError

from experiments.plots.common import (
    draw_available,
    equal_axes_3d,
    optional_table,
    read_table,
    redraw_main,
    save_figure,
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
_TITLES = {
    "humanoid": "Fig. 5-25: Atlas posture, CoM projection and static support region",
    "quadruped": "Fig. 5-26: Little Dog on stepping stones",
}
_NAMES = {"humanoid": "fig5_25_humanoid_postures", "quadruped": "fig5_26_quadruped_postures"}
_POSTURE_STYLE = {"initial": {"color": "0.45", "ls": "--"},
                  "optimized": {"color": "tab:blue", "ls": "-"}}
_MODE_MARKERS = ("o", "s", "^", "D", "v", "P", "X")
_NORMAL_FRACTION = 0.08  # normal arrows, as a fraction of the scene size


# ----------------------------------------------------------------------------- tables
def _of(df: pd.DataFrame | None, posture: str) -> pd.DataFrame:
    if df is None:
        return pd.DataFrame()
    return df[df["posture"].astype(str) == posture].reset_index(drop=True)


# ----------------------------------------------------------------------------- geometry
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


def skeleton_segments(skeleton: pd.DataFrame) -> np.ndarray:
    """Segments (m, 2, 3) from every skeleton row to its parent row (one posture)."""
    if skeleton.empty:
        return np.zeros((0, 2, 3))
    if "index" in skeleton:
        keys = skeleton["index"].to_numpy()
    else:
        joint = pd.to_numeric(skeleton["joint"], errors="coerce")
        keys = joint.to_numpy() if joint.notna().all() else np.arange(len(skeleton))
    pos = {int(k): i for i, k in enumerate(keys)}
    xyz = skeleton[["x", "y", "z"]].to_numpy(float)
    segs = [(xyz[i], xyz[pos[int(p)]])
            for i, p in enumerate(skeleton["parent"].to_numpy())
            if pd.notna(p) and int(p) >= 0 and int(p) in pos and pos[int(p)] != i]
    return np.array(segs).reshape(-1, 2, 3)


def _cm(value) -> str:
    v = pd.to_numeric(pd.Series([value]), errors="coerce").iloc[0]
    return "n/a" if pd.isna(v) else f"{100.0 * v:.1f} cm"


# ----------------------------------------------------------------------------- drawing
def _scene_points(skeleton, contacts, support, com, terrain) -> np.ndarray:
    pts = [np.zeros((1, 3))]
    if not skeleton.empty:
        pts.append(skeleton[["x", "y", "z"]].to_numpy(float))
    if not contacts.empty:
        pts.append(contacts[["px", "py", "pz"]].to_numpy(float))
    if not support.empty:
        pts.append(np.c_[support[["x", "y"]].to_numpy(float), np.zeros(len(support))])
    if not com.empty:
        pts.append(com[["x", "y", "z"]].to_numpy(float))
    if terrain is not None and not terrain.empty:
        pts.append(terrain[["x", "y", "z"]].to_numpy(float))
    P = np.vstack(pts)
    return P[np.isfinite(P).all(axis=1)]


def _draw_posture(ax, skeleton: pd.DataFrame, contacts: pd.DataFrame, support: pd.DataFrame,
                  com: pd.DataFrame, terrain: pd.DataFrame | None) -> None:
    """One 3-D panel: ground, terrain, support region, stick figure, contacts, CoM."""
    P = _scene_points(skeleton, contacts, support, com, terrain)
    lo, hi = P.min(axis=0), P.max(axis=0)
    size = float(np.max(hi - lo)) or 1.0
    # ground z = 0
    g = 0.05 * size
    ground = np.array([[lo[0] - g, lo[1] - g, 0], [hi[0] + g, lo[1] - g, 0],
                       [hi[0] + g, hi[1] + g, 0], [lo[0] - g, hi[1] + g, 0]])
    ax.add_collection3d(Poly3DCollection([ground], fc="0.92", ec="0.8", lw=0.5, alpha=0.5))
    # terrain bodies
    if terrain is not None and not terrain.empty:
        for i, (_, body) in enumerate(terrain.groupby("body", sort=False)):
            faces = hull_faces(body[["x", "y", "z"]].to_numpy(float))
            if faces:
                ax.add_collection3d(Poly3DCollection(
                    faces, fc="tan", ec="0.55", lw=0.3, alpha=0.45,
                    label="terrain" if i == 0 else None))
    # support region on the ground
    if len(support) >= 3:
        poly = np.c_[support[["x", "y"]].to_numpy(float), np.full(len(support), 1e-3 * size)]
        ax.add_collection3d(Poly3DCollection([poly], fc="tab:blue", ec="tab:blue", lw=1.5,
                                             alpha=0.3))
        closed = np.vstack([poly, poly[:1]])
        ax.plot(*closed.T, color="tab:blue", lw=1.5, label="static support region")
    # stick figure
    segs = skeleton_segments(skeleton)
    for i, (a, b) in enumerate(segs):
        ax.plot(*np.c_[a, b], color="k", lw=2.0, label="robot" if i == 0 else None)
    if not skeleton.empty:
        ax.scatter(*skeleton[["x", "y", "z"]].to_numpy(float).T, color="k", s=6)
    # contacts with normals
    if not contacts.empty:
        C = contacts[["px", "py", "pz"]].to_numpy(float)
        N = contacts[["nx", "ny", "nz"]].to_numpy(float)
        N = N / np.maximum(np.linalg.norm(N, axis=1, keepdims=True), 1e-12)
        bounded = (pd.to_numeric(contacts["max_force"], errors="coerce").notna().to_numpy()
                   if "max_force" in contacts else np.zeros(len(C), bool))
        if (~bounded).any():
            ax.scatter(*C[~bounded].T, color="tab:green", s=18, depthshade=False,
                       label="contact (friction cone)")
        if bounded.any():
            ax.scatter(*C[bounded].T, color="tab:orange", s=24, marker="s", depthshade=False,
                       label="contact (bounded force)")
        ax.quiver(*C.T, *(_NORMAL_FRACTION * size * N).T, color="tab:green", lw=1.0)
    # CoM and its vertical projection
    if not com.empty:
        c = com[["x", "y", "z"]].to_numpy(float)[0]
        ax.scatter(*c, color="tab:red", marker="*", s=90, depthshade=False, label="CoM")
        ax.plot([c[0], c[0]], [c[1], c[1]], [c[2], 0.0], color="tab:red", ls=":", lw=1.0)
        ax.scatter(c[0], c[1], 0.0, color="tab:red", s=30, depthshade=False,
                   label="CoM ground projection")
    equal_axes_3d(ax, P, pad=0.05)
    ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")


def plot_postures(case: str, tables: Path, figures: Path) -> Path:
    """Initial and optimized posture of ``case`` side by side (Fig. 5-25 / 5-26)."""
    tables, figures = Path(tables), Path(figures)
    skel, cont = read_table(tables, f"{case}_skeleton"), read_table(tables, f"{case}_contacts")
    sup, com = read_table(tables, f"{case}_support"), read_table(tables, f"{case}_com")
    terrain = optional_table(tables, f"{case}_terrain")
    present = set(skel["posture"].astype(str))
    postures = [p for p in POSTURES if p in present] or sorted(present)
    fig = plt.figure(figsize=(6.5 * max(len(postures), 1), 6.8))
    handles, labels = [], []
    for k, posture in enumerate(postures):
        ax = fig.add_subplot(1, len(postures), k + 1, projection="3d")
        c = _of(com, posture)
        _draw_posture(ax, _of(skel, posture), _of(cont, posture), _of(sup, posture), c,
                      terrain)
        if c.empty:
            ax.set_title(posture)
        else:
            ax.set_title(f"{posture}: margin {_cm(c['margin_m'].iloc[0])}, "
                         f"certified $\\epsilon$ {_cm(c['certified_eps_m'].iloc[0])}",
                         fontsize=10)
        if k == 0:
            handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(_TITLES.get(case, case))
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.1, top=0.92, wspace=0.05)
    return save_figure(fig, figures, _NAMES.get(case, f"{case}_postures"))


def plot_fig5_25(tables: Path, figures: Path) -> Path:
    """Fig. 5-25: the humanoid (Atlas) postures."""
    return plot_postures("humanoid", tables, figures)


def plot_fig5_26(tables: Path, figures: Path) -> Path:
    """Fig. 5-26: the quadruped (Little Dog) postures on stepping stones."""
    return plot_postures("quadruped", tables, figures)


def plot_push_polar(tables: Path, figures: Path) -> Path:
    """Push-test failure force per push direction, initial vs optimized, one polar per case."""
    push = read_table(tables, "push")
    push["case"] = push["case"].astype(str)
    cases = [c for c in CASES if c in set(push["case"])] + sorted(set(push["case"]) - set(CASES))
    modes = sorted(push["mode"].fillna("none").astype(str).unique()) if "mode" in push else []
    marker = {m: _MODE_MARKERS[i % len(_MODE_MARKERS)] for i, m in enumerate(modes)}
    fig, axes = plt.subplots(1, max(len(cases), 1), figsize=(5.2 * max(len(cases), 1), 5.4),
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
        ax.set_title(f"{case}: push failure force (N)", fontsize=10, pad=14)
        ax.set_rlim(0, 1.1 * cap)
        ax.legend(loc="upper right", bbox_to_anchor=(1.25, 1.12), fontsize=8)
    for ax in axes[0][len(cases):]:
        ax.set_visible(False)
    for m in modes:
        axes[0][0].scatter([], [], marker=marker[m], color="0.3", label=f"mode: {m}")
    if modes:
        h, lab = axes[0][0].get_legend_handles_labels()
        mh = [(hh, ll) for hh, ll in zip(h, lab, strict=True) if ll.startswith("mode: ")]
        fig.legend(*zip(*mh, strict=True), loc="lower center", ncol=len(mh), fontsize=8)
    fig.suptitle("Push test: horizontal force at the CoM that breaks static equilibrium")
    fig.subplots_adjust(left=0.05, right=0.9, bottom=0.12, top=0.82, wspace=0.45)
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
