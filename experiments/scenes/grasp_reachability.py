"""The arm reachability study in meshcat (Sec. 5.2, Fig. 5-11/5-12).

Tables (``results/grasp_reachability/tables``): ``robot.json`` (the UR5's URDF and base, the
sampled box) and ``targets.csv`` (``target, x, y, z, status, ..., q_0..q_5``: every sampled
target with its outcome and, when solved, the joint angles). The target cloud is coloured by
outcome (reachable green, unreachable grey, others orange); the UR5, from its meshes, stands at
the configuration of the chosen target (``--case <target>``, default the first reachable one),
which is marked by a red sphere.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from experiments.scenes.common import (
    COLORS,
    RobotNode,
    Timeline,
    camera,
    read,
    robot_models,
    sphere,
)

__all__ = ["CHOICE", "MARKER", "STATUS_COLORS", "TITLE", "build", "cases", "choices", "detect"]

TITLE = "the UR5 at a chosen target and the target cloud coloured by outcome (Fig. 5-11)"
MARKER = "targets.csv + robot.json"
CHOICE = "target"
STATUS_COLORS = {"reachable": (0.17, 0.63, 0.17), "unreachable": (0.6, 0.6, 0.6)}
_OTHER = (1.0, 0.5, 0.05)


def detect(tables: Path) -> bool:
    """Whether ``tables`` holds reachability tables."""
    return (Path(tables) / "targets.csv").exists() and (Path(tables) / "robot.json").exists()


def cases(tables: Path) -> list[str]:
    """Target indices with joint angles, the first reachable one first."""
    if not detect(tables):
        return []
    t = read(tables, "targets")
    solved = t[t["q_0"].notna()]
    first = solved[solved["status"] == "reachable"]["target"].astype(int).astype(str).tolist()[:1]
    return first + [s for s in solved["target"].astype(int).astype(str) if s not in first]


def choices(tables: Path, case: str) -> list[str]:
    """Nothing to choose."""
    return []


def _models(robot: dict):  # noqa: ANN202 - pinocchio models
    from cwslib.ik.models import place_base
    from cwslib.robots.models import data_path

    model, cmodel, vmodel = robot_models(data_path(robot["urdf"]), free_flyer=False)
    placed = place_base(model, robot.get("base_xyz", [0, 0, 0]), robot.get("base_rpy", [0, 0, 0]))
    from cwslib.ik.models import placement

    base = placement(robot.get("base_xyz", [0, 0, 0]), robot.get("base_rpy", [0, 0, 0]))
    for gobj in vmodel.geometryObjects:
        if gobj.parentJoint == 0:
            gobj.placement = base * gobj.placement
    return placed, vmodel, vmodel


def build(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
          timeline: Timeline) -> str:
    """Target cloud, UR5 at target ``case``; returns a summary line."""
    import meshcat.geometry as g
    import pinocchio as pin

    robot = json.loads((Path(tables) / "robot.json").read_text())
    targets = read(tables, "targets")
    P = targets[["x", "y", "z"]].to_numpy(float)
    colors = np.array([STATUS_COLORS.get(str(s), _OTHER) for s in targets["status"]])
    viewer["grasp_reachability/targets"].set_object(
        g.PointsGeometry(P.T, color=colors.T), g.PointsMaterial(size=0.012))
    models = _models(robot)
    camera(viewer, robot.get("box_centre", [0.5, 0.0, 0.3]), 2.2)
    row = targets[targets["target"].astype(int) == int(case)].iloc[0]
    q = pin.neutral(models[0])
    q[:6] = row[[f"q_{k}" for k in range(6)]].to_numpy(float)
    node = RobotNode(viewer, "grasp_reachability/robot", models)
    node.display(q)
    sphere(viewer, "grasp_reachability/target", row[["x", "y", "z"]].to_numpy(float), 0.025,
           COLORS["com"])
    counts = targets["status"].value_counts()
    return (f"target {case} ({row['status']}); {len(targets)} targets: "
            + ", ".join(f"{k} {v}" for k, v in counts.items()))
