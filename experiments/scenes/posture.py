"""The posture pipeline in meshcat (Sec. 5.4, Fig. 5-25/5-26).

Tables (``results/posture/tables``): ``<case>_joints.csv`` (``posture, joint, index, q``),
``<case>_contacts.csv``, ``<case>_support.csv``, ``<case>_com.csv``, ``<case>_terrain.csv`` and
the robot of ``cases.csv``; the planned contact forces of ``<case>_forces.csv`` (``posture,
contact, label, px, py, pz, fx, fy, fz``: the static-equilibrium forces the push test holds
the posture with, ``contact`` the index in the contacts table) as arrows, when the pipeline
wrote one. Every posture is a node ``/<case>/<posture>`` (the robot from its URDF meshes,
contacts, friction cones, normals, planned forces, support region, CoM); the one
shown is ``--show``/``--posture`` (default: the last, ``optimized``). The animation moves the
shown robot through the postures in table order (``pinocchio.interpolate``, 1.5 s each).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from experiments.plots.render import configurations, robot_urdf
from experiments.scenes.common import (
    COLORS,
    RobotNode,
    Timeline,
    arrow,
    arrow_transform,
    cone,
    hull,
    read,
    sphere,
)
from experiments.scenes.common import robot_models as _models

__all__ = ["MARKER", "TITLE", "CaseTables", "build", "build_scene", "cases", "choices",
           "detect", "load_case", "play", "play_live", "robot_models"]

TITLE = "TALOS / Solo-12 postures, contacts, cones, support region, CoM (Fig. 5-25/5-26)"
MARKER = "<case>_joints.csv"
CHOICE = "posture"
SECONDS_PER_POSTURE = 1.5
_G = 9.81


@dataclass
class CaseTables:
    """The tables of one case: ``configs`` (posture -> q) and the per-posture ``contacts``,
    ``support``, ``com`` tables (``posture`` column), ``terrain`` (or None), the ``robot``
    name from ``cases.csv``, the ``forces`` (or None)."""

    robot: str
    configs: dict[str, np.ndarray]
    contacts: pd.DataFrame | None
    support: pd.DataFrame | None
    com: pd.DataFrame | None
    terrain: pd.DataFrame | None
    forces: pd.DataFrame | None = None


def detect(tables: Path) -> bool:
    """Whether ``tables`` holds posture tables."""
    return bool(cases(tables))


def cases(tables: Path) -> list[str]:
    """Cases with a joints table in ``tables``, sorted."""
    return sorted(p.name[: -len("_joints.csv")] for p in Path(tables).glob("*_joints.csv"))


def choices(tables: Path, case: str) -> list[str]:
    """The postures of ``case``, the default (last in the table) first."""
    joints = read(tables, f"{case}_joints")
    names = list(dict.fromkeys(joints["posture"].astype(str))) if joints is not None else []
    return names[::-1]


def load_case(tables: Path, case: str) -> CaseTables:
    """The tables of ``case``; the robot comes from ``cases.csv`` (column ``robot``)."""
    tables = Path(tables)
    table = read(tables, "cases")
    row = None if table is None else table[table["case"].astype(str) == case]
    if row is None or row.empty or "robot" not in row:
        raise ValueError(f"no robot for case {case!r} in {tables / 'cases.csv'}")
    return CaseTables(str(row["robot"].iloc[0]), configurations(read(tables, f"{case}_joints")),
                      *(read(tables, f"{case}_{n}") for n in ("contacts", "support", "com",
                                                              "terrain", "forces")))


def robot_models(robot: str) -> tuple[Any, Any, Any]:
    """Pinocchio model (free-flyer root), collision and visual models of a robot name."""
    urdf = robot_urdf(robot)
    if urdf is None:
        raise ValueError(f"unknown robot {robot!r}")
    return _models(urdf)


# ----------------------------------------------------------------------------- scene
def _of(df: pd.DataFrame | None, posture: str) -> pd.DataFrame:
    if df is None:
        return pd.DataFrame()
    return df[df["posture"].astype(str) == posture].reset_index(drop=True)


def _terrain(viewer, case: str, terrain: pd.DataFrame | None) -> None:  # noqa: ANN001
    if terrain is None or terrain.empty:
        return
    for name, body in terrain.groupby("body", sort=False):
        hull(viewer, f"{case}/terrain/{name}", body[["x", "y", "z"]].to_numpy(float),
             COLORS["terrain"])


def _contacts(viewer, path: str, contacts: pd.DataFrame, size: float) -> None:  # noqa: ANN001
    """Contacts (spheres), friction cones and normals of one posture."""
    import meshcat.geometry as g

    C = contacts[["px", "py", "pz"]].to_numpy(float)
    N = contacts[["nx", "ny", "nz"]].to_numpy(float)
    N = N / np.linalg.norm(N, axis=1, keepdims=True)
    bounded = (pd.to_numeric(contacts["max_force"], errors="coerce").notna().to_numpy()
               if "max_force" in contacts else np.zeros(len(C), bool))
    for i, (p, n, mu, b) in enumerate(zip(C, N, contacts["mu"].to_numpy(float), bounded,
                                          strict=True)):
        color = COLORS["hand" if b else "contact"]
        sphere(viewer, f"{path}/contacts/{i}", p, 0.012 * size, color)
        cone(viewer, f"{path}/cones/{i}", p, n, mu, 0.07 * size, color)
    seg = np.stack([C, C + 0.12 * size * N], axis=1).reshape(-1, 3)
    viewer[f"{path}/normals"].set_object(g.LineSegments(
        g.PointsGeometry(seg.T), g.LineBasicMaterial(color=COLORS["normal"])))


def _forces(viewer, path: str, contacts: pd.DataFrame, forces: pd.DataFrame,  # noqa: ANN001
            size: float, weight: float) -> None:
    """Contact force arrows (``0.3 size`` per body weight) from the forces' own points
    (``px, py, pz``), else from the contact of the same index."""
    C = contacts.set_index("contact")[["px", "py", "pz"]]
    own = {"px", "py", "pz"} <= set(forces.columns)
    for _, r in forces.iterrows():
        if own:
            p = r[["px", "py", "pz"]].to_numpy(float)
        elif r["contact"] in C.index:
            p = C.loc[r["contact"]].to_numpy(float)
        else:
            continue
        node = f"{path}/forces/{int(r['contact'])}"
        arrow(viewer, node, COLORS["force"], 0.004 * size)
        viewer[node].set_transform(arrow_transform(p, r[["fx", "fy", "fz"]].to_numpy(float),
                                                   0.3 * size / weight))


def _overlays(viewer, path: str, tables: CaseTables, posture: str,  # noqa: ANN001
              size: float, weight: float) -> None:
    """Contacts, cones, normals, forces, support region, CoM of one posture."""
    import meshcat.geometry as g

    contacts = _of(tables.contacts, posture)
    if not contacts.empty:
        _contacts(viewer, path, contacts, size)
        forces = _of(tables.forces, posture)
        if not forces.empty:
            _forces(viewer, path, contacts, forces, size, weight)
    support = _of(tables.support, posture)
    if len(support) >= 3:
        V = np.c_[support[["x", "y"]].to_numpy(float), np.full(len(support), 1e-3)]
        fan = np.array([[0, k, k + 1] for k in range(1, len(V) - 1)])
        viewer[f"{path}/support"].set_object(
            g.TriangularMeshGeometry(V, fan),
            g.MeshLambertMaterial(color=COLORS["support"], opacity=0.5, transparent=True))
    com = _of(tables.com, posture)
    if not com.empty:
        c = com[["x", "y", "z"]].to_numpy(float)[0]
        sphere(viewer, f"{path}/com", c, 0.02 * size, COLORS["com"])
        sphere(viewer, f"{path}/com_ground", [c[0], c[1], 0.0], 0.012 * size, COLORS["com"])


def _scene_size(tables: CaseTables) -> float:
    pts = [np.zeros((1, 3))]
    for df, cols in ((tables.contacts, ["px", "py", "pz"]), (tables.com, ["x", "y", "z"]),
                     (tables.terrain, ["x", "y", "z"])):
        if df is not None and not df.empty:
            pts.append(df[cols].to_numpy(float))
    P = np.vstack(pts)
    return float(np.max(P.max(axis=0) - P.min(axis=0))) or 1.0


def build_scene(viewer, tables: CaseTables, case: str,  # noqa: ANN001 - meshcat.Visualizer
                show: str | None = None, timeline: Timeline | None = None) -> dict[str, Any]:
    """Load every posture of ``case`` into ``viewer`` (a ``meshcat.Visualizer`` or anything
    with its ``viewer[path].set_object / set_transform / set_property`` interface).

    Returns ``posture -> MeshcatVisualizer`` (robot root node ``/<case>/<posture>/robot``,
    displayed at the posture's ``q``). The posture ``show`` (default: the last one) is visible,
    the others are hidden. With a ``timeline``, the shown robot moves through the postures in
    table order (``SECONDS_PER_POSTURE`` each).
    """
    models = robot_models(tables.robot)
    postures = list(tables.configs)
    show = postures[-1] if show is None else show
    if show not in tables.configs:
        raise ValueError(f"no posture {show!r} for {case} (have {', '.join(postures)})")
    size = _scene_size(tables)
    _terrain(viewer, case, tables.terrain)
    weight = _G * float(sum(i.mass for i in models[0].inertias))
    out, nodes = {}, {}
    for posture, q in tables.configs.items():
        node = RobotNode(viewer, f"{case}/{posture}/robot", models)
        node.check(q, f"{case}/{posture}")
        node.display(q)
        _overlays(viewer, f"{case}/{posture}", tables, posture, size, weight)
        viewer[f"{case}/{posture}"].set_property("visible", posture == show)
        out[posture], nodes[posture] = node.viz, node
    if timeline is not None and len(postures) > 1:
        configs = list(tables.configs.values())
        nodes[show].play(timeline, [SECONDS_PER_POSTURE * k for k in range(len(configs))],
                         configs)
    return out


def build(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
          timeline: Timeline) -> str:
    """The scene of ``case`` (see the module docstring); returns a summary line."""
    data = load_case(tables, case)
    vizs = build_scene(viewer, data, case, show, timeline)
    forces = ", planned forces" if data.forces is not None else " (no forces table)"
    return (f"{case}: {data.robot}, postures {', '.join(vizs)}; scene tree /{case}/<posture>; "
            f"contacts, cones, normals, support, CoM{forces}")



def play(viz: Any, configs: Sequence[np.ndarray], seconds: float, fps: float = 30.0) -> None:
    """Move ``viz``'s robot through ``configs`` in ``seconds`` (``pinocchio.interpolate``
    between consecutive configurations), live."""
    import pinocchio as pin

    steps = max(int(seconds * fps / max(len(configs) - 1, 1)), 1)
    for a, b in zip(configs[:-1], configs[1:], strict=True):
        for s in np.linspace(0.0, 1.0, steps + 1):
            viz.display(pin.interpolate(viz.model, a, b, float(s)))
            time.sleep(1.0 / fps)


def play_live(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
              seconds: float) -> None:
    """``--play``: move the shown robot (already loaded by :func:`build`) through the
    postures in ``seconds``, then back to its own posture."""
    from pinocchio.visualize import MeshcatVisualizer

    data = load_case(tables, case)
    shown = show or list(data.configs)[-1]
    viz = MeshcatVisualizer(*robot_models(data.robot))
    viz.initViewer(viewer=viewer)
    viz.viewerRootNodeName = f"{case}/{shown}/robot"
    viz.viewerVisualGroupName = f"{case}/{shown}/robot/visuals"
    viz.viewerCollisionGroupName = f"{case}/{shown}/robot/collisions"
    play(viz, list(data.configs.values()), seconds)
    viz.display(data.configs[shown])
