"""Figures of the chapter-4 pipeline (thesis Sec. 4.3, Fig. 4-5 to 4-16), drawn from its tables.

``python -m experiments.plots.walking [results/walking]`` redraws ``<root>/figures`` from
``<root>/tables`` without solving. A figure whose tables are absent (its ground was not
selected in the config) is skipped.

Tables read (written by :mod:`experiments.walking`): ``<ground>_<planner>.csv`` (per knot),
``<ground>_contacts.csv`` (active sole corners per knot), ``<ground>_footsteps.csv``,
``terrain_blocks.csv`` and ``<ground>_<planner>_worst_forces.csv``.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from cwslib.contacts import friction_cone_edges  # noqa: E402
from cwslib.geometry import tangent_basis  # noqa: E402
from cwslib.planning.footsteps import Block, rectangle_corners, surface_rotation  # noqa: E402
from experiments.plots.common import draw_available, redraw_main, save_figure  # noqa: E402

__all__ = [
    "PLANNERS",
    "FIGURES",
    "double_support_intervals",
    "sole_corners",
    "block_faces",
    "friction_cone_faces",
    "plot_fig4_5",
    "plot_fig4_6",
    "plot_fig4_7",
    "plot_fig4_8",
    "plot_fig4_9",
    "plot_fig4_10a",
    "plot_fig4_10b",
    "plot_fig4_11",
    "plot_fig4_12",
    "plot_fig4_13",
    "plot_fig4_14",
    "plot_fig4_15",
    "plot_fig4_16",
    "plot_all",
    "zmp_height_overshoot",
    "HUMAN_CAM",
]

log = logging.getLogger(__name__)

PLANNERS = ("cws_polytope", "cws_ellipsoid", "zmp")
_CWS = PLANNERS[:2]
_STYLE = {
    "cws_polytope": {"color": "tab:blue", "label": "CWS planner, polytope CoM region"},
    "cws_ellipsoid": {"color": "tab:orange", "label": "CWS planner, ellipsoidal CoM region"},
    "zmp": {"color": "0.3", "ls": "--", "label": "ZMP planner"},
}
_SIDE_COLOR = {"left": "tab:green", "right": "tab:purple"}
_DOUBLE_SUPPORT_CONTACTS = 8  # four sole corners per foot, both feet down
_MARGIN_LABEL = r"CWS margin $\epsilon$ (N)"
_CAM_LABEL = r"normalized CAM $\|k_G\| / (M V H)$"
#: Human walking, each axis of the normalized CAM (Popovic, Hofmann & Herr, ICRA 2004).
HUMAN_CAM = 0.02
_HUMAN_LABEL = (r"human walking: $|k_G| / (M V H) < 0.02$ per axis (Popovic, Hofmann & Herr, "
                "ICRA 2004;\nsame normalization as Herr & Popovic 2008, the thesis's Fig. 4-3); "
                "our curves are the Euclidean norm, at least each axis")
_CONE_HEIGHT = 0.12  # m, friction cones drawn at the sole corners
_ARROW_LENGTH = 0.25  # m, the largest contact force in a force figure
_DPI = 120


# ----------------------------------------------------------------------------- tables
def _csv(tables: Path, name: str) -> pd.DataFrame:
    return pd.read_csv(tables / f"{name}.csv")


def _plans(tables: Path, ground: str, planners: tuple[str, ...] = PLANNERS
           ) -> dict[str, pd.DataFrame]:
    return {p: _csv(tables, f"{ground}_{p}") for p in planners}


def _optional(tables: Path, name: str) -> pd.DataFrame | None:
    path = tables / f"{name}.csv"
    return pd.read_csv(path) if path.exists() else None


def _xyz(df: pd.DataFrame, prefix: str = "p") -> np.ndarray:
    return df[[f"{prefix}x", f"{prefix}y", f"{prefix}z"]].to_numpy(float)


# ----------------------------------------------------------------------------- geometry
def double_support_intervals(contacts: pd.DataFrame) -> list[tuple[float, float]]:
    """Time spans of the double-support phases.

    Parameters
    ----------
    contacts : DataFrame
        ``<ground>_contacts.csv``: one row per active contact per knot.

    Returns
    -------
    list of (float, float)
        ``(start, end)`` in seconds of each run of consecutive knots with 8 active contacts,
        widened by half a knot spacing on each side (clipped to the walk).
    """
    per_knot = contacts.groupby("knot").agg(t=("t", "first"), n=("contact", "size"))
    t = per_knot["t"].to_numpy(float)
    ds = (per_knot["n"] == _DOUBLE_SUPPORT_CONTACTS).to_numpy().astype(int)
    if len(t) == 0:
        return []
    half = 0.5 * float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], ds, [0]])))
    return [(max(t[a] - half, t[0]), min(t[b - 1] + half, t[-1]))
            for a, b in zip(edges[::2], edges[1::2], strict=True)]


def sole_corners(footsteps: pd.DataFrame, lift: float = 0.0) -> np.ndarray:
    """Corners of each sole rectangle, in polygon order.

    The sole frame is :func:`cwslib.planning.footsteps.surface_rotation` of the normal (x is
    world x projected on the surface, as for the generated footsteps; the table holds no
    yaw) and the corners :func:`cwslib.planning.footsteps.rectangle_corners`.

    Parameters
    ----------
    footsteps : DataFrame
        ``<ground>_footsteps.csv`` (sole centre, normal, half sizes).
    lift : float
        Offset along the normal (m), to draw the sole just above its surface.

    Returns
    -------
    ndarray, shape (steps, 4, 3)
    """
    R = np.array([surface_rotation(n) for n in _xyz(footsteps, "n")]).reshape(-1, 3, 3)
    return rectangle_corners(_xyz(footsteps) + lift * R[:, :, 2], R,
                             footsteps["half_length"].to_numpy(float),
                             footsteps["half_width"].to_numpy(float))


def block_faces(block: pd.Series) -> np.ndarray:
    """The six faces of a cinderblock (:meth:`cwslib.planning.footsteps.Block.faces`).

    Parameters
    ----------
    block : Series
        One row of ``terrain_blocks.csv``: top-face centre ``x, y, z``, ``roll, pitch, yaw``
        (rotation ``Rz Ry Rx``) and size ``sx, sy, sz``; the top face is the block's +z face.

    Returns
    -------
    ndarray, shape (6, 4, 3)
        Faces ``-x, +x, -y, +y, -z, +z`` (the last is the top face).
    """
    return Block(tuple(float(block[k]) for k in ("x", "y", "z")),
                 tuple(float(block[k]) for k in ("roll", "pitch", "yaw")),
                 tuple(float(block[k]) for k in ("sx", "sy", "sz"))).faces()


_TOP_FACE = 5


def friction_cone_faces(p: np.ndarray, n: np.ndarray, mu: float, height: float = _CONE_HEIGHT,
                        sides: int = 16) -> np.ndarray:
    """Triangles of the second-order friction cone ``|f_t| <= mu f_n`` drawn at ``p``.

    Parameters
    ----------
    p, n : ndarray, shape (3,)
        Apex (the contact point) and the contact normal.
    mu : float
        Friction coefficient (half-angle ``atan(mu)``).
    height : float
        Length of the cone along ``n`` (m).
    sides : int
        Triangles around the axis.

    Returns
    -------
    ndarray, shape (sides, 3, 3)
    """
    x, y, n = tangent_basis(n, (1.0, 0.0, 0.0))
    th = np.linspace(0.0, 2.0 * np.pi, sides + 1)
    rim = p + height * (n + mu * (np.cos(th)[:, None] * x + np.sin(th)[:, None] * y))
    return np.stack([np.broadcast_to(p, (sides, 3)), rim[:-1], rim[1:]], axis=1)


def _linearized_edges(contacts: pd.DataFrame) -> list[np.ndarray]:
    """Unit edges of each contact's linearized cone (Eq. 3.2, contact frame from ``t``)."""
    return [friction_cone_edges(n, mu, int(m), t) for n, t, mu, m in
            zip(_xyz(contacts, "n"), _xyz(contacts, "t"), contacts["mu"], contacts["num_edges"],
                strict=True)]


