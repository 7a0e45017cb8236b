"""The arm + hand grasp in meshcat (Sec. 5.3.5, Fig. 5-21/5-22).

Tables (``results/grasp_arm/tables``): ``robot.json`` (arm and hand URDFs, flange, mount, the
arm's base in the object frame, the cylinder), ``joints.csv`` (``iteration, joint, q`` of every
accepted posture), ``contacts.csv`` (the fingertip contacts per iteration, object frame, with
the planned fingertip forces on the object ``fx, fy, fz`` of the hold test). The UR5 and the
Allegro hand (one pinocchio model, ``appendModel`` at the flange, with their visual meshes) and
the cylinder (translucent, so that the force arrows inside it show) move through the accepted
iterations, one second each; the fingertip contacts carry their friction cones drawn outside
the object and their planned forces as arrows from the contact point into the object
(:data:`FORCE_SCALE` m per N).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from experiments.scenes.common import (
    COLORS,
    ContactPool,
    Mark,
    RobotNode,
    Timeline,
    camera,
    read,
    robot_models,
    translation,
)

__all__ = ["CHOICE", "FORCE_SCALE", "MARKER", "SECONDS_PER_ITERATION", "TITLE",
           "arm_hand_models", "build", "cases", "choices", "configurations", "detect", "marks"]

TITLE = "UR5 + Allegro grasping the cylinder through the accepted iterations (Fig. 5-21/5-22)"
MARKER = "joints.csv + robot.json"
CHOICE = "iteration"
SECONDS_PER_ITERATION = 1.0
FORCE_SCALE = 0.005  # m per N: the planned fingertip forces (4-8 N) as 2-4 cm arrows


def detect(tables: Path) -> bool:
    """Whether ``tables`` holds arm-grasp tables."""
    return all((Path(tables) / n).exists() for n in ("joints.csv", "robot.json", "contacts.csv"))


def cases(tables: Path) -> list[str]:
    """One case, ``grasp``."""
    return ["grasp"] if detect(tables) else []


def choices(tables: Path, case: str) -> list[str]:
    """Nothing to choose."""
    return []


def arm_hand_models(robot: dict) -> tuple[Any, Any, Any]:
    """Pinocchio model, collision and visual models of the arm with the hand on its flange,
    the base placed in the object frame (``robot.json``)."""
    import pinocchio as pin

    from cwslib.ik.models import placement
    from cwslib.robots.models import data_path

    arm, _, arm_v = robot_models(data_path(robot["arm_urdf"]), free_flyer=False)
    hand, _, hand_v = robot_models(data_path(robot["hand_urdf"]), free_flyer=False)
    mount = placement(robot["mount_xyz"], robot["mount_rpy"])
    model, visual = pin.appendModel(arm, hand, arm_v, hand_v, arm.getFrameId(robot["flange"]),
                                    mount)
    base = pin.SE3(np.asarray(robot["base_rotation"], float),
                   np.asarray(robot["base_xyz"], float))
    for j in range(1, model.njoints):
        if model.parents[j] == 0:
            model.jointPlacements[j] = base * model.jointPlacements[j]
    for gobj in visual.geometryObjects:
        if gobj.parentJoint == 0:
            gobj.placement = base * gobj.placement
    return model, visual, visual


def configurations(model, joints: pd.DataFrame) -> dict[int, np.ndarray]:  # noqa: ANN001
    """``iteration -> q`` of ``joints.csv`` (joints by name)."""
    import pinocchio as pin

    out = {}
    for it, g in joints.groupby("iteration", sort=True):
        q = pin.neutral(model)
        for name, v in zip(g["joint"], g["q"], strict=True):
            q[model.joints[model.getJointId(str(name))].idx_q] = float(v)
        out[int(it)] = q
    return out


def marks(contacts: pd.DataFrame, iteration: int) -> list[Mark]:
    """The contacts of ``iteration``, their cones opening outside the object (``-n``)."""
    rows = contacts[contacts["iteration"] == iteration]
    has_f = {"fx", "fy", "fz"} <= set(rows.columns)
    return [Mark(r[["px", "py", "pz"]].to_numpy(float), -r[["nx", "ny", "nz"]].to_numpy(float),
                 float(r["mu"]), r[["fx", "fy", "fz"]].to_numpy(float) if has_f else None)
            for _, r in rows.iterrows()]


def _cylinder(viewer, robot: dict) -> None:  # noqa: ANN001
    import meshcat.geometry as g

    cyl = robot.get("cylinder", {"radius": 0.04, "half_height": 0.1})
    viewer["grasp_arm/object"].set_object(
        g.Cylinder(2 * float(cyl["half_height"]), float(cyl["radius"])),
        g.MeshLambertMaterial(color=COLORS["object"], opacity=0.5, transparent=True))
    Rx = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])  # meshcat's y axis to z
    viewer["grasp_arm/object"].set_transform(translation([0.0, 0.0, 0.0], Rx))


def build(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
          timeline: Timeline) -> str:
    """Robot, cylinder and contacts through the iterations; returns a summary line."""
    robot = json.loads((Path(tables) / "robot.json").read_text())
    models = arm_hand_models(robot)
    qs = configurations(models[0], read(tables, "joints"))
    contacts = read(tables, "contacts")
    _cylinder(viewer, robot)
    camera(viewer, [0.0, 0.0, 0.0], 0.7)
    node = RobotNode(viewer, "grasp_arm/robot", models)
    its = list(qs)
    node.display(qs[its[-1]])
    times = [SECONDS_PER_ITERATION * k for k in range(len(its))]
    node.play(timeline, times, [qs[i] for i in its])
    slots = int(contacts.groupby("iteration").size().max())
    has_f = {"fx", "fy", "fz"} <= set(contacts.columns)
    pool = ContactPool(viewer, "grasp_arm", slots, 0.4, FORCE_SCALE if has_f else None)
    pool.place(marks(contacts, its[-1]))
    for k, (it, t) in enumerate(zip(its, times, strict=True)):
        hold = times[k + 1] - 1.0 / timeline.fps if k + 1 < len(times) else t
        pool.place(marks(contacts, it), timeline, (t, hold))
    forces = (f"planned fingertip forces as arrows ({1000 * FORCE_SCALE:g} mm per N)" if has_f
              else "no fingertip forces in contacts.csv")
    return (f"{case}: UR5 + Allegro, iterations {its[0]}..{its[-1]} ({len(its)} accepted, "
            f"{SECONDS_PER_ITERATION:g} s each); cylinder translucent; fingertip cones; "
            f"{forces}")
