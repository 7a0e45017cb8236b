"""Nonlinear IK by IPOPT (casadi), the cross-check of the BMI outcomes of Sec. 5.3.5.

Two small NLPs in the chain's joint angles, built once per chain on the casadi forward
kinematics of :class:`cwslib.robots.CasadiKinematics`, each solved from several starts:

* :meth:`ReachNLP.distance`: ``min |FK(theta) - target|`` within the joint limits. A target
  IPOPT reaches (distance below a tolerance) is reachable, whatever the BMI said; a target
  certified unreachable by the relaxation must never be reached;
* :meth:`ReachNLP.ray_reach`: ``max t`` such that ``FK(theta) = centre + t u`` (a local
  maximum per start); :meth:`ReachNLP.boundary_radius` brackets the outer reach boundary along
  the ray from ``centre`` in direction ``u`` by bisection on ``t`` with the reach check, each
  reached point pushed outwards by :meth:`ReachNLP.ray_reach`, so the signed distance of a
  target to the boundary is ``|target - centre| - t_max`` (positive outside).

Multi-start local optimization only estimates the global optimum: ``distance`` may miss a
reachable target and ``ray_reach`` may underestimate the boundary.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.ik.chain import KinematicChain
from cwslib.robots import CasadiKinematics

__all__ = ["NLPOutcome", "ReachNLP"]

_IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
          "ipopt.max_iter": 300, "ipopt.tol": 1e-10}


@dataclass(frozen=True)
class NLPOutcome:
    """Best of a multi-start: objective value, angles, starts tried."""

    value: float
    angles: NDArray[np.float64]
    starts: int


class ReachNLP:
    """IPOPT IK of a chain's end-effector point (built once, re-solved per target).

    Parameters
    ----------
    chain : KinematicChain
    ipopt_options : dict, optional
        casadi ``nlpsol`` options overriding the quiet defaults.
    """

    def __init__(self, chain: KinematicChain, ipopt_options: dict | None = None) -> None:
        self.chain = chain
        kin = CasadiKinematics(chain.model)
        theta = ca.SX.sym("theta", chain.dof)
        q = ca.SX(np.asarray(kin.neutral()).reshape(-1, 1))
        for k, j in enumerate(chain.joints):
            if j.unbounded:
                q[j.idx_q] = ca.cos(theta[k])
                q[j.idx_q + 1] = ca.sin(theta[k])
            else:
                q[j.idx_q] = theta[k]
        R, p = kin.frame_placement(chain.frame)(q)
        ee = R @ ca.DM(chain.point.reshape(3, 1)) + p
        opts = {**_IPOPT, **(ipopt_options or {})}
        target = ca.SX.sym("target", 3)
        self._dist = ca.nlpsol("ik_distance", "ipopt",
                               {"x": theta, "p": target, "f": ca.sumsqr(ee - target)}, opts)
        t = ca.SX.sym("t")
        ray = ca.SX.sym("ray", 6)  # centre, direction
        self._ray = ca.nlpsol("ik_ray", "ipopt",
                              {"x": ca.vertcat(theta, t), "p": ray, "f": -t,
                               "g": ee - ray[:3] - t * ray[3:]}, opts)
        self._fk = ca.Function("ee", [theta], [ee])
        lo = np.where(np.isfinite(chain.lower), chain.lower, -np.inf)
        hi = np.where(np.isfinite(chain.upper), chain.upper, np.inf)
        self._lo, self._hi = lo, hi

    def position(self, angles: ArrayLike) -> NDArray[np.float64]:
        """End-effector position by the casadi forward kinematics."""
        return np.asarray(self._fk(np.asarray(angles, dtype=float))).ravel()

    def distance(self, target: ArrayLike, starts: Sequence[ArrayLike], stop_below: float = 0.0
                 ) -> NLPOutcome:
        """Smallest distance from ``target`` to the end-effector point over the starts.

        Parameters
        ----------
        target : array_like
        starts : sequence of array_like
            Initial joint angles, tried in order.
        stop_below : float
            Stop at the first start whose distance is below this (e.g. the reach tolerance).
        """
        best = NLPOutcome(np.inf, np.zeros(self.chain.dof), 0)
        for k, th0 in enumerate(starts):
            sol = self._dist(x0=np.asarray(th0, dtype=float), p=np.asarray(target, dtype=float),
                             lbx=self._lo, ubx=self._hi)
            th = np.asarray(sol["x"]).ravel()
            d = float(np.linalg.norm(self.position(th) - np.asarray(target)))
            if d < best.value:
                best = NLPOutcome(d, th, k + 1)
            if d < stop_below:
                return NLPOutcome(d, th, k + 1)
        return NLPOutcome(best.value, best.angles, len(starts))

    def ray_reach(self, centre: ArrayLike, direction: ArrayLike, starts: Sequence[ArrayLike],
                  max_t: float) -> NLPOutcome:
        """Largest local maximum of ``t`` with ``FK(theta) = centre + t u`` over the starts
        (``nan`` if none is feasible); IPOPT finds many local maxima, see
        :meth:`boundary_radius`."""
        c = np.asarray(centre, dtype=float)
        u = np.asarray(direction, dtype=float)
        u = u / np.linalg.norm(u)
        best = NLPOutcome(np.nan, np.zeros(self.chain.dof), 0)
        for th0 in starts:
            th0 = np.asarray(th0, dtype=float)
            t0 = float(np.clip((self.position(th0) - c) @ u, 0.0, max_t))
            sol = self._ray(x0=np.append(th0, t0), p=np.concatenate([c, u]),
                            lbx=np.append(self._lo, 0.0), ubx=np.append(self._hi, max_t),
                            lbg=np.zeros(3), ubg=np.zeros(3))
            x = np.asarray(sol["x"]).ravel()
            err = float(np.linalg.norm(self.position(x[:-1]) - c - x[-1] * u))
            if err < 1e-6 and not (x[-1] <= best.value):
                best = NLPOutcome(float(x[-1]), x[:-1], 0)
        return NLPOutcome(best.value, best.angles, len(starts))

    def boundary_radius(self, centre: ArrayLike, direction: ArrayLike,
                        starts: Sequence[ArrayLike], max_t: float, rng: np.random.Generator,
                        reach_tol: float = 1e-5, t_tol: float = 1e-5) -> NLPOutcome:
        """The outer reach boundary along a ray: the largest ``t`` (to ``t_tol``) whose point
        ``centre + t u`` the reach check (:meth:`distance`, the given starts plus as many random
        ones) reaches, by bisection on ``[ray_reach, max_t]``; every reached point is pushed
        outwards by :meth:`ray_reach`. ``nan`` if no point of the ray is reached."""
        c = np.asarray(centre, dtype=float)
        u = np.asarray(direction, dtype=float)
        u = u / np.linalg.norm(u)
        best = self.ray_reach(c, u, starts, max_t)
        lo = best.value if np.isfinite(best.value) else 0.0
        th_lo = best.angles
        hi = max_t
        tries = len(starts)
        while hi - lo > t_tol:
            mid = 0.5 * (lo + hi)
            st = [th_lo, *[self.chain.random_angles(rng) for _ in range(max(tries, 1))]]
            hit = self.distance(c + mid * u, st, stop_below=reach_tol)
            if hit.value > reach_tol:
                hi = mid
                continue
            push = self.ray_reach(c, u, [hit.angles], max_t)
            lo, th_lo = (push.value, push.angles) if push.value >= mid else (mid, hit.angles)
            if lo > hi:  # the push went past a failed bisection point
                hi = min(max_t, lo + t_tol)
        ok = np.isfinite(best.value) or lo > 0.0
        return NLPOutcome(lo if ok else float("nan"), th_lo, tries)
