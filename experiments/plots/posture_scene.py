"""One panel of the posture figures (Fig. 5-25 / 5-26): the robot image (its URDF meshes, see
:mod:`experiments.plots.render`) with the skeleton, contacts, friction cones, facet normals,
static support region and CoM drawn over it through the camera's projection.

The panel is either the perspective view (pixel coordinates, no axes) or a telephoto side/top
view, whose axes are in metres. Without an image (no joints table, or no renderer) the terrain
is drawn as flat polygons and the robot as its skeleton only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon
from scipy.spatial import ConvexHull, QhullError

from experiments.plots.render import Camera

__all__ = ["PostureView", "cone_points", "draw_panel", "height_levels", "legend_handles",
           "skeleton_segments"]

Projector = Callable[[np.ndarray], np.ndarray]

CONE_COLOR = {False: "tab:green", True: "tab:orange"}  # key: bounded force (the hand)
NORMAL_COLOR = "tab:red"


@dataclass
class PostureView:
    """The tables of one posture: ``skeleton``, ``contacts``, ``support``, ``com`` (one row)
    and the case's ``terrain`` (None when absent)."""

    skeleton: pd.DataFrame
    contacts: pd.DataFrame
    support: pd.DataFrame
    com: pd.DataFrame
    terrain: pd.DataFrame | None

    def points(self) -> np.ndarray:
        """Every finite point of the scene (n, 3), the ground origin included."""
        pts = [np.zeros((1, 3))]
        if not self.skeleton.empty:
            pts.append(self.skeleton[["x", "y", "z"]].to_numpy(float))
        if not self.contacts.empty:
            pts.append(self.contacts[["px", "py", "pz"]].to_numpy(float))
        if not self.support.empty:
            xy = self.support[["x", "y"]].to_numpy(float)
            pts.append(np.c_[xy, np.zeros(len(xy))])
        if not self.com.empty:
            pts.append(self.com[["x", "y", "z"]].to_numpy(float))
        if self.terrain is not None and not self.terrain.empty:
            pts.append(self.terrain[["x", "y", "z"]].to_numpy(float))
        P = np.vstack(pts)
        return P[np.isfinite(P).all(axis=1)]

    def bounded(self) -> np.ndarray:
        """Per contact: whether its force is bounded (``max_force`` given: the hand)."""
        if "max_force" not in self.contacts:
            return np.zeros(len(self.contacts), bool)
        return pd.to_numeric(self.contacts["max_force"], errors="coerce").notna().to_numpy()


# ----------------------------------------------------------------------------- geometry
def skeleton_segments(skeleton: pd.DataFrame) -> np.ndarray:
    """Segments (m, 2, 3) from every skeleton row to its parent row (one posture).

    The parent key is the ``index`` column when present, else ``joint`` when numeric, else the
    0-based row position; a parent that is not found is not drawn.
    """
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


def cone_points(p: np.ndarray, n: np.ndarray, mu: float, height: float,
                k: int = 24) -> np.ndarray:
    """Apex and rim (k + 1, 3) of the friction cone ``|f_t| <= mu f_n`` at ``p``, opening
    along the normal ``n`` to ``height``."""
    n = n / np.linalg.norm(n)
    a = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    th = 2 * np.pi * np.arange(k) / k
    rim = p + height * (n + mu * (np.cos(th)[:, None] * t1 + np.sin(th)[:, None] * t2))
    return np.vstack([p, rim])


def _hull_2d(P: np.ndarray) -> np.ndarray:
    try:
        return P[ConvexHull(P).vertices]
    except (QhullError, ValueError):
        return P


def height_levels(terrain: pd.DataFrame | None) -> list[tuple[float, str]]:
    """Top height of the terrain bodies, one entry per distinct height (to 5 mm), with the
    bodies' names (``stone_0``, ``stone_1`` -> ``stone``)."""
    if terrain is None or terrain.empty:
        return []
    levels: dict[float, set[str]] = {}
    for name, body in terrain.groupby("body", sort=False):
        top = round(float(body["z"].max()) / 0.005) * 0.005
        levels.setdefault(top, set()).add(str(name).rstrip("0123456789").rstrip("_"))
    return [(z, "/".join(sorted(names))) for z, names in sorted(levels.items())]


