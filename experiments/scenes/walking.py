"""The walking plans in meshcat (Sec. 4.4, Fig. 4-7 to 4-13).

Tables (``results/walking/tables``, per ground ``flat`` / ``terrain``):
``<ground>_footsteps.csv`` (sole centres, normals, half sizes), ``terrain_blocks.csv`` (the
cinderblocks), ``<ground>_contacts.csv`` (the contact points of each knot: the schedule) and one
plan table per planner ``<ground>_<plan>.csv`` (``knot, t, com_*, comdd_*, ...``). The soles
(rectangles on the terrain) and blocks are static; each plan is a node
``/walking/<ground>/<plan>`` (CoM path, the CoM and the per-knot net contact force
``m (c'' + g e_z)`` drawn at the CoM, 0.5 m per m g), the one of ``--show`` visible (default
``cws_polytope``), the others hidden; the active contacts with their friction cones follow the
schedule. Real time from ``t``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from experiments.scenes.common import (
    COLORS,
    ContactPool,
    Mark,
    Timeline,
    arrow,
    arrow_transform,
    hull,
    polyline,
    read,
    sphere,
    translation,
)

__all__ = ["CHOICE", "MARKER", "PLANS", "TITLE", "build", "cases", "choices", "detect",
           "net_force"]

TITLE = "footsteps, CoM paths and per-knot contact wrenches of the CWS and ZMP plans (Ch. 4)"
MARKER = "<ground>_footsteps.csv"
CHOICE = "plan"
PLANS = ("cws_polytope", "cws_ellipsoid", "zmp")
_G = 9.81
_PLAN_COLORS = {"cws_polytope": 0x1F77B4, "cws_ellipsoid": 0x9467BD, "zmp": 0x7F7F7F}


def detect(tables: Path) -> bool:
    """Whether ``tables`` holds walking tables."""
    return bool(cases(tables))


def cases(tables: Path) -> list[str]:
    """Grounds with footsteps and at least one plan (``flat`` first)."""
    grounds = sorted(p.name[: -len("_footsteps.csv")]
                     for p in Path(tables).glob("*_footsteps.csv"))
    return [g for g in grounds if choices(tables, g)]


def choices(tables: Path, case: str) -> list[str]:
    """The plans of ground ``case``, ``cws_polytope`` first."""
    return [p for p in PLANS if (Path(tables) / f"{case}_{p}.csv").exists()]


def net_force(plan: pd.DataFrame) -> np.ndarray:
    """Net contact force per unit mass (knots, 3): ``c'' + g e_z`` (Eq. 4.2)."""
    a = plan[["comdd_x", "comdd_y", "comdd_z"]].to_numpy(float)
    return a + np.array([0.0, 0.0, _G])


def _ground(viewer, tables: Path, case: str) -> None:  # noqa: ANN001
    from experiments.plots.walking_scene import block_faces, sole_corners

    steps = read(tables, f"{case}_footsteps")
    for k, (corners, n) in enumerate(zip(sole_corners(steps, 0.002),
                                         steps[["nx", "ny", "nz"]].to_numpy(float),
                                         strict=True)):
        color = 0x2CA02C if steps["side"].iloc[k] == "left" else 0xD62728
        hull(viewer, f"walking/{case}/soles/{k}", np.vstack([corners, corners + 0.004 * n]),
             color, 0.8)
    blocks = read(tables, "terrain_blocks")
    if case != "flat" and blocks is not None:
        for k, (_, b) in enumerate(blocks.iterrows()):
            hull(viewer, f"walking/{case}/blocks/{k}", block_faces(b).reshape(-1, 3),
                 COLORS["terrain"])


def _plan(viewer, tables: Path, case: str, plan: str, timeline: Timeline) -> float:  # noqa: ANN001
    """CoM path, CoM and net force of one plan; returns its duration (s)."""
    df = read(tables, f"{case}_{plan}").sort_values("knot")
    C = df[["com_x", "com_y", "com_z"]].to_numpy(float)
    F = net_force(df)
    node = f"walking/{case}/{plan}"
    polyline(viewer, f"{node}/com_path", C, _PLAN_COLORS[plan])
    sphere(viewer, f"{node}/com", C[0], 0.03, COLORS["com"])
    arrow(viewer, f"{node}/force", COLORS["force"], 0.008)
    scale = 0.5 / _G
    viewer[f"{node}/force"].set_transform(arrow_transform(C[0], F[0], scale))
    for t, c, f in zip(df["t"].to_numpy(float), C, F, strict=True):
        timeline.transform(f"{node}/com", t, translation(c))
        timeline.transform(f"{node}/force", t, arrow_transform(c, f, scale))
    return float(df["t"].iloc[-1])


def _schedule(viewer, tables: Path, case: str, timeline: Timeline) -> None:  # noqa: ANN001
    contacts = read(tables, f"{case}_contacts")
    knots = contacts.groupby("knot", sort=True)
    pool = ContactPool(viewer, f"walking/{case}/contacts", int(knots.size().max()), 1.0)
    times = contacts.groupby("knot")["t"].first().to_numpy(float)

    def marks(rows: pd.DataFrame) -> list[Mark]:
        return [Mark(r[["px", "py", "pz"]].to_numpy(float), r[["nx", "ny", "nz"]].to_numpy(float),
                     float(r["mu"])) for _, r in rows.iterrows()]

    previous, last = None, None
    for k, (_, rows) in enumerate(knots):
        key = tuple(map(tuple, rows[["px", "py", "pz"]].round(6).to_numpy()))
        if k == 0:
            pool.place(marks(rows))
        if key != previous:  # a keyframe where the contacts change, held until then
            if k > 0:
                pool.place(marks(last), timeline, (times[k] - 1.0 / timeline.fps,))
            pool.place(marks(rows), timeline, (times[k],))
        previous, last = key, rows
    pool.place(marks(last), timeline, (times[-1],))


def build(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
          timeline: Timeline) -> str:
    """Soles, terrain, contacts and every plan of ground ``case``; returns a summary line."""
    plans = choices(tables, case)
    show = show or plans[0]
    _ground(viewer, tables, case)
    _schedule(viewer, tables, case, timeline)
    spans = {p: _plan(viewer, tables, case, p, timeline) for p in plans}
    for p in plans:
        viewer[f"walking/{case}/{p}"].set_property("visible", p == show)
    return (f"{case}: plans {', '.join(plans)} ({max(spans.values()):.1f} s; {show} shown, "
            f"the others under /walking/{case}/<plan>); soles, contacts with cones, CoM and "
            "net contact force m(c''+g) per knot (0.5 m per m g)")
