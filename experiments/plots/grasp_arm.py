"""Figures of the arm + hand grasp (Sec. 5.3.5): Fig. 5-21/5-22 (initial and final grasp, two
views each) and Fig. 5-23 (the epsilon metric per iteration).

The grasps are rendered in the object frame from the URDF meshes (pybullet TinyRenderer, three
telephoto views with one extent in metres, the same in every panel and both figures): the UR5
and the Allegro hand at the iteration's joint angles (``joints.csv``, ``robot.json``), the
cylinder blended translucent, the fingertip contacts with their friction cones, normals and
planned forces (``contacts.csv``, ``fx, fy, fz`` when present), a legend; a note gives what
pybullet finds inside the cylinder (``penetration.csv``: the link spheres are kept out of it,
the thesis code checked the contact points only).
Fig. 5-23 draws the SOS bound and the exact metric (qhull)
of every accepted iteration (``iterations.csv``). Redraw from the tables with
``python -m experiments.plots.grasp_arm [results/grasp_arm]``.
"""

from __future__ import annotations

import dataclasses
import textwrap
from pathlib import Path

import numpy as np
from matplotlib.patches import Patch

from experiments.plots.common import (
    draw_available,
    optional_table,
    plt,
    read_table,
    redraw_main,
    save_figure,
)
from experiments.plots.render import Camera, side_camera

__all__ = ["FIGURES", "plot_all", "plot_fig5_21", "plot_fig5_22", "plot_fig5_23"]

BOX = 0.16  # half-side of the drawn cube about the object centre (m)
FORCE_SCALE = 0.004  # m per N of the planned fingertip force arrows
#: the three telephoto views: camera axis, image axes labels
VIEWS = (("y", "x (m)", "z (m)", "side view from -y (x-z)"),
         ("-x", "-y (m)", "z (m)", "view from -x, the arm behind (-y, z)"),
         ("z", "x (m)", "y (m)", "top view (x-y)"))


def _camera(lo: np.ndarray, hi: np.ndarray, axis: str) -> Camera:
    """A telephoto camera along ``axis`` (:func:`side_camera`'s, or ``-x``: from -x, z up)."""
    cam = side_camera(lo, hi, axis.lstrip("-"), pixels_per_m=1800.0, pad=0.0)
    if not axis.startswith("-"):
        return cam
    c = np.asarray(cam.target)
    eye = 2 * c - np.asarray(cam.eye)  # the mirror of the eye about the target
    return dataclasses.replace(cam, eye=tuple(eye))


def _render(tables: Path, q: np.ndarray, cameras: dict) -> dict:
    """``axis -> image`` of the arm and hand from their URDF meshes and the cylinder (blended
    translucent), or empty without pybullet."""
    import json

    from experiments.plots.mesh_panels import ArmHandScene
    from experiments.scenes.grasp_arm import arm_hand_models

    robot = json.loads((Path(tables) / "robot.json").read_text())
    model = arm_hand_models(robot)[0]
    scene = ArmHandScene(robot, model)
    try:
        scene.set_configuration(q)
        return {k: scene.render(c) for k, c in cameras.items()}
    finally:
        scene.close()


def _penetration_note(tables: Path, which: str) -> str:
    """What ``penetration.csv`` says of the posture (pybullet's collision shapes against the
    cylinder; the optimization keeps conservative link spheres out of it when
    ``iterations.csv`` has a ``clearance_m`` column, else only the contacts are constrained)."""
    pen = optional_table(tables, "penetration")
    its = optional_table(tables, "iterations")
    cut = its is not None and "clearance_m" in its.columns and its["clearance_m"].notna().any()
    base = ("Collision avoidance: every arm and hand link is covered by spheres kept out of "
            "the cylinder at the start and at every accepted iteration (least-squares push-out "
            "after each contact step, checked by forward kinematics); the contact fingertip "
            "spheres touch it." if cut else
            "The grasp optimization has no collision avoidance (as the thesis code: only the "
            "fingertip contacts are constrained), so finger links may pass through the "
            "cylinder.")
    if pen is None:
        return base
    tag = "initial" if which == "initial" else "final"
    sel = pen[(pen["posture"] == tag) & (pen["kind"] == "object")]
    if sel.empty:
        return base + " pybullet finds no link deeper than 1 mm in it (penetration.csv)."
    deep = sel.sort_values("depth_m", ascending=False)
    links = ", ".join(f"{r.pair.split(':')[-1]} {1000 * r.depth_m:.1f} mm"
                      for r in deep.itertuples())
    return base + f" pybullet finds links inside it (penetration.csv, depth): {links}."


