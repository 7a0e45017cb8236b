"""Loading the robots used in the reproduction from the ``example-robot-data`` package.

``example-robot-data`` 6.0.0 (the pip wheel) ships only data: the URDFs live under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots``. Its Python loader
(``example-robot-data-loaders``) downgrades the data package and is not used; models are built
directly with :func:`pinocchio.buildModelFromUrdf`.
"""

from __future__ import annotations

import importlib.metadata
import os
import site
import sys
from pathlib import Path

import pinocchio as pin

__all__ = [
    "ROBOT_REGISTRY",
    "data_path",
    "has_free_flyer",
    "load_robot",
    "robot_data_dir",
    "robot_mass",
    "robot_urdf_path",
]

_DATA_SUBDIR = Path("cmeel.prefix") / "share" / "example-robot-data" / "robots"

#: Short robot names -> URDF path relative to :func:`robot_data_dir`. talos and solo12 are
#: used with a free-flyer base, ur5 and the allegro hand with a fixed base.
ROBOT_REGISTRY: dict[str, str] = {
    "talos": "talos_data/robots/talos_reduced.urdf",
    "solo12": "solo_description/robots/solo12.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "allegro": "allegro_hand_description/urdf/allegro_right_hand.urdf",
}


def _candidate_roots() -> list[Path]:
    roots: list[Path] = []
    try:
        dist = importlib.metadata.distribution("example-robot-data")
        roots.append(Path(str(dist.locate_file(""))))
    except importlib.metadata.PackageNotFoundError:
        pass
    try:
        roots.extend(Path(p) for p in site.getsitepackages())
    except AttributeError:  # pragma: no cover - some embedded interpreters lack it
        pass
    roots.extend(Path(p) for p in sys.path if p)
    py = f"python{sys.version_info.major}.{sys.version_info.minor}"
    roots.append(Path(sys.prefix) / "lib" / py / "site-packages")
    return roots


def robot_data_dir() -> Path:
    """Return the ``example-robot-data`` robots directory.

    The directory is ``<site-packages>/cmeel.prefix/share/example-robot-data/robots``; it is
    located through the installed ``example-robot-data`` distribution (falling back to the
    interpreter's site-packages and ``sys.path``).

    Returns
    -------
    Path
        Existing directory containing ``talos_data``, ``solo_description``, ...

    Raises
    ------
    FileNotFoundError
        If the data package is not installed.
    """
    seen: set[Path] = set()
    for root in _candidate_roots():
        cand = (root / _DATA_SUBDIR).resolve()
        if cand in seen:
            continue
        seen.add(cand)
        if cand.is_dir():
            return cand
    raise FileNotFoundError(
        f"example-robot-data robots directory ({_DATA_SUBDIR}) not found in site-packages; "
        "install the `example-robot-data` wheel"
    )


def robot_urdf_path(name_or_path: str | os.PathLike[str]) -> Path:
    """Resolve a registry name (see :data:`ROBOT_REGISTRY`) or a URDF path to an existing file.

    Parameters
    ----------
    name_or_path
        ``"talos"``, ``"solo12"``, ``"ur5"``, ``"allegro"``, or a path to a URDF file.

    Returns
    -------
    Path
        Path of the URDF file.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    """
    key = str(name_or_path)
    if key in ROBOT_REGISTRY:
        path = robot_data_dir() / ROBOT_REGISTRY[key]
    else:
        path = Path(name_or_path).expanduser()
        if path.suffix.lower() != ".urdf" and not path.exists():
            raise FileNotFoundError(
                f"unknown robot {key!r}: expected one of {sorted(ROBOT_REGISTRY)} or a URDF path"
            )
    if not path.is_file():
        raise FileNotFoundError(f"URDF file not found: {path}")
    return path


def data_path(path: str | os.PathLike[str]) -> str:
    """A registry name (its URDF), an existing file, or a path relative to
    :func:`robot_data_dir` (e.g. ``solo_description/srdf/solo.srdf``).

    Raises
    ------
    FileNotFoundError
        If no such file exists.
    """
    if str(path) in ROBOT_REGISTRY:
        return str(robot_urdf_path(str(path)))
    p = Path(path).expanduser()
    if p.is_file():
        return str(p)
    q = robot_data_dir() / path
    if q.is_file():
        return str(q)
    raise FileNotFoundError(f"no file {str(path)!r} (nor {q})")


def load_robot(name_or_path: str | os.PathLike[str], floating_base: bool = True) -> pin.Model:
    """Build a pinocchio model of a robot.

    Parameters
    ----------
    name_or_path
        Registry name (``"talos"`` = ``talos_reduced.urdf``, ``"solo12"``, ``"ur5"``,
        ``"allegro"`` = right hand) or a path to any URDF file.
    floating_base
        If true, the root link is attached to the world by a ``JointModelFreeFlyer``
        (``q = [x, y, z, qx, qy, qz, qw, ...]``, ``v = [v_local, omega_local, ...]``); otherwise
        the root link is fixed. Note that with a fixed base pinocchio stores the root link's
        inertia on the universe joint, which ``centerOfMass`` and ``computeTotalMass`` ignore
        (talos_reduced: 90.27 kg floating vs 76.73 kg fixed).

    Returns
    -------
    pinocchio.Model
        The kinematic/inertial model (no geometry).
    """
    path = robot_urdf_path(name_or_path)
    if floating_base:
        model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(str(path))
    return model


def robot_mass(model: pin.Model) -> float:
    """Total mass of the moving bodies, as pinocchio's ``computeTotalMass``.

    The inertia attached to the universe (joint 0; the root link of a fixed-base model) is
    excluded, consistently with ``centerOfMass`` and ``computeCentroidalMap``.

    Parameters
    ----------
    model
        Pinocchio model.

    Returns
    -------
    float
        Mass in kg.
    """
    return float(sum(model.inertias[i].mass for i in range(1, model.njoints)))


def has_free_flyer(model: pin.Model) -> bool:
    """Whether the model's root joint is a ``JointModelFreeFlyer`` (``q[:7]`` = base pose)."""
    return model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"
