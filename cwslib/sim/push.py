"""Physics check of posture robustness: push a robot at its CoM in pybullet until a contact fails.

The thesis (Sec. 5.4) optimizes a static posture for the support-region / CWS margin. This module
measures the robustness of a posture in a physics engine instead: the robot is loaded into
pybullet (``DIRECT`` mode) on a terrain made of a ground plane and convex blocks, its joints are
held by stiff position servos, and a horizontal force applied at the whole-body centre of mass is
ramped slowly along each of ``N`` directions until one of the designated contacts slips or lifts.
The smallest failure force over the directions is the measured robustness.

Friction model used by pybullet 3.2.x (checked empirically, see ``tests/test_push.py``):

* the friction coefficient of a contact is the **product** of the two bodies' ``lateralFriction``
  (``btManifoldResult::calculateCombinedFriction``, clamped to 10). This module sets every robot
  link's ``lateralFriction`` to 1, so the terrain body's friction *is* the effective ``mu``;
  beware that pybullet's default is 0.5 for links whose URDF has no ``<contact>`` block;
* by default each contact point has a true (circular) Coulomb **cone**
  (``enableConeFriction=1``). With ``enableConeFriction=0`` the two friction directions are
  bounded independently, which is a square **pyramid** aligned with the world x/y axes on a
  horizontal plane: a box then slips at ``mu m g`` when pushed along x but at
  ``sqrt(2) mu m g`` along the diagonal. :class:`PybulletSession` keeps the cone by default.
  The linearized cones of the CWS (inscribed pyramids) are therefore conservative with respect
  to the simulated contacts.

Typical use (Solo-12 standing on flat ground, mu 0.5)::

    with PybulletSession() as sim:
        add_ground(sim, friction=0.5)
        robot = SimRobot.from_urdf(sim, "solo12")  # q in pinocchio order
        res = push_test(robot, q, ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"])
        res.min_force, res.weakest.mode, res.normalized_forces

Measured on this 2-core machine with the defaults (1 ms step, refine on): Solo-12 about
0.7-1.1 s of wall time per direction (0.25-0.3 ms per step), TALOS about 3 s (0.9-1 ms per
step; 1.6 s with a 2 ms step, which is too coarse for Solo's 7 g feet). ``refine=False``
divides the cost by about 4 and is accurate for sharp failures (boxes, point feet), not
for TALOS's rounded soles.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Literal

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DirectionResult",
    "PushTestResult",
    "PybulletSession",
    "SimContact",
    "SimRobot",
    "StabilityResult",
    "TerrainBox",
    "TerrainPolyhedron",
    "add_free_box",
    "add_ground",
    "add_terrain",
    "check_static_stability",
    "push_directions",
    "push_test",
    "penetrations",
    "quaternion_from_rpy",
    "restrict_collisions",
]

GRAVITY_ACCELERATION = 9.81
"""Magnitude of gravity (m/s^2), as in :data:`cwslib.GRAVITY`."""

FailureMode = Literal["slip", "lift", "loss", "fall", "none", "no_contact"]


# --------------------------------------------------------------------------------------------
# small geometry helpers
# --------------------------------------------------------------------------------------------
def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """Quaternion ``[x, y, z, w]`` of the rotation ``Rz(yaw) Ry(pitch) Rx(roll)``.

    Parameters
    ----------
    roll, pitch, yaw
        Fixed-axis angles (rad) about x, then y, then z (pybullet's and URDF's convention).

    Returns
    -------
    numpy.ndarray
        Unit quaternion ``[qx, qy, qz, qw]`` (pybullet and pinocchio ``q`` ordering).
    """
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ]
    )


def _rotation(quat: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix of a unit quaternion ``[x, y, z, w]``."""
    x, y, z, w = np.asarray(quat, dtype=float)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _rotations(quats: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrices ``(n, 3, 3)`` of unit quaternions ``(n, 4)`` ``[x, y, z, w]``."""
    x, y, z, w = quats.T
    r = np.empty((quats.shape[0], 3, 3))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - z * w)
    r[:, 0, 2] = 2 * (x * z + y * w)
    r[:, 1, 0] = 2 * (x * y + z * w)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - x * w)
    r[:, 2, 0] = 2 * (x * z - y * w)
    r[:, 2, 1] = 2 * (y * z + x * w)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def _quat_multiply(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``a * b`` of quaternions ``[x, y, z, w]``."""
    ax, ay, az, aw = np.asarray(a, dtype=float)
    bx, by, bz, bw = np.asarray(b, dtype=float)
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def _quat_conjugate(a: ArrayLike) -> NDArray[np.float64]:
    x, y, z, w = np.asarray(a, dtype=float)
    return np.array([-x, -y, -z, w])


def push_directions(n: int = 16, offset: float = 0.0) -> NDArray[np.float64]:
    """Angles ``offset + 2 pi k / n`` (rad), ``k = 0..n-1``, of horizontal push directions."""
    if n < 1:
        raise ValueError("need at least one push direction")
    return offset + 2.0 * np.pi * np.arange(n) / n


# --------------------------------------------------------------------------------------------
# session
# --------------------------------------------------------------------------------------------
class PybulletSession:
    """A pybullet physics client in ``DIRECT`` mode (no GUI), disconnected on exit.

    Use as a context manager::

        with PybulletSession(time_step=1e-3) as sim:
            ground = add_ground(sim, friction=0.8)
            ...

    Parameters
    ----------
    time_step
        Fixed simulation step (s). 1 ms resolves stiff position servos and contact onsets well;
        pybullet's default 1/240 s is faster but coarser.
    gravity
        Gravity vector (m/s^2).
    cone_friction
        Keep pybullet's implicit Coulomb cone per contact point (default, ``True``) or use the
        two-direction pyramid (``False``; see the module docstring).
    num_solver_iterations
        Override of the constraint solver's iteration count (pybullet default 50).

    Notes
    -----
    Contacts are rigid: the solver enforces non-penetration at the velocity level with a
    Baumgarte position correction (pybullet's default contact ERP), so resting penetration is
    ~1e-5 m. A rigid robot standing on four feet is statically indeterminate: the solver
    typically loads only a diagonal pair and leaves the other two feet touching with zero
    force (Solo-12 standing: 12.3 N on FR and HL, 0 on FL and HR). Compliant
    contacts (``contact_stiffness``/``contact_damping`` on the terrain) spread the load but let
    the robot sink by ``m g / k``. Several sessions can coexist (each has its own client id).
    """

    def __init__(
        self,
        time_step: float = 1e-3,
        gravity: ArrayLike = (0.0, 0.0, -GRAVITY_ACCELERATION),
        *,
        cone_friction: bool = True,
        num_solver_iterations: int | None = None,
    ) -> None:
        if time_step <= 0:
            raise ValueError("time_step must be positive")
        self.time_step = float(time_step)
        self.gravity = np.asarray(gravity, dtype=float).reshape(3)
        self._client: int | None = pb.connect(pb.DIRECT)
        if self._client < 0:  # pragma: no cover - DIRECT practically never fails
            raise RuntimeError("could not connect to pybullet")
        pb.setGravity(*self.gravity.tolist(), physicsClientId=self._client)
        pb.setTimeStep(self.time_step, physicsClientId=self._client)
        params: dict[str, int] = {"enableConeFriction": int(bool(cone_friction))}
        if num_solver_iterations is not None:
            params["numSolverIterations"] = int(num_solver_iterations)
        pb.setPhysicsEngineParameter(physicsClientId=self._client, **params)
        #: Body ids of the static terrain added with :func:`add_ground` / :func:`add_terrain`.
        self.terrain_ids: list[int] = []

    @property
    def client(self) -> int:
        """The pybullet ``physicsClientId``."""
        if self._client is None:
            raise RuntimeError("the pybullet session is closed")
        return self._client

    @property
    def connected(self) -> bool:
        """Whether the client is still connected."""
        return self._client is not None

    def step(self, n: int = 1) -> None:
        """Advance the simulation by ``n`` steps (no external forces)."""
        for _ in range(int(n)):
            pb.stepSimulation(physicsClientId=self.client)

    def close(self) -> None:
        """Disconnect (idempotent)."""
        if self._client is not None:
            try:
                pb.disconnect(physicsClientId=self._client)
            finally:
                self._client = None

    def __enter__(self) -> PybulletSession:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - safety net only
        try:
            self.close()
        except Exception:
            pass


def _set_surface(
    sim: PybulletSession,
    body: int,
    link: int,
    friction: float,
    contact_stiffness: float | None = None,
    contact_damping: float | None = None,
) -> None:
    """Coulomb friction only: no rolling/spinning friction, no restitution."""
    kwargs: dict[str, float] = {
        "lateralFriction": float(friction),
        "rollingFriction": 0.0,
        "spinningFriction": 0.0,
        "restitution": 0.0,
    }
    if contact_stiffness is not None:
        kwargs["contactStiffness"] = float(contact_stiffness)
        kwargs["contactDamping"] = float(
            contact_damping if contact_damping is not None else 2.0 * math.sqrt(contact_stiffness)
        )
    pb.changeDynamics(body, link, physicsClientId=sim.client, **kwargs)


# --------------------------------------------------------------------------------------------
# terrain
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TerrainBox:
    """A static box (stepping stone, cinder block, wall, table top).

    Parameters
    ----------
    size
        Full side lengths ``(lx, ly, lz)`` (m).
    position
        World position of the box centre.
    orientation
        World orientation quaternion ``[x, y, z, w]`` (see :func:`quaternion_from_rpy`).
    friction
        Coulomb coefficient of the terrain body; the effective contact coefficient is this
        times the robot link's (1 for :class:`SimRobot` links).
    contact_stiffness, contact_damping
        Optional compliant contact (``changeDynamics`` ``contactStiffness``/``contactDamping``,
        N/m and N s/m); ``None`` keeps pybullet's rigid contact with ERP correction.

    Notes
    -----
    Surface choices (made for every terrain body and every robot link): ``rollingFriction``
    and ``spinningFriction`` are 0, so a contact point transmits only a Coulomb force, as in
    the point-contact model of the CWS; the torsional resistance of a flat foot then comes
    from its several contact points, as for the CWS of a foot with four corner contacts.
    ``restitution`` is 0 (Solo's URDF asks for 0.5). Rigid contacts are the default: the
    compliant option spreads the load of statically indeterminate stances (see
    :class:`PybulletSession`) but adds a penetration ``m g / k`` that has to stay well below
    the lift threshold of :func:`push_test`; pybullet's ``frictionAnchor`` (a positional
    friction constraint against drift) is left off, so the creep of a loaded contact point is
    visible to the slip detector.
    """

    size: tuple[float, float, float]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    friction: float = 1.0
    contact_stiffness: float | None = None
    contact_damping: float | None = None


@dataclass(frozen=True)
class TerrainPolyhedron:
    """A static convex polyhedron given by its vertices (the convex hull is used).

    Parameters
    ----------
    vertices
        ``(n, 3)`` vertices in the body frame.
    position, orientation, friction, contact_stiffness, contact_damping
        As in :class:`TerrainBox`.
    """

    vertices: tuple[tuple[float, float, float], ...]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    friction: float = 1.0
    contact_stiffness: float | None = None
    contact_damping: float | None = None


def add_ground(
    sim: PybulletSession,
    friction: float = 1.0,
    height: float = 0.0,
    *,
    contact_stiffness: float | None = None,
    contact_damping: float | None = None,
) -> int:
    """Add an infinite static ground plane ``z = height`` with normal ``+z``.

    Parameters
    ----------
    sim
        The session.
    friction
        Coulomb coefficient ``mu`` of the ground (see :class:`TerrainBox`).
    height
        Height of the plane (m).
    contact_stiffness, contact_damping
        Optional compliant contact, see :class:`TerrainBox`.

    Returns
    -------
    int
        The pybullet body id (also appended to ``sim.terrain_ids``).
    """
    shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=sim.client)
    body = pb.createMultiBody(
        0.0, shape, basePosition=[0.0, 0.0, float(height)], physicsClientId=sim.client
    )
    _set_surface(sim, body, -1, friction, contact_stiffness, contact_damping)
    sim.terrain_ids.append(body)
    return body


