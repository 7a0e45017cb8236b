"""Figures of the walls trajectory (thesis Sec. 5.5.2, Fig. 5-27 and 5-28).

``python -m experiments.plots.walls [results/walls]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving. A figure whose tables are absent is skipped.

Tables read (written by :mod:`experiments.walls`), per phase ``initial`` / ``optimized``:

* ``knots_<phase>.csv``: ``knot, t, com_*, kG_*, w_*, margin, certified_eps, ...``; the first
  knot is static, so its ``w_fz`` is ``m g``;
* ``contacts_<phase>.csv``: ``knot, contact, px, py, pz, nx, ny, nz, ..., max_force``;
* ``forces_<phase>.csv``: ``knot, contact, px, py, pz, fx, fy, fz``;
* ``skeleton_<phase>.csv``: ``knot, index, joint, parent, x, y, z`` (joint positions);
* ``scene.csv``: ``body, xmin, ymin, zmin, xmax, ymax, zmax`` (walls, floor boxes).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from experiments.plots.common import draw_available, redraw_main, save_figure  # noqa: E402

__all__ = ["FIGURES", "PHASES", "plot_fig5_27", "plot_fig5_28", "plot_com_cam", "plot_all"]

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
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return save_figure(fig, Path(figures), "fig5_27_margin")


def _draw_box(ax, lo: np.ndarray, hi: np.ndarray, color: str, alpha: float) -> None:  # noqa: ANN001
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    c = np.array([[a, b, d] for a in (0, 1) for b in (0, 1) for d in (0, 1)])
    V = lo + c * (hi - lo)
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    ax.add_collection3d(Poly3DCollection([V[f] for f in faces], facecolor=color, alpha=alpha,
                                         edgecolor="none"))


def plot_fig5_28(tables: Path, figures: Path, num: int = 4) -> Path:
    """Fig. 5-28: the robot at ``num`` knots (rows: phases) between the walls (clipped to the
    robot's neighbourhood), contact points and forces (red arrows, 0.5 m per m g)."""
    scene = _read(tables, "scene")
    skel0 = _read(tables, "skeleton_initial")
    knots = np.unique(np.linspace(0, skel0["knot"].max(), num).round().astype(int))
    walls = scene[scene.body.astype(str).str.endswith("wall")]
    y_out = float(np.abs(walls[["ymin", "ymax"]].to_numpy()).max())
    fig = plt.figure(figsize=(3.0 * len(knots), 6.6))
    for r, phase in enumerate(PHASES):
        skel = _read(tables, f"skeleton_{phase}")
        forces = _read(tables, f"forces_{phase}")
        mg = float(_read(tables, f"knots_{phase}")["w_fz"].iloc[0])
        for c, k in enumerate(knots):
            ax = fig.add_subplot(2, len(knots), r * len(knots) + c + 1, projection="3d")
            s = skel[skel.knot == k].set_index("index")
            f = forces[forces.knot == k]
            xc = float(s.x.mean())
            lo = np.array([xc - 0.6, -y_out, 0.0])
            hi = np.array([xc + 0.6, y_out, max(1.7, float(s.z.max()) + 0.1)])
            for _, row in walls.iterrows():
                blo = np.array([max(row.xmin, lo[0]), row.ymin, row.zmin])
                bhi = np.array([min(row.xmax, hi[0]), row.ymax, min(row.zmax, hi[2])])
                _draw_box(ax, blo, bhi, "tan", 0.25)
            for _, row in s.iterrows():
                if row.parent in s.index:
                    p = s.loc[row.parent]
                    ax.plot([p.x, row.x], [p.y, row.y], [p.z, row.z], color=_STYLE[phase][0],
                            lw=1.5)
            ax.scatter(f.px, f.py, f.pz, color="k", s=8)
            sc = 0.5 / mg
            ax.quiver(f.px, f.py, f.pz, sc * f.fx, sc * f.fy, sc * f.fz, color="tab:red", lw=1)
            ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
            ax.set_box_aspect(hi - lo)
            ax.view_init(elev=12, azim=-150)
            ax.set_title(f"{_STYLE[phase][1]}, knot {k}", fontsize=8)
            ax.tick_params(labelsize=5)
    fig.tight_layout()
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
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, Path(figures), "com_cam")


FIGURES = {
    "fig5_27": (plot_fig5_27, [f"knots_{p}" for p in PHASES]),
    "fig5_28": (plot_fig5_28, ["scene"] + [f"{t}_{p}" for t in ("skeleton", "forces", "knots")
                                           for p in PHASES]),
    "com_cam": (plot_com_cam, [f"knots_{p}" for p in PHASES]),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every figure whose tables exist."""
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "walls")
