"""Figures of the arm + hand grasp (Sec. 5.3.5): Fig. 5-21/5-22 (initial and final grasp, two
views each) and Fig. 5-23 (the epsilon metric per iteration).

The grasps are matplotlib 3-D drawings in the object frame: the cylinder, the robot's links as
segments (``skeleton.csv``: arm grey, hand black), the fingertip contacts and their linearized
friction cones (``contacts.csv``). Fig. 5-23 draws the SOS bound and the exact metric (qhull)
of every accepted iteration (``iterations.csv``). Redraw from the tables with
``python -m experiments.plots.grasp_arm [results/grasp_arm]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from cwslib.contacts import Contact
from experiments.plots.common import (
    draw_available,
    equal_axes_3d,
    plt,
    read_table,
    redraw_main,
    save_figure,
)

__all__ = ["FIGURES", "plot_all", "plot_fig5_21", "plot_fig5_22", "plot_fig5_23"]

VIEWS = ((20.0, -60.0), (70.0, 30.0))  # (elevation, azimuth) of the two views
RADIUS, HALF_HEIGHT = 0.04, 0.1


BOX = 0.16  # half-side of the drawn cube about the object centre (m)


def _clip(a: np.ndarray, b: np.ndarray, h: float = BOX) -> tuple[np.ndarray, np.ndarray] | None:
    """The part of segment ``ab`` inside the cube ``|x|_inf <= h`` (Liang-Barsky), or None."""
    t0, t1, d = 0.0, 1.0, b - a
    for k in range(3):
        for p, q in ((-d[k], a[k] + h), (d[k], h - a[k])):
            if abs(p) < 1e-15:
                if q < 0:
                    return None
                continue
            t = q / p
            if p < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    return (a + t0 * d, a + t1 * d) if t0 < t1 else None


def _cylinder(ax, r: float, h: float) -> None:  # noqa: ANN001 - Axes3D
    th, z = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(-h, h, 2))
    ax.plot_surface(r * np.cos(th), r * np.sin(th), z, color="tab:orange", alpha=0.25,
                    linewidth=0)


def _cones(ax, rows: pd.DataFrame, scale: float = 0.03) -> None:  # noqa: ANN001 - Axes3D
    for _, c in rows.iterrows():
        p = c[["px", "py", "pz"]].to_numpy(float)
        con = Contact(p, c[["nx", "ny", "nz"]].to_numpy(float), float(c["mu"]),
                      int(c["num_edges"]), tangent=c[["tx", "ty", "tz"]].to_numpy(float))
        for e in con.edges:
            q = p - scale * e / np.linalg.norm(e)  # drawn outside the object
            ax.plot(*np.c_[p, q], color="tab:blue", lw=0.8)
        ax.scatter(*p, color="tab:red", s=18)


def _grasp(tables: Path, figures: Path, which: str, name: str, title: str) -> Path:
    contacts, skel = read_table(tables, "contacts"), read_table(tables, "skeleton")
    it = int(contacts["iteration"].min() if which == "initial" else contacts["iteration"].max())
    rows, segs = contacts[contacts["iteration"] == it], skel[skel["iteration"] == it]
    fig = plt.figure(figsize=(10, 5))
    for k, (elev, azim) in enumerate(VIEWS):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        _cylinder(ax, RADIUS, HALF_HEIGHT)
        for _, s in segs.iterrows():
            seg = _clip(s[["x0", "y0", "z0"]].to_numpy(float),
                        s[["x1", "y1", "z1"]].to_numpy(float))
            if seg is not None:  # the arm beyond the drawn cube is left out
                ax.plot(*np.c_[seg[0], seg[1]], color="grey" if s["part"] == "arm" else "black",
                        lw=1.5)
        _cones(ax, rows)
        equal_axes_3d(ax, np.array([[BOX] * 3, [-BOX] * 3]))
        ax.view_init(elev, azim)
        ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")
    eps = float(rows["exact_eps"].iloc[0])
    zbar = float(np.mean(np.abs(rows["pz"])))
    fig.suptitle(f"{title} (iteration {it}): eps = {eps:.4f}, mean |z| = {zbar:.3f} m")
    fig.tight_layout()
    return save_figure(fig, figures, name)


def plot_fig5_21(tables: Path, figures: Path) -> Path:
    """Fig. 5-21: the initial (tip) grasp from two views."""
    return _grasp(tables, figures, "initial", "fig5_21", "Fig. 5-21: initial grasp")


def plot_fig5_22(tables: Path, figures: Path) -> Path:
    """Fig. 5-22: the optimized grasp from two views."""
    return _grasp(tables, figures, "final", "fig5_22", "Fig. 5-22: optimized grasp")


def plot_fig5_23(tables: Path, figures: Path) -> Path:
    """Fig. 5-23: SOS bound and exact epsilon per accepted iteration, and the contact height."""
    df = read_table(tables, "iterations")
    df = df[df["accepted"].astype(bool)]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    ax.plot(df["iteration"], df["exact_eps"], "o-", label="exact (qhull)")
    ax.plot(df["iteration"], df["sos_eps"], "x--", label="SOS bound (Eq. 5.41)")
    ax.set(xlabel="iteration", ylabel="epsilon", title="Fig. 5-23: epsilon per iteration")
    ax.legend()
    bx.plot(df["iteration"], df["contact_height_m"], "o-", label="mean |z|")
    bx.plot(df["iteration"], df["contact_centroid_z_m"], "s--", label="mean z")
    bx.axhline(0.0, color="k", lw=0.5)
    bx.set(xlabel="iteration", ylabel="m", title="contact height on the cylinder")
    bx.legend()
    fig.tight_layout()
    return save_figure(fig, figures, "fig5_23")


FIGURES = {
    "fig5_21": (plot_fig5_21, ("contacts", "skeleton")),
    "fig5_22": (plot_fig5_22, ("contacts", "skeleton")),
    "fig5_23": (plot_fig5_23, ("iterations",)),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every figure whose tables exist."""
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "grasp_arm")