def add_terrain(
    sim: PybulletSession,
    shapes: TerrainBox | TerrainPolyhedron | Sequence[TerrainBox | TerrainPolyhedron],
) -> list[int]:
    """Add static convex terrain bodies.

    Parameters
    ----------
    sim
        The session.
    shapes
        One or several :class:`TerrainBox` / :class:`TerrainPolyhedron`.

    Returns
    -------
    list of int
        Body ids, in order (also appended to ``sim.terrain_ids``).
    """
    if isinstance(shapes, TerrainBox | TerrainPolyhedron):
        shapes = [shapes]
    ids: list[int] = []
    for s in shapes:
        if isinstance(s, TerrainBox):
            half = [0.5 * float(v) for v in s.size]
            if min(half) <= 0:
                raise ValueError(f"box size must be positive, got {s.size}")
            shape = pb.createCollisionShape(
                pb.GEOM_BOX, halfExtents=half, physicsClientId=sim.client
            )
        elif isinstance(s, TerrainPolyhedron):
            verts = np.asarray(s.vertices, dtype=float)
            if verts.ndim != 2 or verts.shape[1] != 3 or verts.shape[0] < 4:
                raise ValueError("a polyhedron needs an (n >= 4, 3) vertex array")
            shape = pb.createCollisionShape(
                pb.GEOM_MESH, vertices=verts.tolist(), physicsClientId=sim.client
            )
        else:
            raise TypeError(f"unsupported terrain shape {type(s).__name__}")
        body = pb.createMultiBody(
            0.0,
            shape,
            basePosition=[float(v) for v in s.position],
            baseOrientation=[float(v) for v in s.orientation],
            physicsClientId=sim.client,
        )
        _set_surface(sim, body, -1, s.friction, s.contact_stiffness, s.contact_damping)
        sim.terrain_ids.append(body)
        ids.append(body)
    return ids


# --------------------------------------------------------------------------------------------
# robot
# --------------------------------------------------------------------------------------------
_PACKAGE_RE = re.compile(r"package://([^/\"']+)/")


def _package_search_path(urdf: Path) -> Path | None:
    """Directory containing the package named in the URDF's first ``package://`` URI."""
    try:
        text = urdf.read_text(errors="replace")
    except OSError:  # pragma: no cover
        return None
    m = _PACKAGE_RE.search(text)
    if m is None:
        return None
    pkg = m.group(1)
    for parent in urdf.resolve().parents:
        if (parent / pkg).is_dir():
            return parent
        if parent.name == pkg:
            return parent.parent
    try:  # example-robot-data wheels: <share>/example-robot-data/robots/...
        from cwslib.robots.models import robot_data_dir

        share = robot_data_dir().parent.parent
        if (share / pkg).is_dir():
            return share
    except (ImportError, FileNotFoundError):  # pragma: no cover
        pass
    return None


