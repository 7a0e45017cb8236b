"""The walls trajectory in meshcat (Sec. 5.5.2, Fig. 5-27/5-28).

Tables (``results/walls/tables``, per phase ``initial`` / ``optimized``): ``joints_<phase>.csv``
(``knot, q_0.., v_..``: TALOS' pinocchio configuration per knot), ``knots_<phase>.csv`` (``t``),
``contacts_<phase>.csv`` (points, normals, ``mu``), ``forces_<phase>.csv`` (planned contact
forces) and ``scene.csv`` (wall and floor boxes). Case ``both`` loads both phases as nodes
``/walls/<phase>``, ``optimized`` visible and ``initial`` hidden (switch it on in the viewer's
scene tree); case ``optimized`` / ``initial`` loads that phase only. The animation runs in
real time through the knots (``t``), the robot interpolated between them with
``pinocchio.interpolate``; the contacts, friction cones and force arrows (0.5 m per m g) hold
from one knot to the next.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from experiments.plots.render import robot_urdf
from experiments.scenes.common import (
    COLORS,
    ContactPool,
    Mark,
    RobotNode,
    Timeline,
    box,
    read,
    robot_models,
)

__all__ = ["CHOICE", "MARKER", "PHASES", "TITLE", "build", "cases", "choices", "configs",
           "detect", "marks", "phases"]

TITLE = "TALOS between two walls through the knots, contacts, cones, forces (Fig. 5-28)"
MARKER = "joints_<phase>.csv"
CHOICE = "phase"
PHASES = ("optimized", "initial")
ROBOT = "talos"
_COLORS = {"left_wall": COLORS["wall"], "right_wall": COLORS["wall"]}


def detect(tables: Path) -> bool:
    """Whether ``tables`` holds walls tables."""
    return bool(cases(tables))


def phases(tables: Path) -> list[str]:
    """The phases with a joints table, ``optimized`` first."""
    return [p for p in PHASES if (Path(tables) / f"joints_{p}.csv").exists()]


def cases(tables: Path) -> list[str]:
    """``both`` (every phase loaded, ``optimized`` visible, the other switchable), then each
    phase alone (a lighter page)."""
    have = phases(tables)
    return (["both"] if len(have) > 1 else []) + have


def choices(tables: Path, case: str) -> list[str]:
    """Nothing to choose: the case is the phase."""
    return []


def configs(joints: pd.DataFrame) -> np.ndarray:
    """Configurations (knots, nq) of a ``joints_<phase>.csv`` (the ``q_<i>`` columns)."""
    cols = sorted((c for c in joints.columns if c.startswith("q_")), key=lambda c: int(c[2:]))
    return joints.sort_values("knot")[cols].to_numpy(float)


def marks(contacts: pd.DataFrame, forces: pd.DataFrame | None, knot: int) -> list[Mark]:
    """The contacts of ``knot`` with their planned forces."""
    c = contacts[contacts["knot"] == knot]
    f = (forces[forces["knot"] == knot].set_index("contact") if forces is not None
         else pd.DataFrame())
    out = []
    for _, r in c.iterrows():
        force = (f.loc[r["contact"], ["fx", "fy", "fz"]].to_numpy(float)
                 if r["contact"] in f.index else None)
        out.append(Mark(r[["px", "py", "pz"]].to_numpy(float),
                        r[["nx", "ny", "nz"]].to_numpy(float), float(r["mu"]), force))
    return out


def _scene(viewer, tables: Path) -> None:  # noqa: ANN001
    scene = read(tables, "scene")
    for _, r in (scene if scene is not None else pd.DataFrame()).iterrows():
        name = str(r["body"])
        lo = r[["xmin", "ymin", "zmin"]].to_numpy(float)
        hi = r[["xmax", "ymax", "zmax"]].to_numpy(float)
        box(viewer, f"walls/scene/{name}", lo, hi, _COLORS.get(name, COLORS["floor"]),
            0.45 if name in _COLORS else 1.0)


def _phase(viewer, tables: Path, phase: str, models, timeline: Timeline) -> float:  # noqa: ANN001
    """Robot, contacts and forces of one phase; returns its duration (s)."""
    Q = configs(read(tables, f"joints_{phase}"))
    knots = read(tables, f"knots_{phase}").sort_values("knot")
    t = knots["t"].to_numpy(float)
    robot = RobotNode(viewer, f"walls/{phase}/robot", models)
    robot.check(Q[0], f"walls/{phase}")
    robot.display(Q[0])
    robot.play(timeline, list(t), list(Q))
    contacts, forces = read(tables, f"contacts_{phase}"), read(tables, f"forces_{phase}")
    weight = float(knots["w_fz"].iloc[0])  # the first knot is static: m g
    slots = int(contacts.groupby("knot").size().max())
    pool = ContactPool(viewer, f"walls/{phase}", slots, 1.0, 0.5 / weight)
    pool.place(marks(contacts, forces, int(knots["knot"].iloc[0])))
    step = 1.0 / timeline.fps
    for k, (knot, t0) in enumerate(zip(knots["knot"], t, strict=True)):
        t1 = t[k + 1] - step if k + 1 < len(t) else t0
        pool.place(marks(contacts, forces, int(knot)), timeline, (t0, max(t0, t1)))
    return float(t[-1])


def build(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
          timeline: Timeline) -> str:
    """Both phases (``case`` visible), walls and floor; returns a summary line."""
    urdf = robot_urdf(ROBOT)
    if urdf is None:
        raise ValueError(f"no URDF for {ROBOT}")
    models = robot_models(urdf)
    _scene(viewer, tables)
    durations = {}
    shown = phases(tables) if case == "both" else [case]
    for phase in shown:
        durations[phase] = _phase(viewer, tables, phase, models, timeline)
        viewer[f"walls/{phase}"].set_property("visible", phase == shown[0])
    spans = ", ".join(f"{p} {d:.2f} s" for p, d in durations.items())
    return (f"{case}: TALOS through the knots ({spans}); scene tree /walls/<phase>; "
            "contacts, friction cones, planned forces (0.5 m per m g)")
