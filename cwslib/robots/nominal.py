"""The nominal posture of a robot description (:class:`cwslib.robots.RobotSpec`).

:func:`nominal_posture` loads the free-flyer model of a robot description and its nominal
configuration (SRDF reference posture, joint overrides matched by :func:`match_joints`, base
height); :func:`frame_points` maps points of a frame to the world at a configuration.
"""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.robots.models import data_path, load_robot
from cwslib.robots.spec import RobotSpec

__all__ = ["frame_points", "match_joints", "nominal_posture"]


def match_joints(model: pin.Model, pattern: str) -> list[int]:
    """``idx_q`` of the one-dof joints whose name fully matches the regular expression
    ``pattern``.

    Raises
    ------
    ValueError
        If no joint matches.
    """
    rx = re.compile(pattern)
    out = [
        int(model.joints[j].idx_q)
        for j in range(1, model.njoints)
        if model.joints[j].nq == 1 and rx.fullmatch(model.names[j])
    ]
    if not out:
        raise ValueError(f"no joint matches {pattern!r}")
    return out


def frame_points(
    model: pin.Model, data: pin.Data, frame: str, points: ArrayLike
) -> NDArray[np.float64]:
    """World positions (k, 3) of ``points`` (k, 3) given in ``frame``, from the placements in
    ``data`` (after ``pinocchio.framesForwardKinematics``)."""
    M = data.oMf[model.getFrameId(frame)]
    return np.asarray(points) @ M.rotation.T + M.translation


def nominal_posture(spec: RobotSpec) -> tuple[pin.Model, NDArray[np.float64]]:
    """The robot's pinocchio model (free-flyer) and nominal posture: SRDF reference, joint
    overrides, then the base height (given, or the lowest foot contact at ``z = 0``).

    Raises
    ------
    ValueError
        For an unknown reference posture, joint pattern or contact frame (a
        :class:`RobotSpec` always has a free flyer: its ``__post_init__`` checks).
    """
    model = load_robot(data_path(spec.urdf), floating_base=True)
    q = np.array(pin.neutral(model), dtype=float)
    if spec.srdf is not None:
        pin.loadReferenceConfigurations(model, data_path(spec.srdf), False)
        if spec.reference not in model.referenceConfigurations:
            raise ValueError(f"no reference configuration {spec.reference!r} in {spec.srdf}")
        q = np.array(model.referenceConfigurations[spec.reference], dtype=float)
    for pattern, value in spec.joints.items():
        q[match_joints(model, pattern)] = value
    names = {f.name for f in model.frames}
    for label, c in spec.contacts.items():
        if c.frame not in names:
            raise ValueError(f"contact {label}: no frame {c.frame!r} in {spec.urdf}")
    if spec.base_height is not None:
        q[2] = spec.base_height
    else:
        d = model.createData()
        pin.framesForwardKinematics(model, d, q)
        zs = [
            frame_points(model, d, c.frame, c.points)[:, 2] - c.radius
            for c in spec.contacts.values()
            if c.role == "foot"
        ]
        q[2] -= float(np.min(np.concatenate(zs)))
    return model, q