def _cone_ratio(forces: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal force, tangential force and whether each force leaves its friction cone."""
    f = _xyz(forces, "f")
    n = _xyz(forces, "n")
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    fn = np.sum(f * n, axis=1)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    tol = 1e-3 * max(float(np.abs(f).max()), 1.0)
    return fn, ft, ft > forces["mu"].to_numpy(float) * fn + tol


# ----------------------------------------------------------------------------- drawing
def _save(fig: plt.Figure, figures: Path, name: str) -> Path:
    return save_figure(fig, figures, name, _DPI)


def _legend_below(fig: plt.Figure, ax: plt.Axes, ncol: int = 4) -> None:
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=ncol,
               fontsize=8)


def _shade_double_support(ax: plt.Axes, contacts: pd.DataFrame) -> None:
    for i, (a, b) in enumerate(double_support_intervals(contacts)):
        ax.axvspan(a, b, color="0.88", lw=0, zorder=0, label="double support" if i == 0 else None)


def _footsteps_xy(ax: plt.Axes, footsteps: pd.DataFrame) -> None:
    seen = set()
    for side, corners in zip(footsteps["side"], sole_corners(footsteps), strict=True):
        c = _SIDE_COLOR.get(side, "0.5")
        ax.add_patch(Polygon(corners[:, :2], closed=True, fc=c, ec=c, alpha=0.25, lw=1.2,
                             label=None if side in seen else f"{side} footstep"))
        seen.add(side)


def _blocks_xy(ax: plt.Axes, blocks: pd.DataFrame | None) -> None:
    for i, (_, b) in enumerate(() if blocks is None else blocks.iterrows()):
        top = block_faces(b)[_TOP_FACE]
        ax.add_patch(Polygon(top[:, :2], closed=True, fc="0.93", ec="0.6", lw=0.6, zorder=0,
                             label="cinderblock (top face)" if i == 0 else None))


def _equal_3d(ax, points: np.ndarray, pad: float = 0.05, zoom: float | None = 1.0) -> None:
    """Limits around ``points`` with one scale on all three axes (cones keep their angle).

    ``zoom=None`` enlarges a long scene (length over width) to use a wide figure.
    """
    lo, hi = points.min(axis=0) - pad, points.max(axis=0) + pad
    if zoom is None:
        span = hi - lo
        zoom = float(np.clip(0.75 * np.sqrt(span[0] / max(span[1], 1e-9)), 1.0, 1.6))
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]),
           xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")
    ax.set_box_aspect(hi - lo, zoom=zoom)
    if zoom > 1.0:  # a 3-D axes is square: let a long scene spill into the figure's margins
        for artist in (*ax.collections, *ax.lines):
            artist.set_clip_on(False)


def _scene_axes(figsize: tuple[float, float]):
    """A figure-wide 3-D axes for the long terrain scene (fixed layout: the zoomed box spills
    out of the square 3-D axes, which constrained layout cannot handle)."""
    fig = plt.figure(figsize=figsize)
    ax = fig.add_axes((0.0, 0.08, 1.0, 0.86), projection="3d", computed_zorder=False)
    return fig, ax


def _terrain_scene(ax, footsteps: pd.DataFrame, blocks: pd.DataFrame | None,
                   contacts: pd.DataFrame | None = None) -> np.ndarray:
    """Ground, cinderblocks, soles and (with ``contacts``) friction cones at the sole corners.

    Drawn in fixed order (ground, blocks, soles, cones) for ``computed_zorder=False`` axes;
    returns the points that bound the scene.
    """
    soles = sole_corners(footsteps, lift=0.003)
    pts = [soles.reshape(-1, 3)]
    if blocks is not None and len(blocks):
        faces = np.concatenate([block_faces(b) for _, b in blocks.iterrows()])
        pts.append(faces.reshape(-1, 3))
        ax.add_collection3d(Poly3DCollection(faces, fc="#d9cbb0", ec="#7a6a50", lw=0.4,
                                             alpha=0.9, zorder=1))
    lo, hi = np.concatenate(pts).min(axis=0), np.concatenate(pts).max(axis=0)
    gx, gy = (lo[0] - 0.1, hi[0] + 0.1), (lo[1] - 0.1, hi[1] + 0.1)
    ground = np.array([[gx[0], gy[0], 0], [gx[1], gy[0], 0], [gx[1], gy[1], 0],
                       [gx[0], gy[1], 0]], float)
    ax.add_collection3d(Poly3DCollection([ground], fc="0.92", ec="0.7", lw=0.5, zorder=0))
    colors = [_SIDE_COLOR.get(s, "0.5") for s in footsteps["side"]]
    ax.add_collection3d(Poly3DCollection(soles, fc=colors, ec="k", lw=0.6, alpha=0.8,
                                         zorder=2))
    if contacts is not None:
        corners = contacts.drop_duplicates(subset=["px", "py", "pz"])
        cones = np.concatenate([
            friction_cone_faces(p, n, mu, height=0.08, sides=10)
            for p, n, mu in zip(_xyz(corners), _xyz(corners, "n"), corners["mu"], strict=True)])
        ax.add_collection3d(Poly3DCollection(cones, fc="tab:blue", ec="none", alpha=0.3,
                                             zorder=3))
        pts.append(cones.reshape(-1, 3))
    pts.append(ground)
    return np.concatenate(pts)


def _forces_3d(ax, forces: pd.DataFrame, footsteps: pd.DataFrame | None,
               contacts: pd.DataFrame | None) -> np.ndarray:
    """Friction cones (blue) and contact forces (red arrows) at one knot, as in Fig. 4-10b."""
    p, n, f = _xyz(forces), _xyz(forces, "n"), _xyz(forces, "f")
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    fn, ft, outside = _cone_ratio(forces)
    pts = [p]
    if footsteps is not None:
        soles = sole_corners(footsteps)
        used = [s for s in soles
                if all(np.min(np.linalg.norm(p - c, axis=1)) < 1e-3 for c in s)]
        if used:
            ax.add_collection3d(Poly3DCollection(used, fc="0.75", ec="k", lw=0.8, alpha=0.6))
    cones = np.concatenate([friction_cone_faces(pi, ni, mu)
                            for pi, ni, mu in zip(p, n, forces["mu"], strict=True)])
    ax.add_collection3d(Poly3DCollection(cones, fc="tab:blue", ec="none", alpha=0.22))
    pts.append(cones.reshape(-1, 3))
    if contacts is not None:
        at = contacts[contacts["knot"] == forces["knot"].iloc[0]].sort_values("contact")
        if len(at) == len(forces):
            edges = _linearized_edges(at)
            h = _CONE_HEIGHT * np.sqrt(1.0 + at["mu"].to_numpy(float) ** 2)
            for i, (pi, e) in enumerate(zip(_xyz(at), edges, strict=True)):
                tips = pi + h[i] * e
                for j, tip in enumerate(tips):
                    ax.plot(*np.stack([pi, tip]).T, color="navy", lw=0.7,
                            label="linearized cone edges" if i == j == 0 else None)
    scale = _ARROW_LENGTH / max(float(np.linalg.norm(f, axis=1).max()), 1e-9)
    ax.quiver(*p.T, *(scale * f).T, color="tab:red", lw=1.8, arrow_length_ratio=0.12,
              label=f"contact force ({_ARROW_LENGTH / scale:.0f} N = {_ARROW_LENGTH} m)")
    pts.append(p + scale * f)
    if outside.any():
        ax.scatter(*p[outside].T, marker="x", s=70, color="k", depthshade=False,
                   label="force outside its friction cone")
    lines = [f"contact {c}: $f_n$ = {a:.1f} N, $|f_t| / \\mu f_n$ = "
             + ("- (pulling)" if a <= 0 else f"{b / (m * a):.2f}")
             for c, a, b, m in zip(forces["contact"], fn, ft, forces["mu"], strict=True)]
    ax.text2D(1.0, 1.0, "\n".join(lines), transform=ax.transAxes, fontsize=7, va="top",
              ha="right", family="monospace")
    ax.view_init(elev=22, azim=-60)
    ax.legend(fontsize=7, loc="upper left")
    return np.concatenate(pts)


def _force_title(forces: pd.DataFrame, reference: pd.DataFrame | None = None) -> str:
    k, t = int(forces["knot"].iloc[0]), float(forces["t"].iloc[0])
    if reference is not None and int(reference["knot"].iloc[0]) == k:
        return f"same knot as Fig. 4-10b, k = {k} (t = {t:.2f} s)"
    return f"its own worst-margin knot k = {k} (t = {t:.2f} s)"


def _lines_over_time(ax: plt.Axes, plans: dict[str, pd.DataFrame], column: str) -> None:
    for p, df in plans.items():
        ax.plot(df["t"], df[column], lw=1.3, **_STYLE[p])


def _margin_axes(ax: plt.Axes, plans: dict[str, pd.DataFrame], contacts: pd.DataFrame) -> None:
    _shade_double_support(ax, contacts)
    for p, df in plans.items():
        style = dict(_STYLE[p], label=f"{_STYLE[p]['label']} (min {df['margin'].min():.1f})")
        ax.plot(df["t"], df["margin"], lw=1.3, **style)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xlabel="t (s)", ylabel=_MARGIN_LABEL)


# ----------------------------------------------------------------------------- flat ground
def plot_fig4_5(tables: Path, figures: Path) -> Path:
    """Fig. 4-5: flat-ground CoM horizontal path, CWS (both regions) vs ZMP, with footsteps."""
    plans = _plans(tables, "flat")
    fig, ax = plt.subplots(figsize=(12, 4), layout="constrained")
    _footsteps_xy(ax, _csv(tables, "flat_footsteps"))
    for p, df in plans.items():
        ax.plot(df["com_x"], df["com_y"], lw=1.4, **_STYLE[p])
    ax.autoscale_view()
    ax.set(xlabel="x (m)", ylabel="y (m)",
           title="Fig. 4-5: CoM horizontal trajectory, flat ground walking")
    _legend_below(fig, ax, ncol=5)
    return _save(fig, figures, "fig4_5_flat_com_xy")


def plot_fig4_6(tables: Path, figures: Path) -> Path:
    """Fig. 4-6: flat-ground CWS margin over time; double support shaded (the spikes)."""
    fig, ax = plt.subplots(figsize=(11, 4.2), layout="constrained")
    _margin_axes(ax, _plans(tables, "flat"), _csv(tables, "flat_contacts"))
    ax.set_title("Fig. 4-6: contact wrench set margin, flat ground walking "
                 "(ZMP plan scored for reference)")
    _legend_below(fig, ax)
    return _save(fig, figures, "fig4_6_flat_margin")


def _com_xyz(axes, plans: dict[str, pd.DataFrame]) -> None:
    for ax, c in zip(axes, "xyz", strict=True):
        _lines_over_time(ax, plans, f"com_{c}")
        ax.set_ylabel(f"CoM {c} (m)")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")


def plot_fig4_7(tables: Path, figures: Path) -> Path:
    """Fig. 4-7: flat-ground CoM x, y, z over time, CWS vs ZMP."""
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True, layout="constrained")
    _com_xyz(axes, _plans(tables, "flat"))
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 4-7: CoM trajectory for flat ground walking")
    return _save(fig, figures, "fig4_7_flat_com_xyz")


def _human_band(ax: plt.Axes, top: float) -> None:
    """The human range ``+-HUMAN_CAM`` of the cited study, shaded; y from below the band to
    ``top`` (the largest value drawn)."""
    ax.axhspan(-HUMAN_CAM, HUMAN_CAM, color="tab:green", alpha=0.18, lw=0, zorder=0.5,
               label=_HUMAN_LABEL)
    for y in (-HUMAN_CAM, HUMAN_CAM):
        ax.axhline(y, color="tab:green", lw=0.8, ls="--", zorder=0.6)
    ax.set_ylim(-1.25 * HUMAN_CAM, 1.05 * max(top, HUMAN_CAM))


def plot_fig4_8(tables: Path, figures: Path) -> Path:
    """Fig. 4-8: flat-ground normalized centroidal angular momentum (CWS plans), with the
    human band (:data:`HUMAN_CAM`)."""
    fig, ax = plt.subplots(figsize=(10, 4.6), layout="constrained")
    plans = _plans(tables, "flat", _CWS)
    _shade_double_support(ax, _csv(tables, "flat_contacts"))
    _human_band(ax, max(float(df["normalized_cam"].max()) for df in plans.values()))
    _lines_over_time(ax, plans, "normalized_cam")
    ax.set(xlabel="t (s)", ylabel=_CAM_LABEL,
           title="Fig. 4-8: normalized centroidal angular momentum, flat ground\n"
                 "(M robot mass, V mean walking speed, H CoM height)")
    _legend_below(fig, ax, ncol=2)
    return _save(fig, figures, "fig4_8_flat_cam")


# ----------------------------------------------------------------------------- terrain
def plot_fig4_9(tables: Path, figures: Path) -> Path:
    """Fig. 4-9: the tilted cinderblocks, footsteps and friction cones at the sole corners."""
    fig, ax = _scene_axes((13, 5.5))
    pts = _terrain_scene(ax, _csv(tables, "terrain_footsteps"),
                         _optional(tables, "terrain_blocks"), _csv(tables, "terrain_contacts"))
    _equal_3d(ax, pts, zoom=None)
    ax.view_init(elev=32, azim=-62)
    handles = [plt.Rectangle((0, 0), 1, 1, fc=c, alpha=0.8) for c in _SIDE_COLOR.values()]
    handles += [plt.Rectangle((0, 0), 1, 1, fc="tab:blue", alpha=0.3),
                plt.Rectangle((0, 0), 1, 1, fc="#d9cbb0")]
    fig.legend(handles, ["left footstep", "right footstep", "friction cone at a sole corner",
                         "cinderblock"], fontsize=8, loc="lower center", ncol=4)
    fig.suptitle("Fig. 4-9: tilted cinderblock terrain with the given footsteps")
    return _save(fig, figures, "fig4_9_terrain_course")


def plot_fig4_10a(tables: Path, figures: Path) -> Path:
    """Fig. 4-10a: the ZMP plan's CWS margin on the terrain; negative knots marked."""
    zmp = _csv(tables, "terrain_zmp")
    fig, ax = plt.subplots(figsize=(11, 4.2), layout="constrained")
    _margin_axes(ax, {"zmp": zmp}, _csv(tables, "terrain_contacts"))
    neg = zmp[zmp["margin"] < 0]
    ax.plot(neg["t"], neg["margin"], "rx", ms=6, label=f"negative margin ({len(neg)} knots)")
    slip = zmp[zmp["friction_violation"] > 0]
    ax.plot(slip["t"], slip["margin"], "o", mfc="none", mec="k", ms=8,
            label=f"no forces in the true (circular) cones ({len(slip)} knots)")
    worst = zmp.loc[zmp["margin"].idxmin()]
    ax.annotate(f"worst knot {int(worst['knot'])}\n(Fig. 4-10b)", (worst["t"], worst["margin"]),
                xytext=(12, -4), textcoords="offset points", fontsize=8)
    ax.set_title("Fig. 4-10a: CWS margin of the ZMP planner's motion on the terrain course")
    _legend_below(fig, ax)
    return _save(fig, figures, "fig4_10a_terrain_zmp_margin")


def plot_fig4_10b(tables: Path, figures: Path) -> Path:
    """Fig. 4-10b: friction cones and contact forces at the ZMP plan's worst knot."""
    forces = _csv(tables, "terrain_zmp_worst_forces")
    fig = plt.figure(figsize=(8, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    pts = _forces_3d(ax, forces, _optional(tables, "terrain_footsteps"),
                     _optional(tables, "terrain_contacts"))
    _equal_3d(ax, pts, pad=0.02)
    ax.set_title("Fig. 4-10b: friction cones and contact forces, ZMP planner,\n"
                 + _force_title(forces), fontsize=10)
    return _save(fig, figures, "fig4_10b_terrain_zmp_forces")


def plot_fig4_11(tables: Path, figures: Path) -> Path:
    """Fig. 4-11: CWS margin on the terrain for both CWS plans (always positive)."""
    fig, ax = plt.subplots(figsize=(11, 4.2), layout="constrained")
    _margin_axes(ax, _plans(tables, "terrain", _CWS), _csv(tables, "terrain_contacts"))
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.set_title("Fig. 4-11: contact wrench set margin on the terrain course (CWS planners)")
    _legend_below(fig, ax, ncol=3)
    return _save(fig, figures, "fig4_11_terrain_cws_margin")


def plot_fig4_12(tables: Path, figures: Path) -> Path:
    """Fig. 4-12: friction cones and contact forces for both CWS plans.

    Drawn at the ZMP plan's worst knot (the thesis's same time sample) when the pipeline
    wrote ``terrain_<planner>_forces_at_zmp_worst.csv``, else at the plan's own worst knot;
    the title says which.
    """
    ref = _optional(tables, "terrain_zmp_worst_forces")
    footsteps = _optional(tables, "terrain_footsteps")
    contacts = _optional(tables, "terrain_contacts")
    fig = plt.figure(figsize=(15, 7), layout="constrained")
    for i, (p, tag) in enumerate(zip(_CWS, "ab", strict=True)):
        forces = _optional(tables, f"terrain_{p}_forces_at_zmp_worst")
        if forces is None:
            forces = _csv(tables, f"terrain_{p}_worst_forces")
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        _equal_3d(ax, _forces_3d(ax, forces, footsteps, contacts), pad=0.02)
        ax.set_title(f"({tag}) {_STYLE[p]['label']},\n{_force_title(forces, ref)}", fontsize=10)
    fig.suptitle("Fig. 4-12: friction cones (blue) and contact forces (red arrows) on the "
                 "terrain course")
    return _save(fig, figures, "fig4_12_terrain_cws_forces")


def plot_fig4_13(tables: Path, figures: Path) -> Path:
    """Fig. 4-13: horizontal CoM paths on the terrain (three planners) with footsteps."""
    fig, ax = plt.subplots(figsize=(12, 4.2), layout="constrained")
    _blocks_xy(ax, _optional(tables, "terrain_blocks"))
    _footsteps_xy(ax, _csv(tables, "terrain_footsteps"))
    for p, df in _plans(tables, "terrain").items():
        ax.plot(df["com_x"], df["com_y"], lw=1.4, **_STYLE[p])
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="y (m)",
           title="Fig. 4-13: horizontal CoM trajectories on the terrain course "
                 "(footsteps projected)")
    _legend_below(fig, ax, ncol=3)
    return _save(fig, figures, "fig4_13_terrain_com_xy")


def zmp_height_overshoot(zmp: pd.DataFrame) -> tuple[float, float, float]:
    """``(t, z_max, z_settled)``: the ZMP plan's highest CoM point and the height at which it
    next settles (the first knot after the peak whose step is below 0.1 mm)."""
    z, t = zmp["com_z"].to_numpy(float), zmp["t"].to_numpy(float)
    k = int(np.argmax(z))
    flat = np.flatnonzero(np.abs(np.diff(z[k:])) < 1e-4)
    settled = float(z[k + flat[0]]) if flat.size else float(z[-1])
    return float(t[k]), float(z[k]), settled


def _note_overshoot(ax: plt.Axes, zmp: pd.DataFrame, cws: pd.DataFrame) -> None:
    """Annotate the ZMP baseline's CoM-height overshoot on a z panel."""
    t, zmax, settled = zmp_height_overshoot(zmp)
    z_cws = float(np.interp(t, cws["t"], cws["com_z"]))
    ax.annotate(f"ZMP baseline overshoot: CoM z {zmax:.3f} m at t = {t:.1f} s,\n"
                f"+{zmax - settled:.2f} m over the {settled:.3f} m it settles at,\n"
                f"+{zmax - z_cws:.2f} m over this CWS plan (the ZMP plan's height\n"
                "tracks the nominal profile: mean sole height + H)",
                (t, zmax), xytext=(0.02, 0.97), textcoords="axes fraction", va="top",
                fontsize=7, arrowprops={"arrowstyle": "->", "color": "0.3", "lw": 0.8})


def plot_fig4_14(tables: Path, figures: Path) -> Path:
    """Fig. 4-14: terrain CoM x, y, z over time; (a) polytope, (b) ellipsoid, each with ZMP."""
    plans = _plans(tables, "terrain")
    fig, axes = plt.subplots(3, 2, figsize=(13, 7.5), sharex=True, sharey="row",
                             layout="constrained")
    for j, (p, tag) in enumerate(zip(_CWS, "ab", strict=True)):
        _com_xyz(axes[:, j], {p: plans[p], "zmp": plans["zmp"]})
        axes[0, j].set_title(f"({tag}) {_STYLE[p]['label']}")
        axes[0, j].legend(fontsize=8)
        _note_overshoot(axes[2, j], plans["zmp"], plans[p])
    fig.suptitle("Fig. 4-14: CoM trajectory in x, y, z on the terrain course")
    return _save(fig, figures, "fig4_14_terrain_com_xyz")


def plot_fig4_15(tables: Path, figures: Path) -> Path:
    """Fig. 4-15: the terrain course with the three CoM trajectories."""
    fig, ax = _scene_axes((13, 6))
    pts = [_terrain_scene(ax, _csv(tables, "terrain_footsteps"),
                          _optional(tables, "terrain_blocks"))]
    for p, df in _plans(tables, "terrain").items():
        com = _xyz(df, "com_")
        ax.plot(*com.T, lw=2.0, zorder=5, **_STYLE[p])
        pts.append(com)
    _equal_3d(ax, np.concatenate(pts), zoom=None)
    ax.view_init(elev=24, azim=-68)
    fig.legend(fontsize=8, loc="lower center", ncol=3)
    fig.suptitle("Fig. 4-15: CoM trajectories on the terrain course")
    return _save(fig, figures, "fig4_15_terrain_com_3d")


def plot_fig4_16(tables: Path, figures: Path) -> Path:
    """Fig. 4-16: normalized CAM on the terrain; (a) polytope, (b) ellipsoid region."""
    contacts = _csv(tables, "terrain_contacts")
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2), sharey=True, layout="constrained")
    for ax, (p, df), tag in zip(axes, _plans(tables, "terrain", _CWS).items(), "ab",
                                strict=True):
        _shade_double_support(ax, contacts)
        _human_band(ax, float(df["normalized_cam"].max()))
        ax.plot(df["t"], df["normalized_cam"], lw=1.3, **_STYLE[p])
        ax.set(xlabel="t (s)", title=f"({tag}) {_STYLE[p]['label']}, "
                                     f"max {df['normalized_cam'].max():.2f}")
    axes[0].set_ylabel(_CAM_LABEL)
    h, lab = axes[0].get_legend_handles_labels()
    h1, lab1 = axes[1].get_legend_handles_labels()
    fig.legend(h + h1[-1:], lab + lab1[-1:], loc="outside lower center", ncol=2, fontsize=8)
    fig.suptitle("Fig. 4-16: normalized centroidal angular momentum on the terrain course "
                 "(the human band is flat-ground walking)")
    return _save(fig, figures, "fig4_16_terrain_cam")


