"""Figures of the grasp pipeline (thesis Sec. 5.3.5, Fig. 5-8 to 5-11 and 5-14 to 5-20).

``python -m experiments.plots.grasp [results/grasp]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving; a figure whose tables are absent is skipped.

Tables read (written by :mod:`experiments.grasp`):

* ``meshes.csv.gz``: ``object,triangle,x0,y0,z0,x1,..,z2``, the objects' surfaces;
* ``force_closure_<object>_<lin|soc>_contacts.csv``, ``sphere_lin_contacts.csv``,
  ``sphere_soc_contacts.csv``, ``polyhedron_contacts.csv``: ``iteration,contact,px,py,pz,
  nx,ny,nz,tx,ty,tz,mu,num_edges,sos_eps,exact_eps`` (``n`` the inward normal, ``t`` the
  tangent of edge 0, ``num_edges`` empty for a second-order cone);
* ``iterations.csv``: ``case,iteration,accepted,sos_eps,exact_eps,exact_eps_upper,trial_eps,..``;
* ``scaling.csv``: one row per sweep point of :mod:`experiments.grasp_scaling`;
* ``seeds.csv``: ``case,seed,metric,value``, the per-seed runs of :mod:`experiments.grasp_seeds`.

Friction cones are drawn outside the object, apex at the contact (forces push inward).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.ticker import FuncFormatter, MaxNLocator
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from cwslib.contacts import friction_cone_edges
from cwslib.geometry import tangent_basis
from cwslib.grasp.examples import POLYHEDRON_Q_W, SPHERE_Q_W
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
    "contact_changes",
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


def _mm_axes(ax) -> None:  # noqa: ANN001 - Axes3D
    """Ticks in millimetres on the three axes (the objects are a few centimetres)."""
    mm = FuncFormatter(lambda v, _: f"{1e3 * v:.0f}")
    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
        axis.set_major_locator(MaxNLocator(4))
        axis.set_major_formatter(mm)
        axis.set_tick_params(labelsize=6, pad=0)
        axis.set_label_text(f"{name} (mm)", fontsize=7)
        axis.labelpad = -4


def _shaded(tri: np.ndarray, colours: list[str]) -> np.ndarray:
    """Face colours lit from the upper left (Lambert, plus ambient), so a sphere reads as a
    sphere and not as a disk."""
    from matplotlib.colors import to_rgb

    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-15)
    n *= np.sign(np.sum(n * (tri.mean(axis=1) - tri.reshape(-1, 3).mean(0)), axis=1))[:, None]
    light = np.array([-0.4, -0.5, 0.77])
    k = 0.45 + 0.55 * np.clip(n @ (light / np.linalg.norm(light)), 0.0, 1.0)
    return np.array([np.array(to_rgb(c)) * kk for c, kk in zip(colours, k, strict=True)])


def draw_grasp(ax, tri: np.ndarray, contacts: pd.DataFrame, title: str = "",
               highlight: list[int] | None = None,
               before: pd.DataFrame | None = None,
               limits: np.ndarray | None = None) -> None:  # noqa: ANN001 - Axes3D
    """Object surface (shaded), contacts (red) and friction cones on a 3-D axis with mm
    ticks; ``before``: earlier contacts (same ``contact`` ids) drawn hollow, with an arrow
    to where each moved; ``limits``: points whose box sets the axes (shared by panels)."""
    size = float(np.max(tri.reshape(-1, 3).max(0) - tri.reshape(-1, 3).min(0)))
    faces = [t for t in tri]
    colours = ["tab:orange" if highlight and k in highlight else "lightsteelblue"
               for k in range(len(faces))]
    ax.add_collection3d(Poly3DCollection(faces, facecolors=_shaded(tri, colours),
                                         edgecolors="none", alpha=0.45))
    P = contacts[["px", "py", "pz"]].to_numpy(float)
    segs = [cone_segments(r, 0.45 * size) for _, r in contacts.iterrows()]
    if segs:
        ax.add_collection3d(Line3DCollection(np.concatenate(segs), colors="tab:green", lw=1))
        ax.scatter(*P.T, color="tab:red", s=18, depthshade=False)
    if before is not None and not before.empty:
        B = before.set_index("contact").loc[contacts["contact"], ["px", "py", "pz"]]
        B = B.to_numpy(float)
        ax.scatter(*B.T, facecolors="none", edgecolors="k", s=22, depthshade=False)
        moved = np.linalg.norm(P - B, axis=1) > 1e-4
        if moved.any():
            ax.quiver(*B[moved].T, *(P - B)[moved].T, color="k", lw=1.6,
                      arrow_length_ratio=0.3)
    ends = np.concatenate([tri.reshape(-1, 3)] + [s.reshape(-1, 3) for s in segs])
    equal_axes_3d(ax, ends if limits is None else limits)
    ax.set_title(title, fontsize=9)
    _mm_axes(ax)


def contact_changes(first: pd.DataFrame, last: pd.DataFrame,
                    tri: np.ndarray | None = None) -> str:
    """What changed between two iterations' contacts: each contact's displacement (mm) and,
    when ``tri`` is a polyhedron mesh, whether any contact changed facet."""
    a = first.set_index("contact").sort_index()
    b = last.set_index("contact").sort_index()
    d = 1e3 * np.linalg.norm(b[["px", "py", "pz"]].to_numpy(float)
                             - a[["px", "py", "pz"]].to_numpy(float), axis=1)
    if np.all(d < 0.1):
        text = "no contact moved (all < 0.1 mm)"
    else:
        text = "contacts moved " + ", ".join(f"{v:.1f}" for v in d) + " mm"
    if tri is not None:
        na, nb = a[["nx", "ny", "nz"]].to_numpy(float), b[["nx", "ny", "nz"]].to_numpy(float)
        switched = int(np.sum(np.einsum("ij,ij->i", na, nb) < 1 - 1e-9))
        text += ("; every contact stays on its initial facet" if switched == 0
                 else f"; {switched} contact(s) changed facet")
    return text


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
                eps = df["exact_eps"].iloc[0]
                title = f"{obj}, {_CONE_LABEL[cone]}\nexact $\\epsilon$ = {eps:.3g}"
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


def _soc_exact(tables: Path, case: str) -> dict[int, float]:
    """``iteration -> exact_soc_eps`` of ``<case>_exact.csv`` (the exact second-order-cone
    epsilon from its support function), empty when the table is absent."""
    path = Path(tables) / f"{case}_exact.csv"
    if not path.exists():
        return {}
    d = pd.read_csv(path)
    return dict(zip(d["iteration"].astype(int), d["exact_soc_eps"].astype(float), strict=True))


def _eps_label(d: pd.DataFrame, exact: dict[int, float]) -> str:
    """``exact eps = .., SOS bound = ..`` of one iteration's contacts; with the exact
    second-order-cone value when known (the table's ``exact_eps`` is then the bracket's
    lower end)."""
    it, lo, sos = int(d["iteration"].iloc[0]), d["exact_eps"].iloc[0], d["sos_eps"].iloc[0]
    if it in exact:
        return (f"exact $\\epsilon$ = {exact[it]:.5g} (bracket lower end {lo:.4g}), "
                f"SOS bound = {sos:.5g}")
    return f"exact $\\epsilon$ = {lo:.4g}, SOS bound = {sos:.4g}"


def plot_alternation(tables: Path, figures: Path, case: str, obj: str, name: str,
                     titles: tuple[str, str]) -> Path:
    """Initial and optimized grasp of an optimization case side by side; the optimized panel
    shows the initial contacts hollow with arrows, and says what changed."""
    exact = _soc_exact(tables, case)
    df = read_table(tables, f"{case}_contacts")
    tri = _mesh(tables, obj)
    first, last = _iteration(df, "first"), _iteration(df, "last")
    view = _view_of(last) if obj == "sphere" else _view_outward(last)
    if obj == "sphere":  # from above a sphere is a disk: at most 35 deg of elevation
        view = (float(np.clip(view[0], -35.0, 35.0)), view[1])
    size = float(np.max(np.ptp(tri.reshape(-1, 3), axis=0)))
    limits = np.concatenate([tri.reshape(-1, 3)] + [cone_segments(r, 0.45 * size).reshape(
        -1, 3) for d in (first, last) for _, r in d.iterrows()])  # one box for both panels
    fig = plt.figure(figsize=(10, 5.2))
    for k, d in enumerate((first, last)):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        hl = _facet_triangles(tri, d) if obj == "polyhedron" else None
        draw_grasp(ax, tri, d, f"{titles[k]}\n{_eps_label(d, exact)}", highlight=hl,
                   before=first if k == 1 else None, limits=limits)
        ax.view_init(*view)
    change = contact_changes(first, last, tri if obj == "polyhedron" else None)
    note = (f"Initial (iteration {int(first['iteration'].iloc[0])}) to optimized (iteration "
            f"{int(last['iteration'].iloc[0])}): {change}. Right: the initial contacts hollow, "
            "black arrows to the optimized ones"
            + ("; the contact facets shaded." if obj == "polyhedron" else "."))
    fig.text(0.5, 0.015, textwrap.fill(note, 150), ha="center", va="bottom", fontsize=8)
    fig.subplots_adjust(left=0.0, right=1.0, top=0.88, bottom=0.1, wspace=0.05)
    return save_figure(fig, figures, name)


def _view_outward(contacts: pd.DataFrame) -> tuple[float, float]:
    """(elevation, azimuth) looking at the contacts along their mean outward normal (the
    table's normals point inward), raised by 25 and turned by 35 degrees (a 3/4 view)."""
    n = -contacts[["nx", "ny", "nz"]].to_numpy(float).mean(axis=0)
    if np.linalg.norm(n[:2]) < 1e-9:
        return 25.0, -60.0
    return 25.0, float(np.degrees(np.arctan2(n[1], n[0]))) - 35.0


def _view_of(contacts: pd.DataFrame) -> tuple[float, float]:
    """(elevation, azimuth) looking along the normal of the contacts' best-fit plane, so no
    contact hides behind the object."""
    P = contacts[["px", "py", "pz"]].to_numpy(float)
    n = np.linalg.svd(P - P.mean(axis=0))[2][-1]
    n = n if n[2] >= 0 else -n
    return float(np.degrees(np.arcsin(np.clip(n[2], -1, 1)))), float(
        np.degrees(np.arctan2(n[1], n[0])))


def _q_w_label(Q_w: np.ndarray) -> str:
    """Y label naming the metric: the largest eps whose ball ``w^T Q_w w <= eps^2`` lies in
    the grasp's wrench set (Eq. 5.39)."""
    d = ", ".join(f"{v:g}" for v in np.diag(Q_w))
    return ("$\\epsilon$-ball metric $\\epsilon$ (Eq. 5.39): the largest ball\n"
            "$w^T Q_w w \\leq \\epsilon^2$ inside the grasp's wrench set,\n"
            f"$Q_w$ = diag({d})")


def _binary_search_title(d: pd.DataFrame) -> str:
    """What each accepted step was: a converged BMI (Algorithm 2) or this workspace's facet
    move, and the epsilon before the first facet move (Algorithm 2 alone)."""
    t = d[d["iteration"] > 0]
    acc = t["accepted"].astype(bool)
    status = t["bmi_status"].fillna("").astype(str)
    bmi, move = acc & (status == "converged"), acc & (status == "facet_move")
    moves = ", ".join(str(int(i)) for i in t["iteration"][move])
    first = int(t["iteration"][move].min()) if move.any() else None
    alone = d[d["iteration"] < first]["exact_eps"].iloc[-1] if first else d["exact_eps"].iloc[-1]
    return (f"Fig. 5-20: diamond grasp, $\\epsilon$ per binary-search step: {acc.sum()} of "
            f"{len(t)} levels accepted, {bmi.sum()} by a converged BMI"
            + (f", {move.sum()} by the facet move added here (step {moves})" if moves else "")
            + f"\nincumbent $\\epsilon$ {d['exact_eps'].iloc[0]:.4g} → "
            f"{d['exact_eps'].iloc[-1]:.4g}"
            + (f" (Algorithm 2 alone, before the facet move: {alone:.4g})" if moves else ""))


def plot_epsilon_history(tables: Path, figures: Path, case: str, name: str,
                         title: str | None = None, Q_w: np.ndarray | None = None) -> Path:
    """SOS lower bound and exact epsilon of the incumbent per iteration (Fig. 5-16, 5-20),
    and their gap on a log scale; binary-search trial levels are marked (filled: accepted).
    A gap below zero (the SOS bound above the exact value, within solver tolerance) is
    drawn hollow at its absolute value."""
    it = read_table(tables, "iterations")
    d = it[it["case"] == case].sort_values("iteration")
    fig, (ax, gx) = plt.subplots(1, 2, figsize=(11, 4.4), width_ratios=[1.5, 1])
    ax.plot(d["iteration"], d["exact_eps"], "o-", label="exact $\\epsilon$ (qhull, Appendix)")
    if (d["exact_eps_upper"] - d["exact_eps"]).abs().max() > 1e-12:
        ax.fill_between(d["iteration"], d["exact_eps"], d["exact_eps_upper"], alpha=0.2,
                        label="exact bracket (second-order cones)")
    soc = (d["exact_eps_upper"] - d["exact_eps"]).abs().max() > 1e-12
    ax.plot(d["iteration"], d["sos_eps"], "s--",
            label=f"SOS lower bound, Eq. ({'5.42' if soc else '5.41'})")
    if case == "polyhedron":
        t = d[d["iteration"] > 0]
        acc = t["accepted"].astype(bool)
        status = t["bmi_status"].fillna("").astype(str)
        bmi, move = acc & (status != "facet_move"), acc & (status == "facet_move")
        ax.scatter(t["iteration"][bmi], t["trial_eps"][bmi], marker="^", color="tab:green",
                   label="trial level (BMI converged: accepted)")
        if move.any():
            ax.scatter(t["iteration"][move], t["exact_eps"][move], marker="D", s=60,
                       facecolors="none", edgecolors="tab:orange", lw=1.5,
                       label="facet move (added here, not Algorithm 2)")
        ax.scatter(t["iteration"][~acc], t["trial_eps"][~acc], marker="v",
                   facecolors="none", edgecolors="tab:red",
                   label="trial level (BMI not converged: rejected)")
    ax.set_xlabel("iteration")
    ax.set_ylabel(_q_w_label(Q_w) if Q_w is not None else "epsilon", fontsize=8)
    ax.legend(fontsize=8)
    gap = (d["exact_eps"] - d["sos_eps"]).to_numpy(float)
    x = d["iteration"].to_numpy()
    floor = 1e-12
    below = gap >= 0
    if below.any():
        gx.semilogy(x[below], np.maximum(gap[below], floor), "o", color="tab:purple",
                    label="exact - SOS (bound below)")
    if (~below).any():
        gx.semilogy(x[~below], np.maximum(-gap[~below], floor), "o", mfc="none",
                    color="tab:red", label="SOS - exact (bound above, tolerance)")
    gx.set(xlabel="iteration", ylabel="|exact $\\epsilon$ - SOS bound|",
           yscale="log", title=f"gap: max {np.max(np.abs(gap)):.2g} "
           f"(relative {np.max(np.abs(gap) / np.abs(d['exact_eps'].to_numpy(float))):.2g})")
    gx.grid(alpha=0.3, which="both")
    gx.legend(fontsize=8)
    fig.suptitle(title or _binary_search_title(d), fontsize=10)
    fig.tight_layout()
    return save_figure(fig, figures, name)


#: Panels of the per-seed figure: (case, metric, label, rule of its claim row); eps panels
#: give the rule relative to the even-grasp optimum, which the figure does not draw.
SEED_PANELS = (
    ("force_closure", "force_closure.found_count", "grasps found of 8", (">=", 8.0)),
    ("sphere_lin_thesis", "sphere_lin_thesis.contact_angle_spread_deg",
     "sphere, thesis step 2: angle spread (deg)", ("<=", 5.0)),
    ("sphere_lin_thesis", "sphere_lin_thesis.eps_final",
     "sphere, thesis step 2: final eps (rule >= 0.98 x even optimum)", None),
    ("sphere_lin", "sphere_lin.contact_angle_spread_deg", "sphere, ours: angle spread (deg)",
     ("<=", 5.0)),
    ("sphere_lin", "sphere_lin.eps_final", "sphere, ours: final eps (rule >= 0.98 x optimum)",
     None),
    ("polyhedron", "polyhedron.facets_changed_by_bmi", "diamond, Alg. 2: facets changed",
     (">=", 1.0)),
    ("polyhedron", "polyhedron.eps_ratio_by_bmi", "diamond, Alg. 2: eps final / initial",
     (">=", 1.05)),
    ("polyhedron", "polyhedron.contact_resultant_by_bmi",
     "diamond, Alg. 2: contact resultant final / initial", ("<=", 1.0)),
    ("polyhedron", "polyhedron.facets_changed", "diamond, ours (facet move): facets changed",
     (">=", 1.0)),
)


def plot_seeds(tables: Path, figures: Path) -> Path:
    """Every per-seed run of the sequential-SDP cases (seed 0, the pipeline's own start, in
    black), the median (the value the claim rows are judged on) and the rule."""
    df = read_table(tables, "seeds")
    panels = [p for p in SEED_PANELS if ((df["case"] == p[0]) & (df["metric"] == p[1])).any()]
    ncol = 3
    nrow = max(1, -(-len(panels) // ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 2.8 * nrow), squeeze=False)
    for ax, (case, metric, label, rule) in zip(axes.flat, panels, strict=False):
        d = df[(df["case"] == case) & (df["metric"] == metric)].sort_values("seed")
        v = pd.to_numeric(d["value"]).to_numpy(float)
        seeds = d["seed"].to_numpy(int)
        ax.scatter(seeds, v, color=np.where(seeds == 0, "black", "tab:blue"), zorder=3)
        med = float(np.median(v))
        ax.axhline(med, color="tab:blue", lw=1, ls="--", label=f"median {med:.4g}")
        if rule is not None:
            op, t = rule
            ok = int(np.sum(v >= t) if op == ">=" else np.sum(v <= t))
            ax.axhline(t, color="tab:red", lw=1, label=f"rule {op} {t:g}: {ok} of {len(v)}")
        ax.set_title(textwrap.fill(label, 42), fontsize=9)
        ax.set_xlabel("seed (0: the pipeline's start)", fontsize=8)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.suptitle("Per-seed runs of the sequential-SDP cases (claims judged on the median)",
                 fontsize=10)
    fig.tight_layout()
    return save_figure(fig, figures, "seeds")


FIGURES = {
    "fig5_8": (plot_fig5_8, ["meshes"]),
    "fig5_9": (plot_fig5_9, ["scaling"]),
    "fig5_10": (plot_fig5_10, ["scaling"]),
    "fig5_11": (plot_fig5_11, ["scaling"]),
    "seeds": (plot_seeds, ["seeds"]),
    "fig5_14_15": (lambda t, f: plot_alternation(
        t, f, "sphere_lin", "sphere", "fig5_14_15_sphere_alternation",
        ("Fig. 5-14: initial contacts", "Fig. 5-15: optimized contacts")),
        ["sphere_lin_contacts", "meshes"]),
    "fig5_16": (lambda t, f: plot_epsilon_history(
        t, f, "sphere_lin", "fig5_16_sphere_epsilon",
        "Fig. 5-16: sphere grasp (linearized cones), $\\epsilon$-ball metric per "
        "bilinear-alternation iteration: SOS lower bound vs exact", SPHERE_Q_W),
        ["iterations"]),
    "fig5_17": (lambda t, f: plot_alternation(
        t, f, "sphere_soc", "sphere", "fig5_17_sphere_soc_alternation",
        ("Fig. 5-17a: initial, second-order cones", "Fig. 5-17b: optimized")),
        ["sphere_soc_contacts", "meshes"]),
    "fig5_18_19": (lambda t, f: plot_alternation(
        t, f, "polyhedron", "polyhedron", "fig5_18_19_polyhedron_binary_search",
        ("Fig. 5-18: initial contacts (facets shaded)", "Fig. 5-19: optimized contacts")),
        ["polyhedron_contacts", "meshes"]),
    "fig5_20": (lambda t, f: plot_epsilon_history(
        t, f, "polyhedron", "fig5_20_polyhedron_epsilon", None, POLYHEDRON_Q_W),
        ["iterations"]),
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
