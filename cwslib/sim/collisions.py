"""Collisions of a :class:`~cwslib.sim.robot.SimRobot` with the terrain: contact points of a
rigid group, collision filters for supports only some links may touch, penetration report."""

from __future__ import annotations

from collections.abc import Sequence

import pybullet as pb

from cwslib.sim.robot import SimRobot

__all__ = ["contact_points", "penetrations", "restrict_collisions"]


def contact_points(robot: SimRobot, link: int, bodies: Sequence[int]) -> list[tuple]:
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
                p for p in pb.getContactPoints(robot.body_id, b, physicsClientId=c) if p[3] in group
            ]
    return pts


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
    for li in [-1, *robot.link_indices]:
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