class SimRobot:
    """A multibody in a :class:`PybulletSession`, addressed with pinocchio-style ``q``.

    ``q`` is ``[x, y, z, qx, qy, qz, qw, joints...]`` for a floating base (the pose of the
    URDF root *link frame*, as pinocchio's ``JointModelFreeFlyer``) followed by the joints in
    the order of :attr:`joint_names` (pinocchio's order when built with a model); for a fixed
    base only the joints. Joints are matched to pybullet joint indices by name.

    Use :meth:`from_urdf` for a robot and :func:`add_free_box` for a single free body.

    Notes
    -----
    pybullet pitfalls handled here: the base pose reported/set by
    ``get/resetBasePositionAndOrientation`` is the base's *inertial* frame (converted to the
    URDF link frame here); URDF inertias are ignored unless ``URDF_USE_INERTIA_FROM_FILE`` is
    passed; links without a URDF ``<contact>`` block get ``lateralFriction`` 0.5 (all links are
    reset to 1, restitution 0, no rolling/spinning friction); fixed joints stay separate links
    (so pinocchio *frames* such as ``FL_FOOT`` are pybullet links); mesh collisions of moving
    bodies are convex hulls; self-collision is off; ``package://`` URIs are resolved through
    ``setAdditionalSearchPath``.
    """

    def __init__(
        self,
        sim: PybulletSession,
        body_id: int,
        *,
        floating_base: bool = True,
        joint_names: Sequence[str] | None = None,
        joint_nq: Sequence[int] | None = None,
        link_friction: float | None = 1.0,
    ) -> None:
        self.sim = sim
        self.body_id = int(body_id)
        self.floating_base = bool(floating_base)
        c = sim.client
        n = pb.getNumJoints(self.body_id, physicsClientId=c)
        base_name = pb.getBodyInfo(self.body_id, physicsClientId=c)[0].decode() or "base"
        #: link name -> pybullet link index (the root link is -1).
        self.link_index: dict[str, int] = {base_name: -1, "base": -1}
        pb_joint: dict[str, int] = {}
        movable: list[str] = []
        for j in range(n):
            info = pb.getJointInfo(self.body_id, j, physicsClientId=c)
            name = info[1].decode()
            self.link_index[info[12].decode()] = j
            pb_joint[name] = j
            if info[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC):
                movable.append(name)
        self.base_link_name = base_name
        if joint_names is None:
            joint_names = movable
            joint_nq = [1] * len(movable)
        elif joint_nq is None:
            joint_nq = [1] * len(joint_names)
        missing = [nm for nm in joint_names if nm not in pb_joint]
        if missing:
            raise ValueError(f"joints {missing} are not in the pybullet body")
        #: Controlled joint names, in ``q`` order.
        self.joint_names: list[str] = list(joint_names)
        self._joint_nq: list[int] = [int(v) for v in joint_nq]
        #: pybullet joint index of each entry of :attr:`joint_names`.
        self.joint_indices: list[int] = [pb_joint[nm] for nm in self.joint_names]
        #: Movable pybullet joints absent from ``q`` (e.g. not in the pinocchio model): they
        #: are reset to 0 and held there.
        self.extra_joint_indices: list[int] = [
            pb_joint[nm] for nm in movable if nm not in set(self.joint_names)
        ]
        self._links = list(range(n))
        masses = [pb.getDynamicsInfo(self.body_id, j, physicsClientId=c)[0] for j in range(-1, n)]
        self._masses = np.asarray(masses, dtype=float)
        #: Total mass (kg) of all links, base included.
        self.mass = float(self._masses.sum())
        dyn = pb.getDynamicsInfo(self.body_id, -1, physicsClientId=c)
        self._base_inertial_pos = np.asarray(dyn[3], dtype=float)
        self._base_inertial_quat = np.asarray(dyn[4], dtype=float)
        if link_friction is not None:
            for j in range(-1, n):
                _set_surface(sim, self.body_id, j, link_friction)
        self._groups: dict[int, frozenset[int]] = {}
        self._kp = 1.0
        self._kd = 1.0
        self._max_force = 20.0 * max(self.mass, 1e-3) * GRAVITY_ACCELERATION
        every = self.joint_indices + self.extra_joint_indices
        if every:  # disable pybullet's default velocity motors until hold()
            pb.setJointMotorControlArray(
                self.body_id,
                every,
                pb.VELOCITY_CONTROL,
                forces=[0.0] * len(every),
                physicsClientId=c,
            )

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_urdf(
        cls,
        sim: PybulletSession,
        urdf: str | Path,
        *,
        model: object | None = None,
        floating_base: bool = True,
        q: ArrayLike | None = None,
    ) -> SimRobot:
        """Load a URDF (free-flyer or fixed base).

        Parameters
        ----------
        sim
            The session.
        urdf
            Path of the URDF, or a :data:`cwslib.robots.ROBOT_REGISTRY` name (``"solo12"``).
        model
            Optional ``pinocchio.Model`` of the same URDF: fixes the ``q`` joint order (joints
            with ``nq == 2``, i.e. continuous, are read as ``(cos, sin)``). If omitted a model
            is built with pinocchio when available, else pybullet's joint order is used.
        floating_base
            Free-flyer base (pybullet's floating base) or fixed base.
        q
            Optional initial configuration, see :meth:`reset`.

        Returns
        -------
        SimRobot
        """
        path = Path(urdf)
        if not path.is_file():
            from cwslib.robots.models import robot_urdf_path

            path = robot_urdf_path(str(urdf))
        search = _package_search_path(path)
        if search is not None:
            pb.setAdditionalSearchPath(str(search), physicsClientId=sim.client)
        flags = pb.URDF_USE_INERTIA_FROM_FILE
        body = pb.loadURDF(
            str(path), useFixedBase=not floating_base, flags=flags, physicsClientId=sim.client
        )
        if body < 0:  # pragma: no cover - loadURDF raises on failure
            raise RuntimeError(f"pybullet could not load {path}")
        if model is None:
            try:
                import pinocchio as pin

                model = (
                    pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
                    if floating_base
                    else pin.buildModelFromUrdf(str(path))
                )
            except ImportError:  # pragma: no cover
                model = None
        names: list[str] | None = None
        nqs: list[int] | None = None
        if model is not None:
            names, nqs = [], []
            first = 2 if floating_base else 1
            for i in range(first, model.njoints):  # type: ignore[attr-defined]
                nq = int(model.joints[i].nq)  # type: ignore[attr-defined]
                if nq == 0:
                    continue
                if nq not in (1, 2):
                    raise ValueError(f"unsupported joint {model.names[i]} with nq={nq}")
                names.append(str(model.names[i]))  # type: ignore[attr-defined]
                nqs.append(nq)
        robot = cls(sim, body, floating_base=floating_base, joint_names=names, joint_nq=nqs)
        if q is not None:
            robot.reset(q)
        return robot

    # -- state -------------------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Length of ``q``."""
        return (7 if self.floating_base else 0) + sum(self._joint_nq)

    def _split_q(self, q: ArrayLike) -> tuple[NDArray[np.float64] | None, NDArray[np.float64]]:
        q = np.asarray(q, dtype=float).ravel()
        if q.size != self.nq:
            raise ValueError(f"q has {q.size} entries, expected {self.nq}")
        base = q[:7] if self.floating_base else None
        k = 7 if self.floating_base else 0
        angles = []
        for nq in self._joint_nq:
            angles.append(q[k] if nq == 1 else math.atan2(q[k + 1], q[k]))
            k += nq
        return base, np.asarray(angles, dtype=float)

    def reset(self, q: ArrayLike, *, hold: bool = True) -> None:
        """Teleport to ``q`` with zero velocity and (optionally) servo the joints to it.

        Cached contact points are discarded first, so that simulations started from the same
        ``q`` are reproducible.

        Parameters
        ----------
        q
            Configuration, see the class docstring.
        hold
            Set the position servos' targets to the joint values of ``q`` (:meth:`hold`).
        """
        base, angles = self._split_q(q)
        c = self.sim.client
        # Drop the cached contact manifolds (and their warm-start impulses) so that repeated
        # resets give bit-identical simulations: move the body far away, refresh contacts.
        pos0, quat0 = self.base_pose()
        self.set_base_pose(pos0 + np.array([0.0, 0.0, 1.0e3]), quat0)
        pb.performCollisionDetection(physicsClientId=c)
        if base is not None:
            self.set_base_pose(base[:3], base[3:7])
        else:
            self.set_base_pose(pos0, quat0)
        for j, a in zip(self.joint_indices, angles, strict=True):
            pb.resetJointState(self.body_id, j, float(a), 0.0, physicsClientId=c)
        for j in self.extra_joint_indices:
            pb.resetJointState(self.body_id, j, 0.0, 0.0, physicsClientId=c)
        if hold:
            self.hold(angles)

    def set_base_pose(self, position: ArrayLike, quaternion: ArrayLike) -> None:
        """Set the URDF root-link frame pose, with zero base velocity."""
        pos = np.asarray(position, dtype=float)
        quat = np.asarray(quaternion, dtype=float)
        quat = quat / np.linalg.norm(quat)
        ipos = pos + _rotation(quat) @ self._base_inertial_pos
        iquat = _quat_multiply(quat, self._base_inertial_quat)
        c = self.sim.client
        pb.resetBasePositionAndOrientation(
            self.body_id, ipos.tolist(), iquat.tolist(), physicsClientId=c
        )
        pb.resetBaseVelocity(self.body_id, [0.0] * 3, [0.0] * 3, physicsClientId=c)

    def base_pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """URDF root-link frame pose ``(position, quaternion [x, y, z, w])``."""
        ipos, iquat = pb.getBasePositionAndOrientation(
            self.body_id, physicsClientId=self.sim.client
        )
        quat = _quat_multiply(iquat, _quat_conjugate(self._base_inertial_quat))
        pos = np.asarray(ipos) - _rotation(quat) @ self._base_inertial_pos
        return pos, quat

    def configuration(self) -> NDArray[np.float64]:
        """Current ``q`` (same layout as :meth:`reset`)."""
        parts: list[NDArray[np.float64]] = []
        if self.floating_base:
            pos, quat = self.base_pose()
            parts += [pos, quat]
        if self.joint_indices:
            states = pb.getJointStates(
                self.body_id, self.joint_indices, physicsClientId=self.sim.client
            )
            vals: list[float] = []
            for s, nq in zip(states, self._joint_nq, strict=True):
                vals += [s[0]] if nq == 1 else [math.cos(s[0]), math.sin(s[0])]
            parts.append(np.asarray(vals))
        return np.concatenate(parts) if parts else np.zeros(0)

    def hold(
        self,
        joint_positions: ArrayLike,
        *,
        position_gain: float | None = None,
        velocity_gain: float | None = None,
        max_force: float | None = None,
    ) -> None:
        """Servo the joints to ``joint_positions`` with stiff ``POSITION_CONTROL``.

        pybullet's position motor is a velocity constraint with target
        ``position_gain * (q* - q) / dt + velocity_gain * (0 - qdot)``, bounded by
        ``max_force``; gains of 1 make the joints practically rigid (errors ~1e-4 rad on
        Solo-12) without the instability of an explicit stiff PD.

        Parameters
        ----------
        joint_positions
            Targets, one per entry of :attr:`joint_names` (angles for continuous joints).
        position_gain, velocity_gain
            Motor gains (default 1, 1; kept for later calls once set).
        max_force
            Force/torque limit of every motor (default ``20 m g`` in N or N m, i.e. never
            saturated for the robots at hand).
        """
        if position_gain is not None:
            self._kp = float(position_gain)
        if velocity_gain is not None:
            self._kd = float(velocity_gain)
        if max_force is not None:
            self._max_force = float(max_force)
        target = np.asarray(joint_positions, dtype=float).ravel()
        if target.size != len(self.joint_indices):
            raise ValueError(f"expected {len(self.joint_indices)} joint targets")
        indices = self.joint_indices + self.extra_joint_indices
        target = np.concatenate([target, np.zeros(len(self.extra_joint_indices))])
        if not indices:
            return
        k = len(indices)
        pb.setJointMotorControlArray(
            self.body_id,
            indices,
            pb.POSITION_CONTROL,
            targetPositions=target.tolist(),
            targetVelocities=[0.0] * k,
            forces=[self._max_force] * k,
            positionGains=[self._kp] * k,
            velocityGains=[self._kd] * k,
            physicsClientId=self.sim.client,
        )

    # -- kinematics --------------------------------------------------------------------------
    def link_com_positions(self) -> NDArray[np.float64]:
        """``(n_links + 1, 3)`` world positions of the link centres of mass (base first)."""
        c = self.sim.client
        base = pb.getBasePositionAndOrientation(self.body_id, physicsClientId=c)[0]
        if not self._links:
            return np.asarray([base], dtype=float)
        states = pb.getLinkStates(
            self.body_id, self._links, computeForwardKinematics=1, physicsClientId=c
        )
        return np.asarray([base] + [s[0] for s in states], dtype=float)

    def com(self) -> NDArray[np.float64]:
        """Whole-body centre of mass in the world frame (mass-weighted link CoMs)."""
        return self._masses @ self.link_com_positions() / self.mass

    def link_frame(self, link: str | int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World pose ``(position, rotation matrix)`` of a link's URDF frame."""
        idx = self.resolve_link(link)
        c = self.sim.client
        if idx < 0:
            pos, quat = self.base_pose()
            return pos, _rotation(quat)
        s = pb.getLinkState(self.body_id, idx, computeForwardKinematics=1, physicsClientId=c)
        return np.asarray(s[4]), _rotation(s[5])

    def _frames(
        self, indices: Sequence[int]
    ) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """World poses of several links' *inertial* frames (any rigid frame will do)."""
        c = self.sim.client
        out: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        links = [i for i in indices if i >= 0]
        states = (
            pb.getLinkStates(self.body_id, links, computeForwardKinematics=1, physicsClientId=c)
            if links
            else []
        )
        it = iter(states)
        for i in indices:
            if i < 0:
                pos, quat = pb.getBasePositionAndOrientation(self.body_id, physicsClientId=c)
            else:
                s = next(it)
                pos, quat = s[0], s[1]
            out.append((np.asarray(pos, dtype=float), _rotation(quat)))
        return out

    def rigid_group(self, link: str | int) -> frozenset[int]:
        """The links rigidly attached to ``link`` through fixed joints (itself included).

        A pinocchio contact frame is often a collision-less link welded to the body that
        touches (TALOS's ``left_sole_link`` under the ankle ``leg_left_6_link``, the gripper
        frame whose fingertips touch): contacts are monitored on the whole group."""
        idx = self.resolve_link(link)
        if idx not in self._groups:
            c = self.sim.client
            adj: dict[int, set[int]] = {}
            for j in self._links:
                info = pb.getJointInfo(self.body_id, j, physicsClientId=c)
                if info[2] == pb.JOINT_FIXED:
                    adj.setdefault(j, set()).add(int(info[16]))
                    adj.setdefault(int(info[16]), set()).add(j)
            seen, todo = {idx}, [idx]
            while todo:
                for k in adj.get(todo.pop(), ()):
                    if k not in seen:
                        seen.add(k)
                        todo.append(k)
            self._groups[idx] = frozenset(seen)
        return self._groups[idx]

    def resolve_link(self, link: str | int) -> int:
        """pybullet link index of a link name (or pass an index through)."""
        if isinstance(link, int | np.integer):
            return int(link)
        try:
            return self.link_index[link]
        except KeyError:
            raise KeyError(f"no link {link!r}; links: {sorted(self.link_index)}") from None


def add_free_box(
    sim: PybulletSession,
    size: ArrayLike,
    mass: float,
    position: ArrayLike = (0.0, 0.0, 0.0),
    orientation: ArrayLike = (0.0, 0.0, 0.0, 1.0),
    *,
    friction: float = 1.0,
) -> SimRobot:
    """A free (dynamic) box as a joint-less :class:`SimRobot` (link name ``"base"``).

    Parameters
    ----------
    sim
        The session.
    size
        Full side lengths (m).
    mass
        Mass (kg); the inertia is the uniform box's.
    position, orientation
        Initial pose of the box centre.
    friction
        ``lateralFriction`` of the box (the contact coefficient is its product with the
        terrain's).

    Returns
    -------
    SimRobot
        With ``q = [x, y, z, qx, qy, qz, qw]``.
    """
    half = (0.5 * np.asarray(size, dtype=float)).tolist()
    shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=sim.client)
    body = pb.createMultiBody(
        float(mass),
        shape,
        basePosition=list(map(float, position)),
        baseOrientation=list(map(float, orientation)),
        physicsClientId=sim.client,
    )
    return SimRobot(sim, body, floating_base=True, joint_names=[], link_friction=friction)