# ----------------------------------------------------------------------------- drawing
def _terrain_polygons(ax, view: PostureView, to2d: Projector) -> None:
    if view.terrain is None or view.terrain.empty:
        return
    for _, body in view.terrain.groupby("body", sort=False):
        P = to2d(body[["x", "y", "z"]].to_numpy(float))
        ax.add_patch(Polygon(_hull_2d(P), fc="tan", ec="0.55", lw=0.5, alpha=0.45))


def _support(ax, view: PostureView, to2d: Projector) -> None:
    if len(view.support) < 3:
        return
    xy = view.support[["x", "y"]].to_numpy(float)
    P = to2d(np.c_[xy, np.zeros(len(xy))])
    ax.add_patch(Polygon(P, closed=True, fc="tab:blue", ec="tab:blue", lw=1.5, alpha=0.3))
    ax.add_patch(Polygon(P, closed=True, fill=False, ec="tab:blue", lw=1.5))


def _skeleton(ax, view: PostureView, to2d: Projector, meshes: bool) -> None:
    segs = skeleton_segments(view.skeleton)
    for a, b in segs:
        ab = to2d(np.vstack([a, b]))
        ax.plot(ab[:, 0], ab[:, 1], color="k", lw=1.0 if meshes else 2.0,
                alpha=0.75 if meshes else 1.0)
    if not view.skeleton.empty:
        J = to2d(view.skeleton[["x", "y", "z"]].to_numpy(float))
        ax.scatter(J[:, 0], J[:, 1], color="k", s=4, zorder=3)


def _contacts(ax, view: PostureView, to2d: Projector, size: float, cones: bool,
              label_tilts: bool = False) -> None:
    """Friction cones (optional), normals, contact markers; the normal's tilt from the
    vertical is written at its tip when ``label_tilts`` and above 1 degree."""
    if view.contacts.empty:
        return
    C = view.contacts[["px", "py", "pz"]].to_numpy(float)
    N = view.contacts[["nx", "ny", "nz"]].to_numpy(float)
    mu = view.contacts["mu"].to_numpy(float)
    bounded = view.bounded()
    for p, n, m, b in zip(C, N, mu, bounded, strict=True):
        if cones:
            cone = to2d(cone_points(p, n, m, 0.07 * size))
            ax.add_patch(Polygon(_hull_2d(cone), fc=CONE_COLOR[bool(b)],
                                 ec=CONE_COLOR[bool(b)], lw=0.6, alpha=0.25, zorder=4))
        ab = to2d(np.vstack([p, p + 0.12 * size * n / np.linalg.norm(n)]))
        ax.annotate("", xy=ab[1], xytext=ab[0], zorder=6,
                    arrowprops={"arrowstyle": "-|>", "color": NORMAL_COLOR, "lw": 1.4,
                                "shrinkA": 0, "shrinkB": 0, "mutation_scale": 9})
    P = to2d(C)
    if label_tilts:
        tips = to2d(C + 0.12 * size * N / np.linalg.norm(N, axis=1, keepdims=True))
        tilt = np.degrees(np.arccos(np.clip(N[:, 2] / np.linalg.norm(N, axis=1), -1, 1)))
        for (x, y), t in zip(tips, tilt, strict=True):
            if t > 1.0:
                ax.text(x, y, f" {t:.0f}°", color=NORMAL_COLOR, fontsize=8, zorder=9,
                        ha="left", va="bottom", fontweight="bold")
    for b, marker in ((False, "o"), (True, "s")):
        sel = bounded == b
        if sel.any():
            ax.scatter(P[sel, 0], P[sel, 1], color=CONE_COLOR[b], marker=marker, s=22,
                       edgecolors="k", linewidths=0.5, zorder=7)


