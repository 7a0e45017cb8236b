"""Walking parameters of a humanoid read from its model: mass, nominal CoM height, soles."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from cwslib.robots.models import data_path, load_robot

__all__ = ["HumanoidParameters", "humanoid_parameters", "sole_box"]


@dataclass(frozen=True)
class HumanoidParameters:
    """What the chapter-4 planners need from the robot.

    Attributes
    ----------
    mass : float
        Total mass with a free-flyer root (kg).
    com_height : float
        CoM height above the mean sole height in the reference posture (m).
    sole_half_length, sole_half_width : float
        Half sizes of the sole rectangle (m).
    step_width : float
        Lateral distance between the sole frames in the reference posture (m).
    """

    mass: float
    com_height: float
    sole_half_length: float
    sole_half_width: float
    step_width: float


def sole_box(urdf: str | os.PathLike[str], foot_link: str) -> tuple[float, float]:
    """Half length and half width of the collision box of ``foot_link`` in a URDF."""
    root = ET.parse(data_path(urdf)).getroot()
    for link in root.iter("link"):
        if link.get("name") != foot_link:
            continue
        for col in link.iter("collision"):
            box = col.find("geometry/box")
            if box is not None:
                sx, sy, _ = (float(v) for v in box.get("size").split())
                return sx / 2, sy / 2
        raise ValueError(f"link {foot_link!r} in {urdf} has no collision box")
    raise ValueError(f"no link {foot_link!r} in {urdf}")


def humanoid_parameters(
    urdf: str | os.PathLike[str],
    left_sole: str,
    right_sole: str,
    foot_geometry_urdf: str | os.PathLike[str],
    foot_link: str,
    srdf: str | os.PathLike[str] | None = None,
    reference_posture: str = "half_sitting",
) -> HumanoidParameters:
    """Mass (pinocchio, free-flyer), CoM height above the soles and step width in the SRDF
    reference posture (neutral when no SRDF), and the sole rectangle from the foot link's
    collision box."""
    model = load_robot(data_path(urdf), floating_base=True)
    data = model.createData()
    q = pin.neutral(model)
    if srdf is not None:
        pin.loadReferenceConfigurations(model, data_path(srdf), False)
        if reference_posture not in model.referenceConfigurations:
            raise ValueError(f"posture {reference_posture!r} not in {srdf}")
        q = model.referenceConfigurations[reference_posture]
    com = pin.centerOfMass(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    left = data.oMf[model.getFrameId(left_sole)].translation
    right = data.oMf[model.getFrameId(right_sole)].translation
    half_length, half_width = sole_box(foot_geometry_urdf, foot_link)
    return HumanoidParameters(
        mass=float(pin.computeTotalMass(model)),
        com_height=float(com[2] - 0.5 * (left[2] + right[2])),
        sole_half_length=half_length,
        sole_half_width=half_width,
        step_width=float(np.linalg.norm((left - right)[:2])),
    )