def restrict_collisions(robot: SimRobot, body: int, links: Sequence[str | int]) -> list[str]:
    """Let terrain ``body`` collide only with the rigid groups of ``links``.

    For a support only a hand is meant to touch (a table top without legs): the posture
    problem keeps the contacts on their surfaces and the listed frames above the ground but
    models no other collision with the terrain. Returns the names of the other links that
    overlap ``body`` at the current state (an unintended collision the filter hides; report
    it).

    Parameters
    ----------
    robot
        The robot.
    body
        Terrain body id.
    links
        Links (names or indices) whose rigid groups keep colliding with ``body``.
    """
    c = robot.sim.client
    keep: set[int] = set()
    for link in links:
        keep |= robot.rigid_group(link)
    pb.performCollisionDetection(physicsClientId=c)
    names = {v: k for k, v in robot.link_index.items() if k != "base"}
    hidden = sorted(
        {
            names.get(p[3], str(p[3]))
            for p in pb.getClosestPoints(robot.body_id, body, 0.0, physicsClientId=c)
            if p[3] not in keep and p[8] < 0.0
        }
    )
    for li in [-1, *robot._links]:
        if li not in keep:
            pb.setCollisionFilterPair(robot.body_id, body, li, -1, 0, physicsClientId=c)
    return hidden