def _com(ax, view: PostureView, to2d: Projector, top: bool) -> None:
    if view.com.empty:
        return
    c = view.com[["x", "y", "z"]].to_numpy(float)[0]
    g = np.array([c[0], c[1], 0.0])
    P = to2d(np.vstack([c, g]))
    if not top:
        ax.plot(P[:, 0], P[:, 1], color="tab:red", ls=":", lw=1.2, zorder=7)
        ax.scatter(*P[0], color="tab:red", marker="*", s=110, edgecolors="k",
                   linewidths=0.5, zorder=8)
    ax.scatter(*P[1], color="tab:red", s=28, edgecolors="k", linewidths=0.5, zorder=8)
    margin = pd.to_numeric(view.com["margin_m"], errors="coerce").iloc[0]
    if top and np.isfinite(margin) and margin > 0:
        th = np.linspace(0, 2 * np.pi, 73)
        ring = to2d(g + margin * np.c_[np.cos(th), np.sin(th), np.zeros_like(th)])
        ax.plot(ring[:, 0], ring[:, 1], color="tab:red", ls="--", lw=1.0, zorder=7)


def _heights(ax, view: PostureView, camera: Camera) -> None:
    """Dashed lines at the terrain top heights (side views, z is the vertical image axis)."""
    _, x1, _, _ = camera.extent()
    for z, names in height_levels(view.terrain):
        ax.axhline(z, color="0.35", ls="--", lw=0.8, zorder=2)
        ax.text(x1, z, f"{names.replace('_', ' ')} top z = {z:.2f} m ", fontsize=7,
                va="bottom", ha="right", color="0.2", zorder=9)


def draw_panel(ax: plt.Axes, camera: Camera, view: PostureView, image: np.ndarray | None,
               kind: str, size: float, box: tuple[np.ndarray, np.ndarray]) -> None:
    """One panel: ``kind`` is ``"view"`` (perspective, pixel coordinates, no axes, cropped to
    the projection of the scene ``box`` (lo, hi)), ``"top"`` (x-y, m) or ``"side"`` (a
    vertical plane, m); ``image`` the rendered robot or None."""
    corners = np.array([[(box[i >> k & 1])[k] for k in range(3)] for i in range(8)])
    px = camera.project(corners)
    crop = (np.maximum(px.min(axis=0), 0), np.minimum(px.max(axis=0),
                                                      [camera.width, camera.height]))
    if kind == "view":
        to2d: Projector = camera.project
        if image is not None:
            ax.imshow(image, interpolation="bilinear")
        (c0, r0), (c1, r1) = crop
        ax.set(xlim=(c0, c1), ylim=(r1, r0))
        ax.set_axis_off()
    else:
        to2d = camera.plane
        ext = camera.extent()
        if image is not None:
            ax.imshow(image, extent=ext, interpolation="bilinear")
        ax.set(xlim=ext[:2], ylim=ext[2:])
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    if image is None:
        _terrain_polygons(ax, view, to2d)
    _support(ax, view, to2d)
    if kind == "side":
        _heights(ax, view, camera)
    _skeleton(ax, view, to2d, image is not None)
    _contacts(ax, view, to2d, size, cones=kind != "top",  # cones seen from above: clutter
              label_tilts=kind == "view")
    _com(ax, view, to2d, kind == "top")


def legend_handles(meshes: bool, any_bounded: bool) -> list:
    """Proxy artists of every element a panel may draw."""
    h = []
    if meshes:
        h.append(Patch(fc="0.45", label="robot (URDF meshes, joints table)"))
    h += [Line2D([], [], color="k", lw=1.2, marker=".", label="skeleton (joint frames)"),
          Patch(fc="tab:green", alpha=0.35, label="contact + friction cone")]
    if any_bounded:
        h.append(Patch(fc="tab:orange", alpha=0.5, label="hand contact, force <= bound"))
    h += [Line2D([], [], color=NORMAL_COLOR, lw=1.4, marker=">", markersize=5,
                 label="contact (facet) normal"),
          Patch(fc="tab:blue", alpha=0.3, ec="tab:blue", label="static support region"),
          Line2D([], [], color="tab:red", marker="*", ls=":", markersize=10, label="CoM"),
          Line2D([], [], color="tab:red", marker="o", ls="", label="CoM ground projection"),
          Line2D([], [], color="tab:red", ls="--", label="margin (circle, top view)"),
          Patch(fc=(0.82, 0.70, 0.52), label="terrain")]
    return h
