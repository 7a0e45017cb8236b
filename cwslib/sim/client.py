"""The pybullet connection: :class:`PybulletSession` and the surface model of every body.

Friction model used by pybullet 3.2.x (checked empirically, see ``tests/test_push.py``):

* the friction coefficient of a contact is the **product** of the two bodies' ``lateralFriction``
  (``btManifoldResult::calculateCombinedFriction``, clamped to 10). :class:`SimRobot` sets every
  robot link's ``lateralFriction`` to 1, so the terrain body's friction *is* the effective
  ``mu``; beware that pybullet's default is 0.5 for links whose URDF has no ``<contact>`` block;
* by default each contact point has a true (circular) Coulomb **cone**
  (``enableConeFriction=1``). With ``enableConeFriction=0`` the two friction directions are
  bounded independently, which is a square **pyramid** aligned with the world x/y axes on a
  horizontal plane: a box then slips at ``mu m g`` when pushed along x but at
  ``sqrt(2) mu m g`` along the diagonal. :class:`PybulletSession` keeps the cone by default.
  The linearized cones of the CWS (inscribed pyramids) are therefore conservative with respect
  to the simulated contacts.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import sys
import tempfile
from collections.abc import Iterator
from types import TracebackType

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike

__all__ = ["GRAVITY_ACCELERATION", "PybulletSession", "native_output", "set_surface"]

log = logging.getLogger(__name__)

GRAVITY_ACCELERATION = 9.81
"""Magnitude of gravity (m/s^2), as in :data:`cwslib.GRAVITY`."""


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


def set_surface(
    sim: PybulletSession,
    body: int,
    link: int,
    friction: float,
    contact_stiffness: float | None = None,
    contact_damping: float | None = None,
) -> None:
    """Coulomb friction only: no rolling/spinning friction, no restitution.

    Parameters
    ----------
    sim
        The session.
    body, link
        pybullet body id and link index (``-1`` for the base).
    friction
        ``lateralFriction``.
    contact_stiffness, contact_damping
        Optional compliant contact (N/m, N s/m; damping defaults to ``2 sqrt(stiffness)``).
    """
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


@contextlib.contextmanager
def native_output(what: str) -> Iterator[None]:
    """Capture what C code (pybullet's URDF parser) prints to stdout while ``what`` runs and
    log it once as a summary (e.g. 24 "Bad inertia" warnings of a hand URDF), instead of
    flooding the terminal. Python-level output is not affected."""
    sys.stdout.flush()
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # no real stdout (pytest capture, notebook)
        yield
        return
    saved = os.dup(fd)
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), fd)
        try:
            yield
        finally:
            os.dup2(saved, fd)
            os.close(saved)
            sink.seek(0)
            lines = [ln.strip() for ln in sink.read().decode(errors="replace").splitlines()]
    # a warning is a "b3Warning[file,line]:" header followed by its message line
    messages = [lines[i + 1] for i, ln in enumerate(lines[:-1]) if ln.startswith("b3Warning")]
    if messages:
        kinds = sorted({m.split(":", 1)[0].strip() for m in messages})
        log.info("pybullet: %d warnings while %s: %s", len(messages), what, "; ".join(kinds))