def penetrations(
    robot: SimRobot, bodies: Sequence[int] | None = None, depth: float = 1e-3
) -> dict[str, float]:
    """Links overlapping terrain by more than ``depth`` at the current state: name -> the
    deepest penetration (m, positive). A diagnostic of postures before simulating them."""
    c = robot.sim.client
    pb.performCollisionDetection(physicsClientId=c)
    names = {v: k for k, v in robot.link_index.items() if k != "base"}
    out: dict[str, float] = {}
    for b in robot.sim.terrain_ids if bodies is None else bodies:
        for p in pb.getClosestPoints(robot.body_id, b, 0.0, physicsClientId=c):
            if p[8] < -depth:
                nm = names.get(p[3], str(p[3]))
                out[nm] = max(out.get(nm, 0.0), -float(p[8]))
    return out


# --------------------------------------------------------------------------------------------
# contacts and failure detection
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SimContact:
    """A contact to monitor: a robot link touching terrain.

    Parameters
    ----------
    link
        Robot link name (URDF link; pinocchio frames of fixed joints such as ``FL_FOOT`` are
        pybullet links) or ``"base"``.
    terrain
        Terrain body id, or ``None`` for any body in ``sim.terrain_ids``.
    label
        Name used in results (defaults to ``link``).
    """

    link: str
    terrain: int | None = None
    label: str | None = None

    @property
    def name(self) -> str:
        """The label, or the link name."""
        return self.label if self.label is not None else self.link


@dataclass
class _Anchor:
    """Settled contact points of one contact, fixed in the link's inertial frame."""

    contact: SimContact
    link: int
    bodies: list[int]
    local_points: NDArray[np.float64]  # (k, 3)
    world_points: NDArray[np.float64]  # (k, 3) settled positions
    normal: NDArray[np.float64]  # terrain -> robot
    normal_force: float


def _contact_points(robot: SimRobot, link: int, bodies: Sequence[int]) -> list[tuple]:
    """Contact points between the terrain ``bodies`` and the rigid group of ``link`` (the
    links welded to it by fixed joints, :meth:`SimRobot.rigid_group`)."""
    c = robot.sim.client
    group = robot.rigid_group(link)
    pts: list[tuple] = []
    for b in bodies:
        if len(group) == 1:
            pts += pb.getContactPoints(robot.body_id, b, linkIndexA=link, physicsClientId=c)
        else:
            pts += [
                p
                for p in pb.getContactPoints(robot.body_id, b, physicsClientId=c)
                if p[3] in group
            ]
    return pts


def _terrain_bodies(sim: PybulletSession, contact: SimContact) -> list[int]:
    return [contact.terrain] if contact.terrain is not None else list(sim.terrain_ids)


def _make_anchors(
    robot: SimRobot, contacts: Sequence[SimContact]
) -> tuple[list[_Anchor], list[str]]:
    anchors: list[_Anchor] = []
    missing: list[str] = []
    frames = robot._frames([robot.resolve_link(ct.link) for ct in contacts])
    for ct, (pos, rot) in zip(contacts, frames, strict=True):
        link = robot.resolve_link(ct.link)
        bodies = _terrain_bodies(robot.sim, ct)
        pts = _contact_points(robot, link, bodies)
        pts = [p for p in pts if p[8] <= 1e-4]  # touching (distance <= 0.1 mm)
        if not pts:
            missing.append(ct.name)
            continue
        world = np.asarray([p[5] for p in pts], dtype=float)
        normals = np.asarray([p[7] for p in pts], dtype=float)
        n = normals.sum(axis=0)
        n = n / np.linalg.norm(n)
        local = (world - pos) @ rot  # rot^T (p - pos), row-wise
        fn = float(sum(p[9] for p in pts))
        anchors.append(_Anchor(ct, link, bodies, local, world, n, fn))
    return anchors, missing


