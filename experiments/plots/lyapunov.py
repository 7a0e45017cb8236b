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
    """V along the simulated runs, with rho."""
    traj, rho = read_table(tables, "trajectories"), _cert(tables)["rho"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, sim in zip(axes, ("events", "pybullet"), strict=True):
        d = traj[traj.simulator == sim]
        for _, run in d.groupby("run"):
            ax.plot(run.t, run.V, lw=0.5, alpha=0.5)
        ax.axhline(rho, color="k", ls="--", label=r"$\rho$")
        ax.set(title=f"{sim} ({d.run.nunique()} runs)", xlabel="t (s)", yscale="log")
    axes[0].set_ylabel("V(x(t))")
    axes[0].legend()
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


def _ellipse(ax, G: np.ndarray, i: int, j: int, **kw) -> None:  # noqa: ANN001 - Axes
    """The projection of ``{x^T G x <= 1}`` on coordinates (i, j): the ellipse of the
    2 x 2 block of ``G^{-1}`` (pseudo-inverse for a singular ``G``)."""
    C = np.linalg.pinv(G)[np.ix_([i, j], [i, j])]
    w, U = np.linalg.eigh(C)
    t = np.linspace(0, 2 * np.pi, 200)
    pts = U @ (np.sqrt(np.maximum(w, 0))[:, None] * np.vstack([np.cos(t), np.sin(t)]))
    ax.plot(pts[0], pts[1], **kw)


def plot_ellipsoid(tables: Path, figures: Path) -> Path:
    """The outer ellipsoid projected on (p0, pd0) and (p1, p2) with the final states."""
    cert, finals = _cert(tables), read_table(tables, "finals")
    G = np.asarray(cert["G_O"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for ax, (i, j, a, b) in zip(axes, ((0, 5, "p0", "pd0"), (1, 2, "p1", "p2")), strict=True):
        _ellipse(ax, G, i, j, color="C0", label=r"$x^T G_O x \leq 1$")
        ax.scatter(finals[a], finals[b], s=6, color="C3", label="final states (events)")
        ax.set(xlabel=a, ylabel=b)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"variant {cert['variant']}, trace G_O = {np.trace(G):.4g}")
    fig.tight_layout()
    return save_figure(fig, figures, "ellipsoid")


def plot_trace(tables: Path, figures: Path) -> Path:
    """trace G_O per alternation iteration per variant (successful SDPs)."""
    alt = read_table(tables, "alternation")
    ok = alt[(alt.status == "optimal") & np.isfinite(alt.trace_G)]
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, d in ok.groupby("variant"):
        best = d.groupby("iteration").trace_G.max()
        ax.plot(best.index, best.values, marker="o", label=name)
    ax.set(xlabel="iteration (0 = initial guess)", ylabel="trace G_O", yscale="log")
    ax.legend(fontsize=7)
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
