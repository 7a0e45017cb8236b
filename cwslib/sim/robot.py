"""A robot (or a free box) in a :class:`~cwslib.sim.client.PybulletSession`, addressed with
pinocchio's configuration ``q``: URDF loading, base-frame conversions, stiff joint servos,
kinematics."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike, NDArray

from cwslib.sim.client import (
    GRAVITY_ACCELERATION,
    PybulletSession,
    native_output,
    set_surface,
)
from cwslib.sim.rotations import quaternion_conjugate, quaternion_multiply, rotation_matrix

__all__ = ["SimRobot", "add_free_box", "package_search_path"]

_PACKAGE_RE = re.compile(r"package://([^/\"']+)/")


def package_search_path(urdf: Path) -> Path | None:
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


def _pinocchio_model(path: Path, floating_base: bool) -> object | None:
    """pinocchio model of the URDF (free-flyer root if ``floating_base``), ``None`` without
    pinocchio."""
    try:
        import pinocchio as pin
    except ImportError:  # pragma: no cover
        return None
    if floating_base:
        return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    return pin.buildModelFromUrdf(str(path))


def _joint_layout(model: object, floating_base: bool) -> tuple[list[str], list[int]]:
    """Names and ``nq`` (1, or 2 for continuous joints) of the model's joints in ``q`` order,
    the root joint (free flyer or universe) left out."""
    names: list[str] = []
    nqs: list[int] = []
    first = 2 if floating_base else 1
    for i in range(first, model.njoints):  # type: ignore[attr-defined]
        nq = int(model.joints[i].nq)  # type: ignore[attr-defined]
        if nq == 0:
            continue
        if nq not in (1, 2):
            raise ValueError(f"unsupported joint {model.names[i]} with nq={nq}")  # type: ignore[attr-defined]
        names.append(str(model.names[i]))  # type: ignore[attr-defined]
        nqs.append(nq)
    return names, nqs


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
        #: pybullet indices of the links after the root (``0 .. n - 1``).
        self.link_indices: list[int] = list(range(n))
        masses = [pb.getDynamicsInfo(self.body_id, j, physicsClientId=c)[0] for j in range(-1, n)]
        #: Mass (kg) of the root link then of every link of :attr:`link_indices`.
        self.link_masses = np.asarray(masses, dtype=float)
        #: Total mass (kg) of all links, base included.
        self.mass = float(self.link_masses.sum())
        dyn = pb.getDynamicsInfo(self.body_id, -1, physicsClientId=c)
        self._base_inertial_pos = np.asarray(dyn[3], dtype=float)
        self._base_inertial_quat = np.asarray(dyn[4], dtype=float)
        if link_friction is not None:
            for j in range(-1, n):
                set_surface(sim, self.body_id, j, link_friction)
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
        search = package_search_path(path)
        if search is not None:
            pb.setAdditionalSearchPath(str(search), physicsClientId=sim.client)
        flags = pb.URDF_USE_INERTIA_FROM_FILE
        with native_output(f"loading {path.name}"):
            body = pb.loadURDF(str(path), useFixedBase=not floating_base, flags=flags,
                               physicsClientId=sim.client)
        if body < 0:  # pragma: no cover - loadURDF raises on failure
            raise RuntimeError(f"pybullet could not load {path}")
        if model is None:
            model = _pinocchio_model(path, floating_base)
        names, nqs = _joint_layout(model, floating_base) if model is not None else (None, None)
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
        ipos = pos + rotation_matrix(quat) @ self._base_inertial_pos
        iquat = quaternion_multiply(quat, self._base_inertial_quat)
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
        quat = quaternion_multiply(iquat, quaternion_conjugate(self._base_inertial_quat))
        pos = np.asarray(ipos) - rotation_matrix(quat) @ self._base_inertial_pos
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
        if not self.link_indices:
            return np.asarray([base], dtype=float)
        states = pb.getLinkStates(
            self.body_id, self.link_indices, computeForwardKinematics=1, physicsClientId=c
        )
        return np.asarray([base] + [s[0] for s in states], dtype=float)

    def com(self) -> NDArray[np.float64]:
        """Whole-body centre of mass in the world frame (mass-weighted link CoMs)."""
        return self.link_masses @ self.link_com_positions() / self.mass

    def link_frame(self, link: str | int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World pose ``(position, rotation matrix)`` of a link's URDF frame."""
        idx = self.resolve_link(link)
        c = self.sim.client
        if idx < 0:
            pos, quat = self.base_pose()
            return pos, rotation_matrix(quat)
        s = pb.getLinkState(self.body_id, idx, computeForwardKinematics=1, physicsClientId=c)
        return np.asarray(s[4]), rotation_matrix(s[5])

    def inertial_frames(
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
            out.append((np.asarray(pos, dtype=float), rotation_matrix(quat)))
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
            for j in self.link_indices:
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
