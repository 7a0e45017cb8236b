"""An independent pybullet model of the pusher-block system: three bodies, each a prismatic
joint along x on a fixed base (block, pusher 1, pusher 2), rigid-body contact between the
pushers and the block computed by pybullet, the table's Coulomb friction as the joint's
velocity motor with maximal force ``mu m g`` (it sticks below and slips at that force), the
pushers torque-controlled by ``u = K y + b`` with ``zeta`` the contact normal force read from
pybullet and filtered by the sensor model ``zeta' = k (lambda - zeta)`` (implicit Euler)."""

from __future__ import annotations

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike

from cwslib.lyapunov.model import Controller, PusherBlock
from cwslib.lyapunov.simulate import Trajectory
from cwslib.sim.client import PybulletSession

__all__ = ["simulate_pybullet"]

PUSHER_HALF = 0.005


def _slider(client: int, mass: float, half_x: float) -> int:
    """A fixed base with one prismatic link along x carrying a box of half-length ``half_x``."""
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[half_x, 0.05, 0.05],
                                  physicsClientId=client)
    return _link_body(client, mass, col)


def _link_body(client: int, mass: float, col: int) -> int:
    return pb.createMultiBody(
        baseMass=0.0, basePosition=[0, 0, 0], linkMasses=[mass],
        linkCollisionShapeIndices=[col], linkVisualShapeIndices=[-1],
        linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
        linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
        linkParentIndices=[0], linkJointTypes=[pb.JOINT_PRISMATIC], linkJointAxis=[[1, 0, 0]],
        physicsClientId=client)


def simulate_pybullet(x0: ArrayLike, ctrl: Controller, params: PusherBlock, t_end: float,
                      dt: float = 1e-3) -> Trajectory:
    """Simulate from ``x0`` (the sensors start at ``x0``'s ``zeta``); states every step."""
    x0 = np.asarray(x0, dtype=float)
    with PybulletSession(time_step=dt, gravity=(0.0, 0.0, 0.0)) as sim:
        cid = sim.client
        block = _slider(cid, params.m, params.l)
        # the pushers' contact faces sit at p1 (right face of pusher 1), p2 (left face of 2)
        p1 = _pusher(cid, params.m1, -PUSHER_HALF)
        p2 = _pusher(cid, params.m2, PUSHER_HALF)
        bodies = (block, p1, p2)
        for body in bodies:
            pb.changeDynamics(body, 0, lateralFriction=0.0, restitution=0.0,
                              linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                              physicsClientId=cid)
        for body, q, v in zip(bodies, x0[:3], x0[5:], strict=True):
            pb.resetJointState(body, 0, targetValue=q, targetVelocity=v, physicsClientId=cid)
        pb.setJointMotorControl2(block, 0, pb.VELOCITY_CONTROL, targetVelocity=0.0,
                                 force=params.mu * params.m * params.g, physicsClientId=cid)
        for body in (p1, p2):
            pb.setJointMotorControl2(body, 0, pb.VELOCITY_CONTROL, force=0.0,
                                     physicsClientId=cid)
        zeta = x0[3:5].copy()
        n = int(round(t_end / dt))
        ts, xs = np.zeros(n + 1), np.zeros((n + 1, 8))
        for s in range(n + 1):
            st = [pb.getJointState(b, 0, physicsClientId=cid)[:2] for b in bodies]
            x = np.array([st[0][0], st[1][0], st[2][0], zeta[0], zeta[1],
                          st[0][1], st[1][1], st[2][1]])
            ts[s], xs[s] = s * dt, x
            if s == n:
                break
            u = ctrl(x)
            for body, ui in zip((p1, p2), u, strict=True):
                pb.setJointMotorControl2(body, 0, pb.TORQUE_CONTROL, force=float(ui),
                                         physicsClientId=cid)
            pb.stepSimulation(physicsClientId=cid)
            lam = [sum(c[9] for c in pb.getContactPoints(b, block, physicsClientId=cid))
                   for b in (p1, p2)]
            zeta = (zeta + dt * params.k * np.array(lam)) / (1.0 + dt * params.k)
    return Trajectory(ts, xs, ["pybullet"] * len(ts), 0)


def _pusher(client: int, mass: float, offset: float) -> int:
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[PUSHER_HALF, 0.05, 0.05],
                                  collisionFramePosition=[offset, 0, 0],
                                  physicsClientId=client)
    return _link_body(client, mass, col)