# ----------------------------------------------------------------------------- all
def _need(ground: str, *names: str, planners: tuple[str, ...] = PLANNERS) -> tuple[str, ...]:
    return tuple(f"{ground}_{p}" for p in planners) + tuple(f"{ground}_{n}" for n in names)


#: Every figure with the tables it cannot do without (optional tables are used when present).
FIGURES: dict[str, tuple[Callable[[Path, Path], Path], tuple[str, ...]]] = {
    "fig4_5": (plot_fig4_5, _need("flat", "footsteps")),
    "fig4_6": (plot_fig4_6, _need("flat", "contacts")),
    "fig4_7": (plot_fig4_7, _need("flat")),
    "fig4_8": (plot_fig4_8, _need("flat", "contacts", planners=_CWS)),
    "fig4_9": (plot_fig4_9, ("terrain_footsteps", "terrain_contacts")),
    "fig4_10a": (plot_fig4_10a, _need("terrain", "contacts", planners=("zmp",))),
    "fig4_10b": (plot_fig4_10b, ("terrain_zmp_worst_forces",)),
    "fig4_11": (plot_fig4_11, _need("terrain", "contacts", planners=_CWS)),
    "fig4_12": (plot_fig4_12, tuple(f"terrain_{p}_worst_forces" for p in _CWS)),
    "fig4_13": (plot_fig4_13, _need("terrain", "footsteps")),
    "fig4_14": (plot_fig4_14, _need("terrain")),
    "fig4_15": (plot_fig4_15, _need("terrain", "footsteps")),
    "fig4_16": (plot_fig4_16, _need("terrain", "contacts", planners=_CWS)),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every chapter-4 figure whose tables exist.

    Parameters
    ----------
    tables : Path
        Folder of the pipeline's CSV tables.
    figures : Path
        Output folder (created).

    Returns
    -------
    list of Path
        The PNGs written, in thesis order; figures with a missing table are skipped.
    """
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "walking")
