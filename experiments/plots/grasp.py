"""Figures of the grasp pipeline (thesis Sec. 5.3.5, Fig. 5-8 to 5-11 and 5-14 to 5-20).

``python -m experiments.plots.grasp [results/grasp]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving; a figure whose tables are absent is skipped.

Tables read (written by :mod:`experiments.grasp`):

* ``meshes.csv``: ``object,triangle,x0,y0,z0,x1,..,z2``, the objects' surfaces;
* ``force_closure_<object>_<lin|soc>_contacts.csv``, ``sphere_lin_contacts.csv``,
  ``sphere_soc_contacts.csv``, ``polyhedron_contacts.csv``: ``iteration,contact,px,py,pz,
  nx,ny,nz,tx,ty,tz,mu,num_edges,sos_eps,exact_eps`` (``n`` the inward normal, ``t`` the
  tangent of edge 0, ``num_edges`` empty for a second-order cone);
* ``iterations.csv``: ``case,iteration,accepted,sos_eps,exact_eps,exact_eps_upper,trial_eps,..``;
* ``scaling.csv``: one row per sweep point of :mod:`experiments.grasp_scaling`.

Friction cones are drawn outside the object, apex at the contact (forces push inward).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from cwslib.contacts import friction_cone_edges
from cwslib.geometry import tangent_basis
from experiments.plots.common import (
    draw_available,
    equal_axes_3d,
    read_table,
    redraw_main,
    save_figure,
)

__all__ = [
    "FIGURES",
    "GRID_OBJECTS",
    "cone_segments",
    "draw_grasp",
    "plot_fig5_8",
    "plot_fig5_9",
    "plot_fig5_10",
    "plot_fig5_11",
    "plot_alternation",
    "plot_epsilon_history",
    "plot_all",
]

GRID_OBJECTS = ("sphere", "ellipsoid", "polyhedron", "cylinder")
"""Columns of Fig. 5-8 (the thesis has the polyhedron in column 3)."""
_CONE_LABEL = {"soc": "second-order cones", "lin": "linearized cones"}


def _mesh(tables: Path, obj: str) -> np.ndarray:
    m = read_table(tables, "meshes")
    m = m[m["object"] == obj]
    cols = [f"{a}{j}" for j in range(3) for a in "xyz"]
    return m[cols].to_numpy(float).reshape(-1, 3, 3)


def cone_segments(row: pd.Series, length: float, n_soc: int = 16) -> np.ndarray:
    """Segments (k, 2, 3) of a contact's friction cone drawn outside the object: from the
    contact along minus each edge (linearized) or each of ``n_soc`` generators (second-order)."""
    p = row[["px", "py", "pz"]].to_numpy(float)
    n = row[["nx", "ny", "nz"]].to_numpy(float)
    t = row[["tx", "ty", "tz"]].to_numpy(float)
    mu = float(row["mu"])
    if pd.isna(row["num_edges"]):
        t1, t2, nn = tangent_basis(n, t)
        th = 2 * np.pi * np.arange(n_soc) / n_soc
        E = nn + mu * (np.cos(th)[:, None] * t1 + np.sin(th)[:, None] * t2)
        E /= np.linalg.norm(E, axis=1, keepdims=True)
    else:
        E = friction_cone_edges(n, mu, int(row["num_edges"]), t)
    return np.stack([np.broadcast_to(p, E.shape), p - length * E], axis=1)


def draw_grasp(ax, tri: np.ndarray, contacts: pd.DataFrame, title: str = "",
               highlight: list[int] | None = None) -> None:  # noqa: ANN001 - Axes3D
    """Object surface, contacts (red) and friction cones on a 3-D axis."""
    size = float(np.max(tri.reshape(-1, 3).max(0) - tri.reshape(-1, 3).min(0)))
    faces = [t for t in tri]
    colours = ["tab:orange" if highlight and k in highlight else "lightsteelblue"
               for k in range(len(faces))]
    ax.add_collection3d(Poly3DCollection(faces, facecolors=colours, edgecolors="none",
                                         alpha=0.35))
    P = contacts[["px", "py", "pz"]].to_numpy(float)
    segs = [cone_segments(r, 0.45 * size) for _, r in contacts.iterrows()]
    if segs:
        ax.add_collection3d(Line3DCollection(np.concatenate(segs), colors="tab:green", lw=1))
        ax.scatter(*P.T, color="tab:red", s=18, depthshade=False)
    ends = np.concatenate([tri.reshape(-1, 3)] + [s.reshape(-1, 3) for s in segs])
    equal_axes_3d(ax, ends)
    ax.set_title(title, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_zticks([])


def _iteration(df: pd.DataFrame, which: str) -> pd.DataFrame:
    it = df["iteration"].min() if which == "first" else df["iteration"].max()
    return df[df["iteration"] == it]


def _facet_triangles(tri: np.ndarray, contacts: pd.DataFrame) -> list[int]:
    """Mesh triangles whose plane holds a contact (the contact facets of a polyhedron)."""
    out = []
    P = contacts[["px", "py", "pz"]].to_numpy(float)
    for k, t in enumerate(tri):
        n = np.cross(t[1] - t[0], t[2] - t[0])
        n /= np.linalg.norm(n)
        if np.any(np.abs((P - t[0]) @ n) < 1e-6):
            out.append(k)
    return out


def plot_fig5_8(tables: Path, figures: Path) -> Path:
    """Fig. 5-8: force-closure contacts on four geometries (top: second-order cones,
    bottom: linearized cones); a missing grasp is marked as not found."""
    fig = plt.figure(figsize=(13, 6.5))
    for r, cone in enumerate(("soc", "lin")):
        for c, obj in enumerate(GRID_OBJECTS):
            ax = fig.add_subplot(2, 4, 4 * r + c + 1, projection="3d")
            path = tables / f"force_closure_{obj}_{cone}_contacts.csv"
            tri = _mesh(tables, obj)
            if path.exists():
                df = pd.read_csv(path)
                title = f"{obj}, {_CONE_LABEL[cone]}\neps = {df['exact_eps'].iloc[0]:.3g}"
                draw_grasp(ax, tri, df, title)
            else:
                draw_grasp(ax, tri, pd.DataFrame(columns=["px", "py", "pz"]),
                           f"{obj}, {_CONE_LABEL[cone]}\nnot found")
    fig.suptitle("Fig. 5-8: force-closure grasps found by the sequential SDP (Eq. 5.27); "
                 "polyhedron facets not prescribed", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, figures, "fig5_8_force_closure_grid")


def _by(df: pd.DataFrame, sweep: str, key: str) -> pd.DataFrame:
    return df[df["sweep"] == sweep].sort_values(key)


def _scatter_median(ax, d: pd.DataFrame, x: str, y: str, label: str,
                    converged_only: bool = False) -> None:  # noqa: ANN001 - Axes
    """Every random start (hollow: did not converge) and the median per x."""
    ok = d["success"].astype(bool)
    ax.scatter(d[x][ok], d[y][ok], s=14, color="0.55", label="random starts")
    if (~ok).any():
        ax.scatter(d[x][~ok], d[y][~ok], s=14, facecolors="none", edgecolors="tab:red",
                   label="not converged")
    med = (d[ok] if converged_only else d).groupby(x)[y].median()
    ax.plot(med.index, med.to_numpy(), "o-", color="tab:blue", label=label)


def plot_fig5_9(tables: Path, figures: Path) -> Path:
    """Fig. 5-9: SDP calls against the number of contacts (30-facet polyhedron)."""
    d = _by(read_table(tables, "scaling"), "contacts", "num_contacts")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    _scatter_median(ax, d, "num_contacts", "num_sdp", "median (converged)", True)
    ax.set(xlabel="number of contacts", ylabel="SDP calls",
           title="Fig. 5-9: SDP calls vs contacts (30 facets)")
    ax.legend()
    fig.tight_layout()
    return save_figure(fig, figures, "fig5_9_scaling_contacts_sdp_calls")


def plot_fig5_10(tables: Path, figures: Path) -> Path:
    """Fig. 5-10: time per SDP against the number of contacts, with a linear fit."""
    d = _by(read_table(tables, "scaling"), "contacts", "num_contacts")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    _scatter_median(ax, d, "num_contacts", "time_per_sdp_s", "median")
    mean = d.groupby("num_contacts")["time_per_sdp_s"].mean()
    if len(mean) >= 2:
        k, b = np.polyfit(mean.index.to_numpy(float), mean.to_numpy(), 1)
        xs = np.array([mean.index.min(), mean.index.max()], float)
        ax.plot(xs, k * xs + b, "--", color="tab:red", label=f"fit: {k * 1e3:.0f} ms/contact")
    ax.set(xlabel="number of contacts", ylabel="time per SDP (s)", ylim=(0, None),
           title="Fig. 5-10: time per SDP vs contacts (Clarabel)")
    ax.legend()
    fig.tight_layout()
    return save_figure(fig, figures, "fig5_10_scaling_contacts_time")


def plot_fig5_11(tables: Path, figures: Path) -> Path:
    """Fig. 5-11: time per SDP and SDP calls against the number of facets (4 contacts)."""
    d = _by(read_table(tables, "scaling"), "facets", "num_facets")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    _scatter_median(axes[0], d, "num_facets", "time_per_sdp_s", "median")
    axes[0].set(xlabel="number of facets", ylabel="time per SDP (s)", ylim=(0, None))
    _scatter_median(axes[1], d, "num_facets", "num_sdp", "median (converged)", True)
    axes[1].set(xlabel="number of facets", ylabel="SDP calls", ylim=(0, None))
    for ax in axes:
        ax.legend()
    fig.suptitle("Fig. 5-11: scalability vs polyhedron facets (4 contacts)")
    fig.tight_layout()
    return save_figure(fig, figures, "fig5_11_scaling_facets")


def plot_alternation(tables: Path, figures: Path, case: str, obj: str, name: str,
                     titles: tuple[str, str]) -> Path:
    """Initial and optimized grasp of an optimization case side by side."""
    df = read_table(tables, f"{case}_contacts")
    tri = _mesh(tables, obj)
    fig = plt.figure(figsize=(10, 4.8))
    for k, which in enumerate(("first", "last")):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        d = _iteration(df, which)
        hl = _facet_triangles(tri, d) if obj == "polyhedron" else None
        draw_grasp(ax, tri, d, f"{titles[k]}\nexact eps = {d['exact_eps'].iloc[0]:.4g}, "
                   f"SOS bound = {d['sos_eps'].iloc[0]:.4g}", highlight=hl)
        ax.view_init(*_view_of(d) if obj == "sphere" else (25, -60))
    fig.tight_layout()
    return save_figure(fig, figures, name)


def _view_of(contacts: pd.DataFrame) -> tuple[float, float]:
    """(elevation, azimuth) looking along the normal of the contacts' best-fit plane, so no
    contact hides behind the object."""
    P = contacts[["px", "py", "pz"]].to_numpy(float)
    n = np.linalg.svd(P - P.mean(axis=0))[2][-1]
    n = n if n[2] >= 0 else -n
    return float(np.degrees(np.arcsin(np.clip(n[2], -1, 1)))), float(
        np.degrees(np.arctan2(n[1], n[0])))


def plot_epsilon_history(tables: Path, figures: Path, case: str, name: str,
                         title: str) -> Path:
    """SOS lower bound and exact epsilon of the incumbent per iteration (Fig. 5-16, 5-20);
    binary-search trial levels are marked (filled: accepted)."""
    it = read_table(tables, "iterations")
    d = it[it["case"] == case].sort_values("iteration")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(d["iteration"], d["exact_eps"], "o-", label="exact epsilon (qhull)")
    if (d["exact_eps_upper"] - d["exact_eps"]).abs().max() > 1e-12:
        ax.fill_between(d["iteration"], d["exact_eps"], d["exact_eps_upper"], alpha=0.2,
                        label="exact bracket (second-order cones)")
    ax.plot(d["iteration"], d["sos_eps"], "s--", label="SOS lower bound")
    if case == "polyhedron":
        t = d[d["iteration"] > 0]
        acc = t["accepted"].astype(bool)
        ax.scatter(t["iteration"][acc], t["trial_eps"][acc], marker="^", color="tab:green",
                   label="trial eps (BMI converged)")
        ax.scatter(t["iteration"][~acc], t["trial_eps"][~acc], marker="v",
                   facecolors="none", edgecolors="tab:red", label="trial eps (rejected)")
    ax.set(xlabel="iteration", ylabel="epsilon", title=title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, figures, name)


FIGURES = {
    "fig5_8": (plot_fig5_8, ["meshes"]),
    "fig5_9": (plot_fig5_9, ["scaling"]),
    "fig5_10": (plot_fig5_10, ["scaling"]),
    "fig5_11": (plot_fig5_11, ["scaling"]),
    "fig5_14_15": (lambda t, f: plot_alternation(
        t, f, "sphere_lin", "sphere", "fig5_14_15_sphere_alternation",
        ("Fig. 5-14: initial contacts", "Fig. 5-15: optimized contacts")),
        ["sphere_lin_contacts", "meshes"]),
    "fig5_16": (lambda t, f: plot_epsilon_history(
        t, f, "sphere_lin", "fig5_16_sphere_epsilon",
        "Fig. 5-16: epsilon per bilinear-alternation iteration"), ["iterations"]),
    "fig5_17": (lambda t, f: plot_alternation(
        t, f, "sphere_soc", "sphere", "fig5_17_sphere_soc_alternation",
        ("Fig. 5-17a: initial, second-order cones", "Fig. 5-17b: optimized")),
        ["sphere_soc_contacts", "meshes"]),
    "fig5_18_19": (lambda t, f: plot_alternation(
        t, f, "polyhedron", "polyhedron", "fig5_18_19_polyhedron_binary_search",
        ("Fig. 5-18: initial contacts (facets shaded)", "Fig. 5-19: optimized contacts")),
        ["polyhedron_contacts", "meshes"]),
    "fig5_20": (lambda t, f: plot_epsilon_history(
        t, f, "polyhedron", "fig5_20_polyhedron_epsilon",
        "Fig. 5-20: epsilon per binary-search step"), ["iterations"]),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every figure whose tables exist."""
    figs = dict(FIGURES)
    it = Path(tables) / "iterations.csv"
    if it.exists():  # the history figures need their case in iterations.csv
        cases = set(pd.read_csv(it)["case"])
        for key, case in (("fig5_16", "sphere_lin"), ("fig5_20", "polyhedron")):
            if case not in cases:
                figs.pop(key)
    return draw_available(figs, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "grasp")
