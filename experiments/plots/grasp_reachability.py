"""Figures of the reachability pipeline (thesis Sec. 5.3.5, Fig. 5-12 and 5-13).

``python -m experiments.plots.grasp_reachability [results/grasp_reachability]`` redraws
``<root>/figures`` from ``<root>/tables`` without solving.

Tables read (written by :mod:`experiments.grasp_reachability`):

* ``targets.csv``: ``target,x,y,z,status,sdp_calls,time_s,fk_error_m,ipopt_reached,
  boundary_distance_m,q_*`` (status reachable / unreachable / unknown);
* ``boundary.csv``: ``azimuth,elevation,radius,x,y,z``, the IPOPT reach-boundary grid.

Fig. 5-12: reachable green, unreachable red, unknown blue; a 3-D scatter of every target and a
2-D slice (a slab through the box centre, normal to y) with the IPOPT boundary (the zero level
of ``boundary_distance_m``) so the thin unknown layer shows. Fig. 5-13: the histogram of SDP
calls of the reachable targets.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from experiments.plots.common import (  # noqa: E402
    draw_available,
    equal_axes_3d,
    redraw_main,
    save_figure,
)

__all__ = ["COLORS", "FIGURES", "plot_all", "plot_fig5_12", "plot_fig5_13", "slab"]

COLORS = {"reachable": "tab:green", "unreachable": "tab:red", "unknown": "tab:blue"}
"""The thesis's colours of the three outcomes."""


def slab(df: pd.DataFrame, axis: str = "y", half_width: float | None = None) -> pd.DataFrame:
    """Targets within ``half_width`` of the mid-plane of the box along ``axis`` (default:
    2.5 % of the box side, at least 5 targets' worth)."""
    mid = 0.5 * (df[axis].min() + df[axis].max())
    hw = half_width if half_width is not None else 0.025 * float(np.ptp(df[axis]) or 1.0)
    return df[np.abs(df[axis] - mid) <= hw]


def _scatter3d(ax, df: pd.DataFrame) -> None:  # noqa: ANN001 - Axes3D
    for status, color in COLORS.items():
        d = df[df["status"] == status]
        big = status == "unknown"
        ax.scatter(d["x"], d["y"], d["z"], s=20 if big else 2, c=color, depthshade=False,
                   edgecolors="k" if big else "none", linewidths=0.5, zorder=5 if big else 1,
                   label=f"{status} ({len(d)})")
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    equal_axes_3d(ax, df[["x", "y", "z"]].to_numpy())
    ax.legend(loc="upper left", fontsize=7)


def _slice(ax, df: pd.DataFrame) -> None:  # noqa: ANN001 - Axes
    s = slab(df)
    for status, color in COLORS.items():
        d = s[s["status"] == status]
        ax.scatter(d["x"], d["z"], s=14 if status == "unknown" else 6, c=color,
                   label=status, zorder=3 if status == "unknown" else 2)
    ok = s["boundary_distance_m"].notna()
    if ok.sum() >= 6 and (s["boundary_distance_m"] > 0).any() and (
            s["boundary_distance_m"] < 0).any():
        ax.tricontour(s.loc[ok, "x"], s.loc[ok, "z"], s.loc[ok, "boundary_distance_m"],
                      levels=[0.0], colors="k", linewidths=1.0)
        ax.plot([], [], "k-", lw=1.0, label="IPOPT reach boundary")
    y0 = round(0.5 * (df["y"].min() + df["y"].max()), 2) + 0.0  # no "-0.00"
    ax.set(xlabel="x [m]", ylabel="z [m]", aspect="equal",
           xlim=(df["x"].min(), df["x"].max()), ylim=(df["z"].min(), df["z"].max()),
           title=f"slice y = {y0:+.2f} ± {0.025 * np.ptp(df['y']):.3f} m ({len(s)} targets)")
    ax.legend(loc="lower left", fontsize=7)


def plot_fig5_12(tables: Path, figures: Path) -> Path:
    """Fig. 5-12: the outcome of every target (3-D) and a slice through the box."""
    df = pd.read_csv(Path(tables) / "targets.csv")
    fig = plt.figure(figsize=(12, 5.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    _scatter3d(ax, df)
    ax.set_title("Fig. 5-12: IK as BMIs, outcome per target")
    _slice(fig.add_subplot(1, 2, 2), df)
    fig.tight_layout()
    return save_figure(fig, Path(figures), "fig5_12_reachability")


#: SDP calls drawn one bar each; larger counts go into one overflow bar (nothing clipped)
_CALLS_SHOWN = 20


def _calls_histogram(ax, calls: np.ndarray, label: str, color: str) -> None:  # noqa: ANN001
    """Unit bars for 1 .. :data:`_CALLS_SHOWN` SDP calls and one overflow bar, as shares of
    the reachable targets, with both readings of "within 5" in the legend."""
    n = _CALLS_SHOWN
    counts = np.array([np.sum(calls == k) for k in range(1, n + 1)] + [np.sum(calls > n)])
    ax.bar(np.arange(1, n + 2), counts / len(calls), width=0.8, color=color, edgecolor="k",
           lw=0.3, label=(f"{label}: {len(calls)} reachable, at most 5 calls "
                          f"{100 * np.mean(calls <= 5):.1f} %, fewer than 5 "
                          f"{100 * np.mean(calls < 5):.1f} %, max {calls.max()}"))


def plot_fig5_13(tables: Path, figures: Path) -> Path:
    """Fig. 5-13: histogram of the SDP calls of the reachable targets: this workspace's
    formulation (``targets.csv``) and, when present, the thesis formulation
    (``thesis_formulation.csv``); the last bar holds every count above 20."""
    df = pd.read_csv(Path(tables) / "targets.csv")
    cases = [("with ik.axis_cuts", df, "tab:green")]
    thesis = Path(tables) / "thesis_formulation.csv"
    if thesis.exists():
        cases.append(("thesis formulation", pd.read_csv(thesis), "tab:purple"))
    fig, axes = plt.subplots(len(cases), 1, figsize=(9, 3.2 * len(cases)), sharex=True,
                             squeeze=False)
    for ax, (label, d, color) in zip(axes[:, 0], cases, strict=True):
        calls = d.loc[d["status"] == "reachable", "sdp_calls"].to_numpy()
        if len(calls):
            _calls_histogram(ax, calls, label, color)
        ax.axvline(5.5, color="k", ls="--", lw=0.8)
        ax.set_ylabel("share of reachable targets")
        ax.legend(fontsize=8, loc="upper right")
    ax = axes[-1, 0]
    ticks = list(range(1, _CALLS_SHOWN + 1, 2)) + [_CALLS_SHOWN + 1]
    ax.set_xticks(ticks, [str(t) for t in ticks[:-1]] + [f"> {_CALLS_SHOWN}"])
    ax.set_xlabel("SDP calls (dashed: 5)")
    fig.suptitle("Fig. 5-13: SDP calls of the targets the sequential SDP solved "
                 "(thesis: 81.36 % within 5)")
    fig.tight_layout()
    return save_figure(fig, Path(figures), "fig5_13_sdp_calls")


FIGURES = {
    "fig5_12": (plot_fig5_12, ("targets",)),
    "fig5_13": (plot_fig5_13, ("targets",)),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every figure whose tables exist."""
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "grasp_reachability")