class _FailureDetector:
    """Tracks the settled contact points of every anchor (vectorized); reports slip or lift."""

    def __init__(
        self,
        robot: SimRobot,
        anchors: Sequence[_Anchor],
        slip_threshold: float,
        lift_threshold: float,
        onset_speed: float,
        loss_steps: int | None,
        onset_window: float = 0.02,
        fall_threshold: float = 0.02,
    ) -> None:
        self.robot = robot
        self.anchors = list(anchors)
        self.links = [a.link for a in self.anchors]
        self._pb_links = [i for i in self.links if i >= 0]
        self._has_base = any(i < 0 for i in self.links)
        counts = [len(a.local_points) for a in self.anchors]
        #: anchor index of every stacked point; first point of every anchor
        self._owner = np.repeat(np.arange(len(self.anchors)), counts)
        self._starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(int)
        self._local = np.vstack([a.local_points for a in self.anchors])
        self._world0 = np.vstack([a.world_points for a in self.anchors])
        self._normal = np.vstack(
            [np.tile(a.normal, (n, 1)) for a, n in zip(self.anchors, counts, strict=True)]
        )
        self.slip_threshold = slip_threshold
        self.lift_threshold = lift_threshold
        #: speeds are displacements over a sliding window of ``window`` steps (filters the
        #: contact chatter of statically indeterminate stances)
        self.window = max(1, round(onset_window / robot.sim.time_step))
        self.onset_disp = onset_speed * robot.sim.time_step * self.window
        self.loss_steps = loss_steps
        self.fall_threshold = fall_threshold
        self._base0 = np.asarray(
            pb.getBasePositionAndOrientation(robot.body_id, physicsClientId=robot.sim.client)[0]
        )
        self.reset()

    def reset(self) -> None:
        m = len(self.anchors)
        self._hist = np.repeat(self._world0[None], self.window, axis=0)
        self._ptr = 0
        self.onset = np.full((m, 2), -1, dtype=int)  # step of last up-crossing of v_on
        self.onset4 = np.full((m, 2), -1, dtype=int)  # then first step above 4 v_on
        self.onset9 = np.full((m, 2), -1, dtype=int)  # then first step above 9 v_on
        self.zero_force = np.zeros(m, dtype=int)
        self.max_disp = np.zeros((m, 2))

    def _points(self) -> NDArray[np.float64]:
        """Current world positions of all stacked anchor points."""
        c = self.robot.sim.client
        body = self.robot.body_id
        states = (
            pb.getLinkStates(body, self._pb_links, computeForwardKinematics=1, physicsClientId=c)
            if self._pb_links
            else []
        )
        it = iter(states)
        base = pb.getBasePositionAndOrientation(body, physicsClientId=c) if self._has_base else None
        pos = np.empty((len(self.links), 3))
        quat = np.empty((len(self.links), 4))
        for i, li in enumerate(self.links):
            s = base if li < 0 else next(it)[:2]
            pos[i], quat[i] = s[0], s[1]  # type: ignore[index]
        rot = _rotations(quat)
        o = self._owner
        return np.einsum("pij,pj->pi", rot[o], self._local) + pos[o]

    def _onset_step(self, i: int, k: int, step: int) -> int:
        """Estimated step at which anchor ``i`` started to move (mode ``k``).

        Past a sharp friction or tipping limit of a linear ramp the contact point's speed grows
        like ``(t - t0)^2``: the crossings ``t1, t2, t3`` of ``v_on, 4 v_on, 9 v_on`` are then
        equally spaced and extrapolate to ``t0 = 2 t1 - t2``. When they are not (gradual
        partial slip, creep), the last up-crossing ``t1`` of ``v_on`` is used.
        """
        t1, t2, t3 = (int(self.onset[i, k]), int(self.onset4[i, k]), int(self.onset9[i, k]))
        if t1 < 0:
            return step
        lag = self.window // 2  # a windowed speed lags the instantaneous one by half a window
        if t2 < 0 or t3 < 0 or t2 <= t1:
            return max(0, t1 - lag)
        ratio = (t3 - t2) / (t2 - t1)
        if 0.6 <= ratio <= 1.6:
            return max(0, 2 * t1 - t2 - lag)
        return max(0, t1 - lag)

    def check(self, step: int) -> tuple[int, str, int] | None:
        """Return ``(anchor index, mode, onset step)`` on failure, else ``None``."""
        pts = self._points()
        nrm = self._normal
        d = pts - self._world0
        dn = np.einsum("pi,pi->p", d, nrm)
        tang = np.linalg.norm(d - dn[:, None] * nrm, axis=1)
        inc = pts - self._hist[self._ptr]
        self._hist[self._ptr] = pts
        self._ptr = (self._ptr + 1) % self.window
        inc_n = np.einsum("pi,pi->p", inc, nrm)
        inc_t = np.linalg.norm(inc - inc_n[:, None] * nrm, axis=1)
        s = self._starts
        per = np.maximum.reduceat(np.column_stack([tang, dn]), s, axis=0)
        speed = np.maximum.reduceat(np.column_stack([inc_t, inc_n]), s, axis=0)
        moving = speed > self.onset_disp
        self.onset[~moving] = -1
        self.onset4[~moving] = -1
        self.onset9[~moving] = -1
        self.onset[moving & (self.onset < 0)] = step
        self.onset4[(speed > 4.0 * self.onset_disp) & (self.onset4 < 0)] = step
        self.onset9[(speed > 9.0 * self.onset_disp) & (self.onset9 < 0)] = step
        np.maximum(self.max_disp, per, out=self.max_disp)
        for i in range(len(self.anchors)):
            if per[i, 0] > self.slip_threshold:
                return i, "slip", self._onset_step(i, 0, step)
            if per[i, 1] > self.lift_threshold:
                return i, "lift", self._onset_step(i, 1, step)
            if self.loss_steps is not None:
                a = self.anchors[i]
                fn = sum(p[9] for p in _contact_points(self.robot, a.link, a.bodies))
                self.zero_force[i] = self.zero_force[i] + 1 if fn <= 1e-9 else 0
                if self.zero_force[i] >= self.loss_steps:
                    return i, "loss", step - self.loss_steps + 1
        base = pb.getBasePositionAndOrientation(
            self.robot.body_id, physicsClientId=self.robot.sim.client
        )[0]
        if np.linalg.norm(np.asarray(base) - self._base0) > self.fall_threshold:
            return -1, "fall", step
        return None


def _run_stage(
    robot: SimRobot,
    detector: _FailureDetector,
    forces: NDArray[np.float64],
    direction: NDArray[np.float64],
    application: str,
) -> tuple[int, int, str, int] | None:
    """Apply ``forces[k] * direction`` at the CoM during step ``k``.

    Returns ``(failure step, anchor index, mode, onset step)`` or ``None``.
    """
    c = robot.sim.client
    body = robot.body_id
    masses = robot._masses
    frac = masses / robot.mass
    links = [-1] + robot._links
    detector.reset()
    for k, f in enumerate(forces):
        if f != 0.0:
            fvec = f * direction
            if application == "base":
                com = robot.com()
                pb.applyExternalForce(
                    body, -1, fvec.tolist(), com.tolist(), pb.WORLD_FRAME, physicsClientId=c
                )
            else:
                coms = robot.link_com_positions()
                for li, w, p in zip(links, frac, coms, strict=True):
                    if w > 0:
                        pb.applyExternalForce(
                            body,
                            li,
                            (w * fvec).tolist(),
                            p.tolist(),
                            pb.WORLD_FRAME,
                            physicsClientId=c,
                        )
        pb.stepSimulation(physicsClientId=c)
        hit = detector.check(k)
        if hit is not None:
            return k, hit[0], hit[1], hit[2]
    return None


# --------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DirectionResult:
    """Outcome of the push along one direction.

    Attributes
    ----------
    angle
        Direction angle (rad) from the world x axis.
    force
        Failure force (N): the push when the failing contact started to move (its speed
        last crossed ``onset_speed`` before the threshold was exceeded); ``inf`` if nothing
        failed up to ``max_force``.
    force_at_detection
        Push when the displacement threshold was exceeded (>= ``force``).
    contact
        Label of the failing contact (``None`` if none failed).
    mode
        ``"slip"``, ``"lift"``, ``"loss"`` (zero normal force for ``loss_steps``), ``"fall"``
        (base moved by ``fall_threshold`` although the contacts did not; ``contact`` is then
        ``None``) or ``"none"``.
    sim_time
        Simulated seconds spent on this direction (all stages).
    wall_time
        Wall-clock seconds spent on this direction.
    coarse_force
        Failure force of the fast first ramp (equal to ``force`` without refinement).
    """

    angle: float
    force: float
    force_at_detection: float
    contact: str | None
    mode: FailureMode
    sim_time: float
    wall_time: float
    coarse_force: float

    @property
    def direction(self) -> NDArray[np.float64]:
        """Unit push direction ``(cos a, sin a, 0)``."""
        return np.array([math.cos(self.angle), math.sin(self.angle), 0.0])


@dataclass(frozen=True)
class StabilityResult:
    """Outcome of holding a posture with no push (:func:`check_static_stability`).

    Attributes
    ----------
    stable
        No contact slipped or lifted and every designated contact touched.
    missing_contacts
        Designated contacts without contact points after settling.
    failed_contact, mode
        First failing contact and how (``None`` / ``"none"`` if stable).
    max_slip, max_lift
        Largest tangential / normal displacement (m) of each contact during the hold.
    normal_forces
        Settled normal force (N) of each touching contact.
    com
        Settled whole-body CoM.
    base_offset
        Vertical shift (m) applied to the base by ``snap``.
    """

    stable: bool
    missing_contacts: tuple[str, ...]
    failed_contact: str | None
    mode: FailureMode
    max_slip: dict[str, float]
    max_lift: dict[str, float]
    normal_forces: dict[str, float]
    com: NDArray[np.float64]
    base_offset: float


