"""The 3-D terrain and contact-force scenes of the chapter-4 figures (Fig. 4-10b, 4-12 to 4-16):
soles, cinderblocks, friction cones and contact forces drawn from the pipeline's tables.

Used by :mod:`experiments.plots.walking`; tables as described there.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from cwslib.contacts import friction_cone_edges  # noqa: E402
from cwslib.geometry import tangent_basis  # noqa: E402
from cwslib.planning.footsteps import Block, rectangle_corners, surface_rotation  # noqa: E402

__all__ = [
    "SIDE_COLOR",
    "CONE_HEIGHT",
    "ARROW_LENGTH",
    "TOP_FACE",
    "xyz",
    "sole_corners",
    "block_faces",
    "friction_cone_faces",
    "linearized_edges",
    "cone_ratio",
    "equal_3d",
    "scene_axes",
    "terrain_scene",
    "forces_3d",
    "force_title",
]

SIDE_COLOR = {"left": "tab:green", "right": "tab:purple"}
CONE_HEIGHT = 0.12  # m, friction cones drawn at the sole corners
ARROW_LENGTH = 0.25  # m, the largest contact force in a force figure


def xyz(df: pd.DataFrame, prefix: str = "p") -> np.ndarray:
    return df[[f"{prefix}x", f"{prefix}y", f"{prefix}z"]].to_numpy(float)


# ----------------------------------------------------------------------------- geometry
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
    R = np.array([surface_rotation(n) for n in xyz(footsteps, "n")]).reshape(-1, 3, 3)
    return rectangle_corners(xyz(footsteps) + lift * R[:, :, 2], R,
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


TOP_FACE = 5


def friction_cone_faces(p: np.ndarray, n: np.ndarray, mu: float, height: float = CONE_HEIGHT,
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


def linearized_edges(contacts: pd.DataFrame) -> list[np.ndarray]:
    """Unit edges of each contact's linearized cone (Eq. 3.2, contact frame from ``t``)."""
    return [friction_cone_edges(n, mu, int(m), t) for n, t, mu, m in
            zip(xyz(contacts, "n"), xyz(contacts, "t"), contacts["mu"], contacts["num_edges"],
                strict=True)]


def cone_ratio(forces: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal force, tangential force and whether each force leaves its friction cone."""
    f = xyz(forces, "f")
    n = xyz(forces, "n")
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    fn = np.sum(f * n, axis=1)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    tol = 1e-3 * max(float(np.abs(f).max()), 1.0)
    return fn, ft, ft > forces["mu"].to_numpy(float) * fn + tol


def equal_3d(ax, points: np.ndarray, pad: float = 0.05, zoom: float | None = 1.0) -> None:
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


def scene_axes(figsize: tuple[float, float]):
    """A figure-wide 3-D axes for the long terrain scene (fixed layout: the zoomed box spills
    out of the square 3-D axes, which constrained layout cannot handle)."""
    fig = plt.figure(figsize=figsize)
    ax = fig.add_axes((0.0, 0.08, 1.0, 0.86), projection="3d", computed_zorder=False)
    return fig, ax


def terrain_scene(ax, footsteps: pd.DataFrame, blocks: pd.DataFrame | None,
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
    colors = [SIDE_COLOR.get(s, "0.5") for s in footsteps["side"]]
    ax.add_collection3d(Poly3DCollection(soles, fc=colors, ec="k", lw=0.6, alpha=0.8,
                                         zorder=2))
    if contacts is not None:
        corners = contacts.drop_duplicates(subset=["px", "py", "pz"])
        cones = np.concatenate([
            friction_cone_faces(p, n, mu, height=0.08, sides=10)
            for p, n, mu in zip(xyz(corners), xyz(corners, "n"), corners["mu"], strict=True)])
        ax.add_collection3d(Poly3DCollection(cones, fc="tab:blue", ec="none", alpha=0.3,
                                             zorder=3))
        pts.append(cones.reshape(-1, 3))
    pts.append(ground)
    return np.concatenate(pts)


def forces_3d(ax, forces: pd.DataFrame, footsteps: pd.DataFrame | None,
               contacts: pd.DataFrame | None) -> np.ndarray:
    """Friction cones (blue) and contact forces (red arrows) at one knot, as in Fig. 4-10b."""
    p, n, f = xyz(forces), xyz(forces, "n"), xyz(forces, "f")
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    fn, ft, outside = cone_ratio(forces)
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
            edges = linearized_edges(at)
            h = CONE_HEIGHT * np.sqrt(1.0 + at["mu"].to_numpy(float) ** 2)
            for i, (pi, e) in enumerate(zip(xyz(at), edges, strict=True)):
                tips = pi + h[i] * e
                for j, tip in enumerate(tips):
                    ax.plot(*np.stack([pi, tip]).T, color="navy", lw=0.7,
                            label="linearized cone edges" if i == j == 0 else None)
    scale = ARROW_LENGTH / max(float(np.linalg.norm(f, axis=1).max()), 1e-9)
    ax.quiver(*p.T, *(scale * f).T, color="tab:red", lw=1.8, arrow_length_ratio=0.12,
              label=f"contact force ({ARROW_LENGTH / scale:.0f} N = {ARROW_LENGTH} m)")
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


def force_title(forces: pd.DataFrame, reference: pd.DataFrame | None = None) -> str:
    k, t = int(forces["knot"].iloc[0]), float(forces["t"].iloc[0])
    if reference is not None and int(reference["knot"].iloc[0]) == k:
        return f"same knot as Fig. 4-10b, k = {k} (t = {t:.2f} s)"
    return f"its own worst-margin knot k = {k} (t = {t:.2f} s)"