def _grasp(tables: Path, figures: Path, which: str, name: str, title: str) -> Path:
    import json

    from experiments.plots.mesh_panels import FORCE, NORMAL, contact_legend, draw_contacts, line
    from experiments.scenes.grasp_arm import arm_hand_models, configurations

    contacts = read_table(tables, "contacts")
    it = int(contacts["iteration"].min() if which == "initial" else contacts["iteration"].max())
    rows = contacts[contacts["iteration"] == it]
    robot = json.loads((Path(tables) / "robot.json").read_text())
    q = configurations(arm_hand_models(robot)[0], read_table(tables, "joints"))[it]
    lo, hi = np.full(3, -BOX), np.full(3, BOX)
    cameras = {axis: _camera(lo, hi, axis) for axis, *_ in VIEWS}
    images = _render(tables, q, cameras)
    fig, axes = plt.subplots(1, 3, figsize=(14, 5.6))
    P = rows[["px", "py", "pz"]].to_numpy(float)
    N = -rows[["nx", "ny", "nz"]].to_numpy(float)  # cones drawn outside the object
    F = rows[["fx", "fy", "fz"]].to_numpy(float) if {"fx", "fy", "fz"} <= set(rows) else None
    for ax, (axis, xl, yl, panel) in zip(axes, VIEWS, strict=True):
        cam = cameras[axis]
        ext = cam.extent()
        ax.imshow(images[axis], extent=ext, interpolation="bilinear")
        ax.set(xlim=ext[:2], ylim=ext[2:], xlabel=xl, ylabel=yl, title=panel)
        ax.set_aspect("equal")
        draw_contacts(ax, cam.plane, P, N, rows["mu"].to_numpy(float), ["tab:green"] * len(P),
                      0.02, forces=F, force_scale=FORCE_SCALE, normal_length=0.03)
    extra = [Patch(fc=(1.0, 0.62, 0.25), alpha=0.6, label="cylinder (drawn translucent)"),
             Patch(fc="tab:green", alpha=0.4, label="fingertip contact + friction cone (mu 2)"),
             line(NORMAL, "contact normal (outward, 3 cm)")]
    if F is not None:
        extra.append(line(FORCE, f"planned fingertip force on the object "
                                 f"({1000 * FORCE_SCALE:g} mm per N)"))
    handles = contact_legend(extra)
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
    eps = float(rows["exact_eps"].iloc[0])
    zbar = float(np.mean(np.abs(rows["pz"])))
    fig.suptitle(f"{title} (iteration {it}): eps = {eps:.4f}, mean |z| = {zbar:.3f} m; UR5 + "
                 "Allegro rendered from their URDF meshes (TinyRenderer), object frame")
    note = _penetration_note(tables, which)
    fig.text(0.5, 0.085, textwrap.fill(note, 170), ha="center", va="bottom", fontsize=8,
             color="0.25")
    fig.tight_layout(rect=(0, 0.22, 1, 0.95))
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
    for a in (ax, bx):
        a.xaxis.get_major_locator().set_params(integer=True)
    fig.tight_layout()
    return save_figure(fig, figures, "fig5_23")


FIGURES = {
    "fig5_21": (plot_fig5_21, ("contacts", "joints")),
    "fig5_22": (plot_fig5_22, ("contacts", "joints")),
    "fig5_23": (plot_fig5_23, ("iterations",)),
}


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every figure whose tables exist."""
    return draw_available(FIGURES, tables, figures)


if __name__ == "__main__":
    redraw_main(plot_all, "grasp_arm")