@dataclass(frozen=True)
class PushTestResult:
    """Push-test outcome over all directions.

    Attributes
    ----------
    results
        One :class:`DirectionResult` per direction.
    mass
        Total robot mass (kg).
    stability
        The no-push hold that precedes the pushes.
    settings
        Parameters used (ramp rates, thresholds...), for the record.
    """

    results: tuple[DirectionResult, ...]
    mass: float
    stability: StabilityResult
    settings: dict[str, float | int | str | bool] = field(default_factory=dict)

    @property
    def angles(self) -> NDArray[np.float64]:
        """Direction angles (rad)."""
        return np.array([r.angle for r in self.results])

    @property
    def forces(self) -> NDArray[np.float64]:
        """Failure force per direction (N)."""
        return np.array([r.force for r in self.results])

    @property
    def weight(self) -> float:
        """``m g`` (N)."""
        return self.mass * GRAVITY_ACCELERATION

    @property
    def normalized_forces(self) -> NDArray[np.float64]:
        """Failure forces divided by ``m g``."""
        return self.forces / self.weight

    @property
    def min_force(self) -> float:
        """The measured robustness: the smallest failure force (N); 0 if statically unstable."""
        if not self.results:
            return 0.0
        return float(np.min(self.forces))

    @property
    def weakest(self) -> DirectionResult | None:
        """The direction of :attr:`min_force`."""
        if not self.results:
            return None
        return self.results[int(np.argmin(self.forces))]

    def summary(self) -> dict[str, object]:
        """Plain-data summary (JSON-friendly apart from ``inf``)."""
        w = self.weakest
        return {
            "mass": self.mass,
            "stable": self.stability.stable,
            "min_force": self.min_force,
            "min_force_over_mg": self.min_force / self.weight,
            "weakest_angle_deg": None if w is None else math.degrees(w.angle),
            "weakest_contact": None if w is None else w.contact,
            "weakest_mode": None if w is None else w.mode,
            "forces": self.forces.tolist(),
            "modes": [r.mode for r in self.results],
            "contacts": [r.contact for r in self.results],
        }


# --------------------------------------------------------------------------------------------
# procedures
# --------------------------------------------------------------------------------------------
def _normalize_contacts(contacts: Sequence[str | SimContact]) -> list[SimContact]:
    out = [c if isinstance(c, SimContact) else SimContact(str(c)) for c in contacts]
    if not out:
        raise ValueError("at least one contact must be monitored")
    return out


def _snap_offset(robot: SimRobot, contacts: Sequence[SimContact], search: float = 0.1) -> float:
    """Smallest signed distance (m) from the contact links to their terrain (or nan)."""
    best = math.inf
    c = robot.sim.client
    for ct in contacts:
        for link in robot.rigid_group(ct.link):
            for b in _terrain_bodies(robot.sim, ct):
                pts = pb.getClosestPoints(
                    robot.body_id, b, search, linkIndexA=link, physicsClientId=c
                )
                for p in pts:
                    best = min(best, p[8])
    return best if math.isfinite(best) else math.nan


def _settle(
    robot: SimRobot,
    q: ArrayLike,
    contacts: Sequence[SimContact],
    settle_time: float,
    snap: bool,
    snap_clearance: float,
) -> float:
    robot.reset(q)
    offset = 0.0
    if snap and robot.floating_base:
        dist = _snap_offset(robot, contacts)
        if math.isfinite(dist):
            offset = snap_clearance - dist
            qq = np.asarray(q, dtype=float).copy()
            qq[2] += offset
            robot.reset(qq)
    robot.sim.step(max(1, round(settle_time / robot.sim.time_step)))
    return offset


def _stability_from_hold(
    robot: SimRobot,
    contacts: Sequence[SimContact],
    hold_time: float,
    slip_threshold: float,
    lift_threshold: float,
    onset_speed: float,
    loss_steps: int | None,
    base_offset: float,
    fall_threshold: float,
) -> tuple[StabilityResult, list[_Anchor]]:
    anchors, missing = _make_anchors(robot, contacts)
    com = robot.com()
    normal_forces = {a.contact.name: a.normal_force for a in anchors}
    if not anchors:
        res = StabilityResult(
            False, tuple(missing), None, "no_contact", {}, {}, {}, com, base_offset
        )
        return res, anchors
    det = _FailureDetector(
        robot,
        anchors,
        slip_threshold,
        lift_threshold,
        onset_speed,
        loss_steps,
        fall_threshold=fall_threshold,
    )
    n = max(0, round(hold_time / robot.sim.time_step))
    hit = _run_stage(robot, det, np.zeros(n), np.zeros(3), "base") if n else None
    names = [a.contact.name for a in anchors]
    max_slip = {nm: float(det.max_disp[i, 0]) for i, nm in enumerate(names)}
    max_lift = {nm: float(det.max_disp[i, 1]) for i, nm in enumerate(names)}
    failed = None if hit is None or hit[1] < 0 else names[hit[1]]
    mode: FailureMode = "none" if hit is None else hit[2]  # type: ignore[assignment]
    if hit is None and missing:
        mode = "no_contact"
    stable = hit is None and not missing
    res = StabilityResult(
        stable, tuple(missing), failed, mode, max_slip, max_lift, normal_forces, com, base_offset
    )
    return res, anchors


def check_static_stability(
    robot: SimRobot,
    q: ArrayLike,
    contacts: Sequence[str | SimContact],
    *,
    settle_time: float = 0.5,
    hold_time: float = 1.0,
    slip_threshold: float = 5e-3,
    lift_threshold: float = 5e-3,
    loss_steps: int | None = None,
    fall_threshold: float = 0.02,
    snap: bool = True,
    snap_clearance: float = 0.0,
) -> StabilityResult:
    """Put the robot in ``q``, settle, then hold with no push and watch the contacts.

    Parameters
    ----------
    robot
        The robot (its session holds the terrain).
    q
        Configuration (see :class:`SimRobot`).
    contacts
        Contacts that must hold (link names or :class:`SimContact`).
    settle_time
        Seconds simulated before the contact points are recorded.
    hold_time
        Seconds of holding during which no contact may slip or lift.
    slip_threshold, lift_threshold, loss_steps, fall_threshold
        Failure criteria, see :func:`push_test`.
    snap, snap_clearance
        Shift the base vertically so that the closest contact link is ``snap_clearance``
        above its terrain before settling (absorbs collision-geometry offsets, e.g. the
        radius of Solo's spherical feet, or penetration of an optimized posture).

    Returns
    -------
    StabilityResult
    """
    cts = _normalize_contacts(contacts)
    offset = _settle(robot, q, cts, settle_time, snap, snap_clearance)
    res, _ = _stability_from_hold(
        robot,
        cts,
        hold_time,
        slip_threshold,
        lift_threshold,
        1e-3,
        loss_steps,
        offset,
        fall_threshold,
    )
    return res


