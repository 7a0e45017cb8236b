"""Figures of the chapter-3 pipeline, drawn from its tables only.

``python -m experiments.plots.cws [results/cws]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from experiments.plots.common import read_table, redraw_main, save_figure

__all__ = ["plot_fig3_4", "plot_fig3_5", "plot_margins", "plot_all"]

_AXES = ["$f_x$ (N)", "$f_y$ (N)", "$f_z$ (N)", r"$\tau_x$ (Nm)", r"$\tau_y$ (Nm)",
         r"$\tau_z$ (Nm)"]


def _closed(df: pd.DataFrame, a: str, b: str) -> tuple[np.ndarray, np.ndarray]:
    return np.append(df[a].to_numpy(), df[a].iloc[0]), np.append(df[b].to_numpy(), df[b].iloc[0])


def _region(ax, df: pd.DataFrame, a: str, b: str, label: str | None = None,
            color: str = "tab:blue", alpha: float = 0.25) -> None:  # noqa: ANN001 - Axes
    """A filled polygon (columns ``a``, ``b``) with its outline."""
    ax.fill(*_closed(df, a, b), alpha=alpha, color=color, label=label)
    ax.plot(*_closed(df, a, b), color=color)


def plot_fig3_4(tables: Path, figures: Path) -> Path:
    """Fig. 3-4: CWS slice at the gravity wrench and the support region it maps to."""
    slc = read_table(tables, "fig3_4_slice")
    sup = read_table(tables, "fig3_4_support")
    contacts = read_table(tables, "contacts")
    feet = contacts[contacts["set"] == "flat_double_support"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.5))
    _region(ax1, slc, "tau_x", "tau_y", alpha=0.3)
    ax1.set(xlabel=_AXES[3], ylabel=_AXES[4], title=r"CWS slice at $f = (0, 0, mg)$, $\tau_z = 0$")
    ax1.axhline(0, color="0.7", lw=0.5)
    ax1.axvline(0, color="0.7", lw=0.5)
    ax2.fill(*_closed(sup, "x", "y"), alpha=0.25, color="tab:green", label="support region")
    ax2.plot(*_closed(slc, "x", "y"), "--", color="tab:blue",
             label=r"slice mapped: $(-\tau_y, \tau_x)/mg$")
    ax2.plot(feet["px"], feet["py"], "k.", label="foot contacts")
    ax2.set(xlabel="x (m)", ylabel="y (m)", title="Support region (convex hull of feet)")
    ax2.set_aspect("equal")
    ax2.legend(loc="lower left", fontsize=8)
    fig.suptitle("Fig. 3-4: the CWS slice equals the support region after scaling and rotation")
    fig.tight_layout()
    return save_figure(fig, figures, "fig3_4_cws_slice_support_region")


#: Units of the Q_w-norm of the chapter-3 runs (Q_w = I: forces in N and torques in N m
#: are added as numbers).
_QW_UNIT = r" ($Q_w = I$: N, N$\cdot$m)"


def _offset_label(i: int) -> str:
    """Axis ``i`` of the wrench, as an offset from the desired wrench."""
    name, unit = _AXES[i].rsplit(" ", 1)
    comp = name.strip("$")
    return rf"${comp} - (\dot h - w_g)_{comp[-1]}$ {unit}"


def plot_fig3_5(tables: Path, figures: Path) -> Path:
    """Fig. 3-5: the contacts, and a 2-D slice of the CWS with the margin ellipse."""
    slc = read_table(tables, "fig3_5_slice")
    ell = read_table(tables, "fig3_5_ellipse")
    wrench = read_table(tables, "fig3_5_wrench")
    contacts = read_table(tables, "contacts")
    cs = contacts[contacts["set"] == "blocks_hand"]
    axes = [i for i, v in enumerate(wrench["in_slice"]) if v]
    fig = plt.figure(figsize=(15, 4.8))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    P = cs[["px", "py", "pz"]].to_numpy()
    N = cs[["nx", "ny", "nz"]].to_numpy()
    bounded = cs["max_force"].notna().to_numpy()
    ax.scatter(*P[~bounded].T, color="tab:blue", label="foot contacts (cones)")
    ax.scatter(*P[bounded].T, color="tab:red", label="hand contact (bounded polytope)")
    ax.quiver(*P.T, *(0.15 * N).T, color="k", lw=0.8)
    ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)",
           title="Non-coplanar contacts (arrows: normals, 0.15 m)")
    ax.legend(fontsize=7, loc="upper left")
    ax2 = fig.add_subplot(1, 3, 2)
    bs = read_table(tables, "fig3_5_binding_slice")
    bc = read_table(tables, "fig3_5_binding_circle")
    _region(ax2, bs, "s", "t", label="CWS slice")
    ax2.plot(bc["s"], bc["t"], color="tab:orange", label=r"margin ball, radius $\epsilon$")
    ax2.plot(0, 0, "k*", ms=10, label=r"desired wrench $\dot h - w_g$")
    ax2.set_aspect("equal")
    eps = float(np.hypot(bc["s"], bc["t"]).max())
    ax2.set(xlabel=r"$u_1$: towards the binding facet, $\|w\|_{Q_w}$" + _QW_UNIT,
            ylabel=r"$u_2$: next facet, $\|w\|_{Q_w}$" + _QW_UNIT,
            title=f"Plane of the binding facets: margin $\\epsilon$ = {eps:.1f} (N, N$\\cdot$m)")
    ax2.legend(fontsize=7, loc="lower left")
    ax3 = fig.add_subplot(1, 3, 3)
    _region(ax3, slc, "s", "t", label="CWS slice")
    ax3.plot(*_closed(ell, "s", "t"), color="tab:orange", label="margin ellipsoid (section)")
    ax3.plot(0, 0, "k*", ms=10)
    ax3.set(xlabel=_offset_label(axes[0]), ylabel=_offset_label(axes[1]),
            title="Plane of two wrench axes")
    ax3.legend(fontsize=7, loc="lower left")
    fig.suptitle("Fig. 3-5: contact wrench set margin")
    fig.tight_layout()
    return save_figure(fig, figures, "fig3_5_cws_margin")


def plot_margins(tables: Path, figures: Path) -> Path:
    """Exact margin vs SOS bound and second-order-cone bracket, per contact set."""
    t = read_table(tables, "margins")
    x = np.arange(len(t))
    scale = t["margin"].abs().to_numpy()
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(x, t["margin"] / scale, "ko", label="Eq. (4.8), linearized (=1)")
    ax.plot(x, t["sos_eps"] / scale, "b_", ms=14, label="SOS bound, Eq. (5.19)")
    ax.vlines(x, t["soc_lower"] / scale, t["soc_upper"] / scale, color="tab:green", lw=3,
              label="second-order cone bracket")
    ax.plot(x, t["sos_soc_eps"] / scale, "g_", ms=14, label="SOS bound, Eq. (5.20)")
    ax.set_xticks(x, t["set"], rotation=70, fontsize=7)
    ax.set_ylabel("margin / |exact linearized margin|")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, figures, "margins_by_set")


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every chapter-3 figure."""
    figures.mkdir(parents=True, exist_ok=True)
    return [plot_fig3_4(tables, figures), plot_fig3_5(tables, figures),
            plot_margins(tables, figures)]


if __name__ == "__main__":
    redraw_main(plot_all, "cws")
