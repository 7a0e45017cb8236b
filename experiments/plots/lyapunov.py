"""Figures of the ``lyapunov`` pipeline, drawn from ``results/lyapunov/tables``.

``python -m experiments.plots.lyapunov [results/lyapunov]`` redraws them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from experiments.plots.common import draw_available, plt, read_table, redraw_main, save_figure

__all__ = ["plot_all", "FIGURES"]


def _cert(tables: Path) -> dict:
    return json.loads((Path(tables) / "certificate.json").read_text())


def plot_V(tables: Path, figures: Path) -> Path:
    """V along the simulated runs, with rho, on a linear axis (V has a linear term and can be
    negative); the title says where the runs start relative to rho."""
    traj, rho = read_table(tables, "trajectories"), _cert(tables)["rho"]
    start = traj.sort_values("t").groupby(["simulator", "run"]).V.first()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), sharey=True)
    for ax, sim in zip(axes, ("events", "pybullet"), strict=True):
        d = traj[traj.simulator == sim]
        for _, run in d.groupby("run"):
            ax.plot(run.t, run.V, lw=0.5, alpha=0.5)
        ax.axhline(rho, color="k", ls="--", label=rf"$\rho$ = {rho:.3g}")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set(title=f"{sim} ({d.run.nunique()} runs)", xlabel="t (s)")
    lo = min(float(traj.V.min()), 0.0)
    axes[0].set_ylim(lo - 0.05 * (rho - lo), rho + 0.1 * (rho - lo))
    axes[0].set_ylabel("V(x(t))")
    axes[0].legend(loc="upper right")
    outside = int((start > rho).sum())
    if outside == 0:
        where = ("every run starts inside " + r"$\{V \leq \rho\}$" + ", so the runs test that "
                 "the set is kept,\nnot that it attracts from V > rho")
    else:
        where = (f"{outside} of {len(start)} runs start outside " + r"$\{V \leq \rho\}$"
                 + " (boundary layer of the certified set),\nso they test that it attracts "
                 "from V > rho and is kept")
    fig.suptitle(f"V along the runs: {where}; start V in [{start.min():.3g}, "
                 f"{start.max():.3g}], min V = {traj.V.min():.3g}", fontsize=9)
    fig.axes[0].set_ylim(lo - 0.05 * (start.max() - lo), start.max() + 0.1 * (start.max() - lo))
    fig.tight_layout()
    return save_figure(fig, figures, "V_runs")


def plot_positions(tables: Path, figures: Path) -> Path:
    """Block and pusher positions over time for a few runs."""
    traj = read_table(tables, "trajectories")
    d = traj[traj.simulator == "events"]
    runs = sorted(d.run.unique())[:4]
    fig, axes = plt.subplots(len(runs), 1, figsize=(7, 2.2 * len(runs)), sharex=True,
                             squeeze=False)
    for ax, r in zip(axes[:, 0], runs, strict=True):
        run = d[d.run == r]
        for j, name in ((0, "block p0"), (1, "pusher p1"), (2, "pusher p2")):
            ax.plot(run.t, run[f"x{j}"], label=name)
        ax.set_ylabel(f"run {r} (m)")
    axes[0, 0].legend(ncol=3, fontsize=8)
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    return save_figure(fig, figures, "positions")


def _slice_ellipse(G: np.ndarray, centre: np.ndarray, i: int, j: int) -> np.ndarray | None:
    """The section of ``{x^T G x <= 1}`` by the plane through ``centre`` spanned by
    coordinates ``i, j`` (2 x 200 points), None when the plane misses it. A projection would
    be the ellipse of ``G^{-1}``: with a near-singular ``G`` it spans kilometres."""
    B = G[np.ix_([i, j], [i, j])]
    g = (G @ centre)[[i, j]]
    c = -np.linalg.solve(B, g)
    r2 = 1.0 - centre @ G @ centre + g @ np.linalg.solve(B, g)
    if r2 <= 0:
        return None
    w, U = np.linalg.eigh(B)
    t = np.linspace(0, 2 * np.pi, 200)
    pts = U @ (np.sqrt(r2 / w)[:, None] * np.vstack([np.cos(t), np.sin(t)]))
    return pts + (centre[[i, j]] + c)[:, None]


_UNIT = {"p0": "m", "p1": "m", "p2": "m", "pd0": "m/s", "zeta1": "N", "zeta2": "N"}


def plot_ellipsoid(tables: Path, figures: Path) -> Path:
    """Sections of the outer ellipsoid ``{x^T G_O x <= 1}`` (Eq. 6.12) through the mean final
    state, on (p0, pd0), (p1, p2) and (zeta1, zeta2), with the final states (event-driven
    runs) and the certified region's section (issue 25: the axes span the region, in physical
    units, not the near-singular directions of ``G_O``)."""
    cert, finals = _cert(tables), read_table(tables, "finals")
    G = np.asarray(cert["G_O"])
    region = cert.get("region")
    cols = list(finals.columns)
    mean = finals.mean().to_numpy()
    pairs = (("p0", "pd0"), ("p1", "p2"), ("zeta1", "zeta2"))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    for ax, (a, b) in zip(axes, pairs, strict=True):
        i, j = cols.index(a), cols.index(b)
        pts = _slice_ellipse(G, mean, i, j)
        if pts is not None:
            ax.plot(pts[0], pts[1], color="C0",
                    label=r"$x^T G_O x \leq 1$, section through the mean final state")
        if region is not None:
            Q, c = np.asarray(region["Q"]), np.asarray(region["center"])
            reg = _slice_ellipse(Q, mean - c, i, j)
            if reg is not None:
                reg = reg + c[[i, j]][:, None]
                ax.plot(reg[0], reg[1], color="0.4", ls="--",
                        label=f"certified region ({region['shape']}), same section")
                span = reg.max(axis=1) - reg.min(axis=1)
                ax.set_xlim(reg[0].min() - 0.05 * span[0], reg[0].max() + 0.05 * span[0])
                ax.set_ylim(reg[1].min() - 0.05 * span[1], reg[1].max() + 0.05 * span[1])
        ax.scatter(finals[a], finals[b], s=6, color="C3", label="final states (event runs)")
        ax.set(xlabel=f"{a} ({_UNIT[a]})", ylabel=f"{b} ({_UNIT[b]})")
        ax.ticklabel_format(useOffset=False)
        zoom = ax.inset_axes([0.63, 0.63, 0.35, 0.35])
        zoom.scatter(finals[a], finals[b], s=3, color="C3")
        zoom.set_title("final states, zoomed", fontsize=6)
        zoom.tick_params(labelsize=5)
    h, lab = axes[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=3, fontsize=8)
    w = np.linalg.eigvalsh(G)
    reach = (f"would reach {1 / np.sqrt(w[0]):.2g} (mixed units)" if w[0] > 0 else
             "would be unbounded (G_O is not positive definite)")
    fig.suptitle(f"variant {cert['variant']}: trace G_O = {np.trace(G):.4g}, eigenvalues "
                 f"{w[0]:.2g} to {w[-1]:.3g};\na projection {reach} along the weakest "
                 "eigenvector, so sections are drawn", fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return save_figure(fig, figures, "ellipsoid")


def _status(variants, name: str, verified=None) -> str:  # noqa: ANN001 - DataFrames or None
    """``certified`` or why not, from ``verified.csv`` (the full checks) and
    ``variants.csv`` (falsification, sealed region)."""
    if verified is not None and name in set(verified.variant):
        r = verified[verified.variant == name].iloc[0]
        return ("certified: passes every full check" if bool(r.certified)
                else f"not certified: fails {r.checks_failed}")
    if variants is None or name not in set(variants.variant):
        return "checks not recorded"
    r = variants[variants.variant == name].iloc[0]
    if bool(r.get("passes_quick_checks", False) is True):
        return "passes the quick checks"
    why = []
    if r.get("falsify_counterexamples", 0) > 0:
        why.append(f"{int(r['falsify_counterexamples'])} counterexamples")
    if r.get("region_covers_level") is False or r.get("region_covers_level") == "False":
        why.append("region not sealed")
    return "not certified" + (f": {', '.join(why)}" if why else "")


def plot_trace(tables: Path, figures: Path) -> Path:
    """trace G_O per alternation iteration per variant (successful SDPs), dashed for
    variants that are not certified; variants with only the initial guess are listed in the
    title, not drawn (their single point hides under the others')."""
    alt = read_table(tables, "alternation")
    path = Path(tables) / "variants.csv"
    variants = read_table(tables, "variants") if path.exists() else None
    vpath = Path(tables) / "verified.csv"
    verified = read_table(tables, "verified") if vpath.exists() else None
    ok = alt[(alt.status == "optimal") & np.isfinite(alt.trace_G)]
    fig, ax = plt.subplots(figsize=(8, 4.6))
    single = []
    for name, d in ok.groupby("variant"):
        best = d.groupby("iteration").trace_G.max()
        if len(best) < 2:
            single.append(name)
            continue
        status = _status(variants, name, verified)
        ax.plot(best.index, best.values, marker="o", ls="-" if status.startswith("certified")
                else "--", label=f"{name} ({status})")
    ax.set(xlabel="iteration (0 = initial guess)", ylabel="trace G_O")
    ax.legend(fontsize=7)
    note = "".join(f"\ninitial guess only: {n} ({_status(variants, n, verified)})"
                   for n in single if verified is not None and n in set(verified.variant))
    rest = [n for n in single if verified is None or n not in set(verified.variant)]
    note += f"\ninitial guess only, not verified: {', '.join(rest)}" if rest else ""
    ax.set_title("trace G_O per iteration (dashed: not certified, the growth is not a "
                 f"certified enlargement){note}", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, figures, "trace_G")


FIGURES = {
    "V_runs": (plot_V, ("trajectories",)),
    "positions": (plot_positions, ("trajectories",)),
    "ellipsoid": (plot_ellipsoid, ("finals",)),
    "trace_G": (plot_trace, ("alternation",)),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every figure whose tables exist."""
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "lyapunov")