def push_test(
    robot: SimRobot,
    q: ArrayLike,
    contacts: Sequence[str | SimContact],
    *,
    n_directions: int = 16,
    angles: ArrayLike | None = None,
    ramp_rate: float = 0.5,
    refine: bool = True,
    fine_rate: float = 0.05,
    refine_margin: float = 0.15,
    refine_approach: float = 0.3,
    refine_hold: float = 0.1,
    max_force: float = 2.0,
    settle_time: float = 0.5,
    hold_time: float = 0.5,
    slip_threshold: float = 5e-3,
    lift_threshold: float = 5e-3,
    onset_speed: float = 1e-3,
    onset_window: float = 0.02,
    loss_steps: int | None = None,
    fall_threshold: float = 0.02,
    application: Literal["base", "distributed"] = "base",
    snap: bool = True,
    snap_clearance: float = 0.0,
) -> PushTestResult:
    """Push the robot horizontally at its CoM along several directions until a contact fails.

    For each direction the simulation is restored to the same settled state (``saveState``
    after one settle + hold), then the push ``F(t) d`` is ramped linearly. A contact *slips*
    when one of its settled contact points (fixed to the link) moved more than
    ``slip_threshold`` tangentially to the settled contact normal, and *lifts* when one moved
    more than ``lift_threshold`` along it (this catches a flat foot tipping over an edge). The
    reported force is the push at slip *onset*: when the failing point's speed last rose
    above ``onset_speed`` before the threshold was reached; after the friction saturates a
    body accelerates as ``(F - F*) / m``, so the force at the threshold overshoots ``F*`` by
    ``(6 m d_thr r^2)^(1/3)`` at ramp rate ``r``, while the onset force overshoots by
    ``sqrt(2 m v_on r)`` only.

    With ``refine`` a fast ramp (``ramp_rate``) first brackets the failure (onset ``F_c``,
    detection ``D_c``); the state is restored, the push is raised smoothly (half-cosine over
    ``refine_approach`` seconds) to ``F_s = max((1 - refine_margin) F_c, D_c / 2)``, held for
    ``refine_hold`` seconds, then ramped at ``fine_rate``; if the failing contact was already
    moving before the slow ramp had run for 0.1 s, the stage is repeated from
    ``(1 - refine_margin)`` times the force at which it started moving (at most 3 times).
    The coarse onset of a *gradual* failure (a foot rolling on a rounded sole: speed
    proportional to the ramp rate) is unreliable; the refined one is measured at a 10x
    slower ramp.

    Parameters
    ----------
    robot
        Robot loaded in a session that contains the terrain.
    q
        Posture (see :class:`SimRobot`): base pose + joints.
    contacts
        Contacts to monitor (link names, or :class:`SimContact` to restrict the terrain body).
    n_directions
        Number of equally spaced directions (ignored if ``angles`` is given).
    angles
        Explicit push directions (rad from world x).
    ramp_rate, fine_rate
        Ramp rates in units of ``m g`` per second (so a 2.5 kg and a 90 kg robot take the same
        simulated time per unit of normalized force).
    refine, refine_margin, refine_approach, refine_hold
        Two-stage ramp, see above.
    max_force
        Largest push, in units of ``m g``; directions that survive it report ``inf``.
    settle_time, hold_time
        Seconds to settle from ``q`` and then hold with no push (the static-stability check;
        if something fails then, every direction reports 0 N).
    slip_threshold, lift_threshold
        Displacement thresholds (m).
    onset_speed, onset_window
        Speed (m/s) marking the onset of motion of a contact point, measured as the
        displacement over a sliding window of ``onset_window`` seconds (which filters the
        load chatter of rigid multi-contact stances).
    loss_steps
        If set, a contact whose total normal force stays zero for this many consecutive steps
        also fails (``"loss"``). Off by default: a stiffly held robot on four rigid feet is
        statically indeterminate and often rests with two feet carrying zero force, which is
        not a failure of the posture.
    fall_threshold
        The robot also fails (``"fall"``, no contact named) when its base moved more than this
        (m) from the settled pose although no monitored contact point did, e.g. when pivoting
        about a line through point or edge contacts (the contact points on the axis stay put).
    application
        ``"base"``: one force on the base link applied at the current whole-body CoM
        (``applyExternalForce(..., WORLD_FRAME)``), i.e. exactly the disturbance wrench of a
        CoM push; the stiff joints transmit it. ``"distributed"``: ``m_i / m`` of the force at
        each link's CoM, a uniform acceleration field like a tilted gravity (same total wrench,
        no extra joint loading).
    snap, snap_clearance
        See :func:`check_static_stability`.

    Returns
    -------
    PushTestResult
        Per-direction failure forces, their minimum (the measured robustness), and which
        contact failed and how.
    """
    if application not in ("base", "distributed"):
        raise ValueError("application must be 'base' or 'distributed'")
    if ramp_rate <= 0 or fine_rate <= 0:
        raise ValueError("ramp rates must be positive")
    cts = _normalize_contacts(contacts)
    sim = robot.sim
    dt = sim.time_step
    c = sim.client
    angs = push_directions(n_directions) if angles is None else np.asarray(angles, float).ravel()
    weight = robot.mass * GRAVITY_ACCELERATION
    fmax = max_force * weight
    rate = ramp_rate * weight
    frate = fine_rate * weight
    settings: dict[str, float | int | str | bool] = {
        "time_step": dt,
        "ramp_rate": ramp_rate,
        "fine_rate": fine_rate,
        "refine": refine,
        "refine_margin": refine_margin,
        "refine_approach": refine_approach,
        "refine_hold": refine_hold,
        "max_force": max_force,
        "slip_threshold": slip_threshold,
        "lift_threshold": lift_threshold,
        "onset_speed": onset_speed,
        "onset_window": onset_window,
        "application": application,
        "n_directions": int(angs.size),
    }

    offset = _settle(robot, q, cts, settle_time, snap, snap_clearance)
    stability, anchors = _stability_from_hold(
        robot,
        cts,
        hold_time,
        slip_threshold,
        lift_threshold,
        onset_speed,
        loss_steps,
        offset,
        fall_threshold,
    )
    if not stability.stable:
        fails = tuple(
            DirectionResult(
                float(a), 0.0, 0.0, stability.failed_contact, stability.mode, 0.0, 0.0, 0.0
            )
            for a in angs
        )
        return PushTestResult(fails, robot.mass, stability, settings)

    # re-anchor on the held state that every push starts from
    held, _ = _make_anchors(robot, cts)
    if [a.contact for a in held] == [a.contact for a in anchors]:
        anchors = held
    detector = _FailureDetector(
        robot,
        anchors,
        slip_threshold,
        lift_threshold,
        onset_speed,
        loss_steps,
        onset_window,
        fall_threshold,
    )
    state = pb.saveState(physicsClientId=c)
    results: list[DirectionResult] = []
    try:
        coarse_profile = rate * dt * np.arange(1, int(math.ceil(fmax / (rate * dt))) + 1)
        for a in angs:
            t0 = time.perf_counter()
            d = np.array([math.cos(a), math.sin(a), 0.0])
            pb.restoreState(state, physicsClientId=c)
            hit = _run_stage(robot, detector, coarse_profile, d, application)
            steps = len(coarse_profile) if hit is None else hit[0] + 1
            if hit is None:
                results.append(
                    DirectionResult(
                        float(a),
                        math.inf,
                        math.inf,
                        None,
                        "none",
                        steps * dt,
                        time.perf_counter() - t0,
                        math.inf,
                    )
                )
                continue
            k_fail, i_anchor, mode, k_on = hit
            f_on, f_det = float(coarse_profile[k_on]), float(coarse_profile[k_fail])
            coarse = f_on
            # start the slow ramp below the coarse onset; with gradual failures (rolling on a
            # rounded sole) the coarse onset can be far too low, so not below half the
            # coarse detection force either
            f_start = max((1.0 - refine_margin) * coarse, 0.5 * f_det)
            n_attempts = 4 if refine else 0
            for attempt in range(n_attempts):
                n_up = max(1, round(refine_approach / dt))
                up = f_start * 0.5 * (1.0 - np.cos(np.pi * np.arange(1, n_up + 1) / n_up))
                flat = np.full(round(refine_hold / dt), f_start)
                n_ramp = int(math.ceil(max(fmax - f_start, 0.0) / (frate * dt)))
                ramp = f_start + frate * dt * np.arange(1, n_ramp + 1)
                prof = np.concatenate([up, flat, ramp])
                pb.restoreState(state, physicsClientId=c)
                hit2 = _run_stage(robot, detector, prof, d, application)
                steps += len(prof) if hit2 is None else hit2[0] + 1
                if hit2 is None:  # pragma: no cover - the coarse ramp failed below fmax
                    break
                early = n_up + flat.size + round(0.1 / dt)
                if hit2[3] < early and attempt < n_attempts - 1 and f_start > 0.0:
                    # moving already before (or right after) the slow ramp began: start below
                    # the force at which it started moving this time
                    f_start = (1.0 - refine_margin) * min(float(prof[hit2[3]]), f_start)
                    continue
                k_fail, i_anchor, mode, k_on = hit2
                f_on, f_det = float(prof[k_on]), float(prof[k_fail])
                break
            results.append(
                DirectionResult(
                    float(a),
                    f_on,
                    f_det,
                    anchors[i_anchor].contact.name if i_anchor >= 0 else None,
                    mode,  # type: ignore[arg-type]
                    steps * dt,
                    time.perf_counter() - t0,
                    coarse,
                )
            )
    finally:
        pb.removeState(state, physicsClientId=c)
    return PushTestResult(tuple(results), robot.mass, stability, settings)
