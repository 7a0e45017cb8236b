"""The outer reach boundary over a box of targets, estimated by multi-start IPOPT (Sec. 5.3.5).

Seen from a centre ``c`` (e.g. the first joint's origin) the boundary is ``c + R(u) u`` with
``R(u)`` the largest ``t`` such that the end-effector point reaches ``c + t u``
(:meth:`cwslib.ik.nlp.ReachNLP.ray_reach`). :func:`reach_boundary` samples ``R`` on a grid of
directions (azimuth about the vertical measured from the targets' mean direction, elevation)
spanning the targets; :func:`boundary_distance` interpolates it, giving each target its signed
distance ``|x - c| - R(u)`` along its ray (positive outside the workspace).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import RegularGridInterpolator

from cwslib.ik.nlp import ReachNLP

__all__ = ["ReachBoundary", "boundary_distance", "direction_angles", "reach_boundary"]


@dataclass(frozen=True)
class ReachBoundary:
    """``R`` on an (azimuth, elevation) grid seen from ``centre``.

    Attributes
    ----------
    centre : ndarray
    azimuth0 : float
        Reference azimuth (rad); grid azimuths are relative to it.
    azimuths, elevations : ndarray
        Grid axes (rad).
    radius : ndarray
        ``R`` at each grid direction, shape ``(len(azimuths), len(elevations))``; ``nan`` where
        no start reached the ray.
    """

    centre: NDArray[np.float64]
    azimuth0: float
    azimuths: NDArray[np.float64]
    elevations: NDArray[np.float64]
    radius: NDArray[np.float64]

    def points(self) -> NDArray[np.float64]:
        """World points ``c + R(u) u`` of the grid, shape ``(na * ne, 3)`` (azimuth major)."""
        A, E = np.meshgrid(self.azimuths, self.elevations, indexing="ij")
        u = _unit(A.ravel() + self.azimuth0, E.ravel())
        return self.centre + self.radius.reshape(-1, 1) * u


def _unit(az: NDArray, el: NDArray) -> NDArray[np.float64]:
    return np.column_stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])


def direction_angles(points: ArrayLike, centre: ArrayLike, azimuth0: float
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Azimuth (relative to ``azimuth0``, wrapped to ``(-pi, pi]``), elevation and distance of
    ``points`` seen from ``centre``."""
    d = np.atleast_2d(np.asarray(points, dtype=float)) - np.asarray(centre, dtype=float)
    r = np.linalg.norm(d, axis=1)
    az = np.arctan2(d[:, 1], d[:, 0]) - azimuth0
    az = np.arctan2(np.sin(az), np.cos(az))
    el = np.arcsin(np.clip(d[:, 2] / np.maximum(r, 1e-300), -1.0, 1.0))
    return az, el, r


def reach_boundary(nlp: ReachNLP, centre: ArrayLike, points: ArrayLike, grid: int, starts: int,
                   seed: int = 0, reach_tol: float = 1e-5) -> ReachBoundary:
    """Sample ``R(u)`` on a ``grid x grid`` direction grid spanning ``points``.

    Each direction is bracketed by :meth:`ReachNLP.boundary_radius` from the solutions of up to
    two solved neighbours and ``starts`` random joint angles; a second pass
    retries every direction whose ``R`` is below a neighbour's from the neighbours' solutions
    (the best is kept: ``R`` can only grow). ``reach_tol`` is the reach check's tolerance
    (m), so ``R`` may exceed the boundary by about that much.
    """
    c = np.asarray(centre, dtype=float)
    d = np.atleast_2d(np.asarray(points, dtype=float)) - c
    mean = d.mean(axis=0)
    az0 = float(np.arctan2(mean[1], mean[0]))
    az, el, _ = direction_angles(points, c, az0)
    pad_a, pad_e = 0.02 * (np.ptp(az) + 1e-3), 0.02 * (np.ptp(el) + 1e-3)
    azs = np.linspace(az.min() - pad_a, az.max() + pad_a, grid)
    els = np.linspace(max(el.min() - pad_e, -np.pi / 2), min(el.max() + pad_e, np.pi / 2), grid)
    rng = np.random.default_rng(seed)
    max_t = 1.5 * nlp.chain.max_reach() + float(np.linalg.norm(c - nlp.chain.base_position()))
    R = np.full((grid, grid), np.nan)
    sols: dict[tuple[int, int], NDArray[np.float64]] = {}

    def solve(i: int, j: int, extra: list[NDArray[np.float64]]) -> None:
        u = _unit(np.array([azs[i] + az0]), np.array([els[j]]))[0]
        st = extra + [nlp.chain.random_angles(rng) for _ in range(starts)]
        out = nlp.boundary_radius(c, u, st, max_t, rng, reach_tol=reach_tol)
        if np.isfinite(out.value) and not out.value <= R[i, j]:
            R[i, j], sols[(i, j)] = out.value, out.angles

    for i in range(grid):
        for j in range(grid):
            solve(i, j, [sols[n] for n in _neighbours(i, j, grid) if n in sols][:2])
    for i in range(grid):  # second pass: retry a direction below its neighbours from theirs
        for j in range(grid):
            near = [n for n in _neighbours(i, j, grid) if n in sols]
            if near and not R[i, j] >= max(R[n] for n in near) - 1e-3:
                solve(i, j, [sols[n] for n in near])
    return ReachBoundary(c, az0, azs, els, R)


def _neighbours(i: int, j: int, n: int) -> list[tuple[int, int]]:
    return [(a, b) for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
            if 0 <= a < n and 0 <= b < n]


def boundary_distance(boundary: ReachBoundary, points: ArrayLike) -> NDArray[np.float64]:
    """Signed distance ``|x - c| - R(u)`` of each point along its ray (positive outside),
    ``R`` interpolated linearly on the grid (``nan`` outside the grid or next to a ``nan``)."""
    az, el, r = direction_angles(points, boundary.centre, boundary.azimuth0)
    interp = RegularGridInterpolator((boundary.azimuths, boundary.elevations), boundary.radius,
                                     bounds_error=False, fill_value=np.nan)
    return r - interp(np.column_stack([az, el]))
