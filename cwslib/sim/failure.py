"""Failure of a contact while it is held or pushed: slip, lift, loss of load, fall.

The contact points pybullet reports after settling are fixed to their link (an
:class:`Anchor`); :class:`FailureDetector` follows them and reports a contact that *slips*
(a point moved more than a threshold tangentially to the settled contact normal), *lifts*
(moved along it: a flat foot tipping over an edge), lost its load, or a base that moved while
the contacts did not (a *fall* about a line of contacts). :func:`run_stage` steps the
simulation under a force profile until the detector fires.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from cwslib.sim.client import PybulletSession
from cwslib.sim.collisions import contact_points
from cwslib.sim.robot import SimRobot
from cwslib.sim.rotations import rotation_matrices

__all__ = ["Anchor", "FailureDetector", "FailureMode", "SimContact", "make_anchors", "run_stage"]

FailureMode = Literal["slip", "lift", "loss", "fall", "none", "no_contact"]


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

    def terrain_bodies(self, sim: PybulletSession) -> list[int]:
        """Terrain body ids this contact may touch."""
        return [self.terrain] if self.terrain is not None else list(sim.terrain_ids)


@dataclass
class Anchor:
    """Settled contact points of one contact, fixed in the link's inertial frame."""

    contact: SimContact
    link: int
    bodies: list[int]
    local_points: NDArray[np.float64]  # (k, 3)
    world_points: NDArray[np.float64]  # (k, 3) settled positions
    normal: NDArray[np.float64]  # terrain -> robot
    normal_force: float


def make_anchors(robot: SimRobot, contacts: Sequence[SimContact]) -> tuple[list[Anchor], list[str]]:
    """Anchor the current contact points (distance <= 0.1 mm) of every contact.

    Returns
    -------
    anchors : list of Anchor
        One per touching contact, in order.
    missing : list of str
        Names of the contacts without a contact point.
    """
    anchors: list[Anchor] = []
    missing: list[str] = []
    frames = robot.inertial_frames([robot.resolve_link(ct.link) for ct in contacts])
    for ct, (pos, rot) in zip(contacts, frames, strict=True):
        link = robot.resolve_link(ct.link)
        bodies = ct.terrain_bodies(robot.sim)
        pts = contact_points(robot, link, bodies)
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
        anchors.append(Anchor(ct, link, bodies, local, world, n, fn))
    return anchors, missing


class FailureDetector:
    """Tracks the settled contact points of every anchor (vectorized); reports slip or lift.

    Parameters
    ----------
    robot
        The robot, at the state the anchors were taken in (the base position is recorded).
    anchors
        The contacts' settled points (:func:`make_anchors`).
    slip_threshold, lift_threshold
        Tangential / normal displacement (m) of a point that fails its contact.
    onset_speed, onset_window
        Speed (m/s) marking the onset of motion, measured over a sliding window (s).
    loss_steps
        Consecutive steps with zero normal force that fail a contact (``None``: never).
    fall_threshold
        Displacement (m) of the base that fails the robot although no contact did.
    """

    def __init__(
        self,
        robot: SimRobot,
        anchors: Sequence[Anchor],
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
        rot = rotation_matrices(quat)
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
                fn = sum(p[9] for p in contact_points(self.robot, a.link, a.bodies))
                self.zero_force[i] = self.zero_force[i] + 1 if fn <= 1e-9 else 0
                if self.zero_force[i] >= self.loss_steps:
                    return i, "loss", step - self.loss_steps + 1
        base = pb.getBasePositionAndOrientation(
            self.robot.body_id, physicsClientId=self.robot.sim.client
        )[0]
        if np.linalg.norm(np.asarray(base) - self._base0) > self.fall_threshold:
            return -1, "fall", step
        return None


def run_stage(
    robot: SimRobot,
    detector: FailureDetector,
    forces: NDArray[np.float64],
    direction: NDArray[np.float64],
    application: str,
    hold: Any = None,
) -> tuple[int, int, str, int] | None:
    """Apply ``forces[k] * direction`` at the CoM during step ``k``.

    ``hold``: an object whose ``apply(robot)`` sets the joint torques before every step
    (:class:`cwslib.sim.TorqueHold`), or ``None`` (the joints' motors as they are).

    Returns ``(failure step, anchor index, mode, onset step)`` or ``None``.
    """
    c = robot.sim.client
    body = robot.body_id
    masses = robot.link_masses
    frac = masses / robot.mass
    links = [-1] + robot.link_indices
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
        if hold is not None:
            hold.apply(robot)
        pb.stepSimulation(physicsClientId=c)
        hit = detector.check(k)
        if hit is not None:
            return k, hit[0], hit[1], hit[2]
    return None
