"""Direct transcription of the walls trajectory (Sec. 5.5.1), shared by both NLP phases.

Decision variables per knot ``i``: configuration ``q[i]``, velocity ``v[i]``, CoM ``r[i]``,
the contact wrench about the world origin ``w[i] = hdot[i] - w_g(r[i])`` (stored divided by
``m g``) and, for ``i >= 1``, the step ``dt[i]``; lifted: the centroidal momentum ``h[i]``,
the placements of the frames the constraints use and ``dv[i] = v[i] dt[i]``. The lifted
values are tied to ``q, v`` by one shared Function (``knot_kinematics``) called at every
knot, so that every other constraint is a low-degree polynomial of the variables (see
:mod:`cwslib.walls.nlp` for why). Constraints:

* backward Euler, Eq. (5.51)-(5.52): ``q[i] = q[i-1] (+) v[i] dt[i]``, ``r[i] = r[i-1] +
  rdot[i] dt[i]``, ``h_O[i] = h_O[i-1] + hdot_O[i] dt[i]`` with ``h_O = [m rdot; k_G + r x m
  rdot]`` (Eq. 5.55);
* ``r = com(q)`` (Eq. 5.53), ``[m rdot; k_G] = A(q) v`` (Eq. 5.54);
* quasi-static first and last knots (``v = 0``; the first knot in static equilibrium);
* contacts (Eq. 5.56): points on their surface and inside its region at the first knot of a
  stance, fixed during the stance, soles flat, hands pointing into the wall; swing feet above
  the ground, frames clear of the walls, feet apart, trunk upright;
* joint limits, knee lower bounds, velocity bounds, ``dt`` and total-time bounds;
* optionally (:meth:`Transcription.add_collisions`, beyond the thesis) every link's spheres
  off the walls and the floor at the knots and between them (:mod:`cwslib.walls.collision`).

The phases add the wrench condition: contact forces in the friction cones (phase 1, margin
>= 0) or the SOS certificate of Eq. (5.19) (phase 3).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from cwslib.geometry import GRAVITY
from cwslib.settings import at_least, nonnegative, positive, require
from cwslib.walls.collision import SceneCollisions
from cwslib.walls.nlp import BlockNLP, NLPSolution
from cwslib.walls.robot import WallsRobot, WholeBody
from cwslib.walls.scene import ContactSpec, WallsScene

__all__ = ["SolverOptions", "Weights", "Transcription"]

_G = float(-GRAVITY[2])


@dataclass(frozen=True, kw_only=True)
class SolverOptions:
    """The NLP's settings (config ``nlp``): time grid and velocity bounds, certificate and
    IPOPT (casadi ``nlpsol``) settings (thesis code: dt in [0.2, 0.3] s, T in [2.5, 4] s, SOS
    multipliers backed off to 0.9).

    Attributes
    ----------
    dt, duration : (float, float)
        Bounds of each step and of the total time (s).
    joint_velocity, base_velocity : float
        Bounds on ``|v|`` of the joints (rad/s) and of the base twist entries.
    swing_clearance : float
        Height of swing points above their surface (m), unless the contact gives its own
        (:attr:`cwslib.walls.scene.WallsContact.swing_clearance`).
    fixed_multipliers : bool
        Phase 3 keeps ``l2, l3, l4`` at their phase-2 values (only ``eps``, ``l1`` and the
        main Gram factor are decisions).
    backoff : float
        Fraction of the best SDP ``eps`` kept by the phase-2 certificates.
    min_eps : float
        Lower bound of the certified margin at every knot in phase 3, over ``m g``.
    keep_phase2_eps : bool
        Also keep every knot's certified margin at least its phase-2 (backed-off) value.
    min_diag : float
        Lower bound on the diagonal of the main Gram factor (normalized units): a singular
        factor makes the Jacobian of ``N N^T`` lose rank and IPOPT stall.
    max_iter, tol, max_cpu_time, acceptable_tol : IPOPT limits.
    linear_solver : str
        IPOPT's sparse linear solver (``mumps``; HSL solvers are not installed).
    print_level : int
    z_bound : float
        Box on the certificate's entries.
    length : float
        Length unit of the certificate's normalized frame (m).
    torque_limit : float
        Beyond the thesis: when positive, phase 3 carries contact forces in the friction cones
        that produce each knot's wrench and keeps the quasi-static joint torques
        ``g(q) - sum_k J_k(q)^T f_k`` within this fraction of the URDF effort limits
        (:meth:`Transcription.add_torque_limits`); 0: off.
    """

    dt: tuple[float, float] = (0.2, 0.3)
    duration: tuple[float, float] = (2.5, 4.0)
    joint_velocity: float = 5.0
    base_velocity: float = 2.0
    swing_clearance: float = 0.02
    fixed_multipliers: bool = False
    backoff: float = 0.9
    min_eps: float = 0.0
    keep_phase2_eps: bool = True
    min_diag: float = 1e-3
    max_iter: int = 500
    tol: float = 1e-6
    max_cpu_time: float = 600.0
    linear_solver: str = "mumps"
    print_level: int = 0
    acceptable_tol: float = 1e-4
    z_bound: float = 50.0
    length: float = 1.0
    torque_limit: float = 0.0

    def __post_init__(self) -> None:
        dt, T = self.dt, self.duration
        require(
            [("dt", lambda: len(dt) == 2 and 0 < dt[0] <= dt[1],
              f"[min, max] with 0 < min <= max (s), got {list(dt)}"),
             ("duration", lambda: len(T) == 2 and 0 < T[0] <= T[1],
              f"[min, max] with 0 < min <= max (s), got {list(T)}"),
             ("backoff", 0 < self.backoff <= 1, f"must be in (0, 1], got {self.backoff}")],
            positive(self, "joint_velocity", "base_velocity", "tol", "acceptable_tol",
                     "max_cpu_time", "z_bound", "length"),
            nonnegative(self, "swing_clearance", "min_diag", "torque_limit"),
            at_least(self, 1, "max_iter"),
        )

    def ipopt(self) -> dict[str, Any]:
        """The ``ipopt`` options dict."""
        return {
            "max_iter": self.max_iter,
            "tol": self.tol,
            "acceptable_tol": self.acceptable_tol,
            "acceptable_iter": 10,
            "acceptable_constr_viol_tol": 1e-7,  # stop early only at a feasible point
            "max_cpu_time": self.max_cpu_time,
            "linear_solver": self.linear_solver,
            "print_level": self.print_level,
            "sb": "yes",
        }


@dataclass(frozen=True, kw_only=True)
class Weights:
    """Cost weights of Eq. (5.57), each a sum over the knots.

    ``com_acc`` per (m/s^2)^2, ``joint_velocity`` per (rad/s)^2, ``posture`` per rad^2 of
    joint deviation from the nominal posture, ``cam`` per (kg m^2/s)^2 of centroidal angular
    momentum, ``margin`` (``c_eps``) per unit of margin over ``m g``, ``forces`` per
    (force / m g)^2 (phase 1 regularization).
    """

    com_acc: float = 1e-2
    joint_velocity: float = 1e-3
    posture: float = 1e-2
    cam: float = 1e-3
    margin: float = 1.0
    forces: float = 1e-4

    def __post_init__(self) -> None:
        require(nonnegative(self, *(f.name for f in fields(self))))


class Transcription:
    """Variables, bounds, robot constraints and costs of the walls NLP (a :class:`BlockNLP`).

    Parameters
    ----------
    robot : WholeBody
    scene : WallsScene
    body : WallsRobot
        The robot's own bounds (knees, wall clearances, feet apart, upright frames).
    opts : SolverOptions
        The time grid, velocity bounds and swing clearance.
    weights : Weights
    elastic : bool
        Relax "on its surface" of every stance to ``|n . (p - x0)| <= s`` with a slack
        ``s >= 0`` per contact and stance (:attr:`slacks`), for diagnostics: the slacks a
        solve minimizes say which contact cannot reach its surface.
    """

    def __init__(
        self,
        robot: WholeBody,
        scene: WallsScene,
        body: WallsRobot,
        opts: SolverOptions,
        weights: Weights,
        elastic: bool = False,
    ) -> None:
        self.robot, self.scene, self.weights = robot, scene, weights
        self.body, self.opts = body, opts
        self.elastic = elastic
        #: (contact, knot, slack variable) of the elastic "on" constraints
        self.slacks: list[tuple[str, int, ca.SX]] = []
        self.N = N = scene.num_knots
        self.mass = robot.mass
        self.mg = self.mass * _G
        self.nlp = BlockNLP()
        nq, nv = robot.nq, robot.nv
        lo, hi = robot.position_bounds()
        locked = robot.locked_v_mask()
        F = len(robot.frames)
        self._frame_index = {f: k for k, f in enumerate(robot.frames)}
        q0 = robot.q_nominal
        r0 = robot.com(q0)
        pl0 = robot.placements(q0)
        R0 = np.concatenate([np.asarray(pl0[f].rotation).reshape(-1, order="F")
                             for f in robot.frames])
        p0 = np.concatenate([np.asarray(pl0[f].translation) for f in robot.frames])
        self.q, self.v, self.r, self.w, self.h, self.R, self.p = [], [], [], [], [], [], []
        self.dt: list = [None]
        self.dv: list = [None]
        for i in range(N):
            qlo, qhi = lo.copy(), hi.copy()
            if body.knees is not None:
                kmin = body.knee_min_first if i == 0 else body.knee_min
                for k in robot.joint_q_index(body.knees):
                    qlo[k] = max(qlo[k], kmin)
            self.q.append(self.variable(f"q{i}", nq, qlo, qhi, q0))
            vb = np.concatenate([np.full(6, opts.base_velocity),
                                 np.full(nv - 6, opts.joint_velocity)])
            vb[locked] = 0.0
            if i in (0, N - 1):
                vb[:] = 0.0  # quasi-static first and last knots
            self.v.append(self.variable(f"v{i}", nv, -vb, vb, 0.0))
            self.r.append(self.variable(f"r{i}", 3, -10.0, 10.0, r0))
            self.w.append(self.variable(f"w{i}", 6, -10.0, 10.0, [0, 0, 1.0, r0[1], -r0[0], 0]))
            self.h.append(self.variable(f"h{i}", 6, -100.0, 100.0, 0.0))  # h_G / m
            # rotation entries reach +-1 (flat soles): bounds off the solution's values
            self.R.append(self.variable(f"R{i}", 9 * F, -2.0, 2.0, R0))
            self.p.append(self.variable(f"p{i}", 3 * F, -10.0, 10.0, p0))
            if i:
                self.dt.append(self.variable(f"dt{i}", 1, *opts.dt, 0.5 * sum(opts.dt)))
                self.dv.append(self.variable(f"dv{i}", nv, -vb * opts.dt[1],
                                             vb * opts.dt[1], 0.0))
        self._kinematics()
        self._dynamics()
        self._contacts()
        self._limits()

    # ------------------------------------------------------------------ building blocks
    def variable(self, name: str, n: int, lb, ub, x0) -> ca.SX:  # noqa: ANN001
        """A decision block of size ``n`` with bounds and initial value (broadcast)."""
        return self.nlp.variable(name, n, lb, ub, x0)

    def set_initial(self, name: str, value: NDArray) -> None:
        """Initial value of a variable block."""
        self.nlp.set_initial(name, value)

    def constrain(
        self,
        name: str,
        expr: ca.SX,
        lb: float = 0.0,
        ub: float = 0.0,
        contact: str = "",
        knot: int = -1,
    ) -> None:
        """``lb <= expr <= ub`` (small expression, grouped per knot), tagged for diagnostics
        with its kind ``name``, the contact (or frame) and the knot."""
        self.nlp.constrain(expr, lb, ub, (name, contact, knot), f"knot{knot}" if knot >= 0
                           else "global")

    def frame(self, i: int, name: str) -> tuple[ca.SX, ca.SX]:
        """World ``(R, p)`` of a frame at knot ``i`` (lifted variables)."""
        k = self._frame_index[name]
        R = ca.reshape(self.R[i][9 * k : 9 * k + 9], 3, 3)
        return R, self.p[i][3 * k : 3 * k + 3]

    def contact_points(self, i: int, c: ContactSpec) -> ca.SX:
        """World points of a contact at knot ``i`` (3 x k)."""
        R, p = self.frame(i, c.frame)
        return ca.repmat(p, 1, len(c.points)) + ca.mtimes(R, ca.DM(c.points.T))

    def time(self, i: int) -> ca.SX:
        """Time of knot ``i``."""
        return sum((self.dt[j] for j in range(1, i + 1)), ca.SX(0))

    def momentum_o(self, i: int) -> ca.SX:
        """``h_O = [m rdot; k_G + r x m rdot]`` at knot ``i`` (Eq. 5.55), over ``m g`` (the
        variable ``h[i]`` is ``h_G / m``)."""
        h = self.h[i]
        return ca.vertcat(h[:3], h[3:] + ca.cross(self.r[i], h[:3])) / _G

    # ------------------------------------------------------------------ constraints
    def _kinematics(self) -> None:
        """``r = com(q)``, ``h = A(q) v / m`` and the frame placements, one shared Function
        called at every knot."""
        kf = self.robot.knot_function()
        q = ca.SX.sym("q", self.robot.nq)
        v = ca.SX.sym("v", self.robot.nv)
        r, h = ca.SX.sym("r", 3), ca.SX.sym("h", 6)
        R, p = ca.SX.sym("R", self.R[0].numel()), ca.SX.sym("p", self.p[0].numel())
        rk, hk, Rk, pk = kf(q, v)
        res = ca.vertcat(r - rk, h - hk / self.mass, R - ca.vec(Rk), p - ca.vec(pk))
        fn = ca.Function("knot_kinematics_residual", [q, v, r, h, R, p], [res])
        for i in range(self.N):
            self.nlp.constrain_call(fn, [self.q[i], self.v[i], self.r[i], self.h[i],
                                         self.R[i], self.p[i]], 0.0, 0.0, ("kinematics", "", i))

    def _dynamics(self) -> None:
        integ = self.robot.integrator()
        q, qp = ca.SX.sym("q", self.robot.nq), ca.SX.sym("q_prev", self.robot.nq)
        dv = ca.SX.sym("dv", self.robot.nv)
        euler_q = ca.Function("euler_q", [q, qp, dv], [q - integ(qp, dv)])
        ez = ca.DM([0.0, 0.0, 1.0])
        self.constrain("unit_quaternion", ca.sumsqr(self.q[0][3:7]) - 1.0, knot=0)
        for i in range(self.N):
            wg = ca.vertcat(-ez, ca.cross(self.r[i], -ez))  # w_g / (m g)
            if i == 0:
                self.constrain("static", self.w[0] + wg, knot=0)
                continue
            dt = self.dt[i]
            self.constrain("euler_v", self.dv[i] - self.v[i] * dt, knot=i)
            self.nlp.constrain_call(euler_q, [self.q[i], self.q[i - 1], self.dv[i]], 0.0, 0.0,
                                    ("euler", "", i))
            self.constrain("euler", self.r[i] - self.r[i - 1] - self.h[i][:3] * dt, knot=i)
            self.constrain("euler", self.momentum_o(i) - self.momentum_o(i - 1)
                           - (self.w[i] + wg) * dt, knot=i)
        if self.N > 1:
            self.constrain("duration", self.time(self.N - 1), *self.opts.duration)

    def _contacts(self) -> None:
        for c in self.scene.contacts:
            plane = self.scene.plane(c)
            n, x0 = ca.DM(plane.normal), ca.DM(plane.point)
            t1 = ca.DM(plane.tangent)
            t2 = ca.DM(np.cross(plane.normal, plane.tangent))
            for i in range(self.N):
                s = c.stance_at(i)
                P = self.contact_points(i, c)
                R, p = self.frame(i, c.frame)
                tag = {"contact": c.name, "knot": i}
                if s is None:
                    d = ca.mtimes(n.T, P - ca.repmat(x0, 1, P.shape[1]))
                    cl = (self.opts.swing_clearance if c.swing_clearance is None
                          else c.swing_clearance)
                    self.constrain("clear", d, cl, ca.inf, **tag)
                    continue
                if c.flat:
                    self.constrain("flat", ca.vertcat(ca.dot(R[:, 2], t1), ca.dot(R[:, 2], t2)),
                                   **tag)
                    self.constrain("flat", ca.dot(R[:, 2], n), 0.5, ca.inf, **tag)
                if c.approach is not None:
                    ax = ca.mtimes(R, ca.DM(c.approach))
                    self.constrain("approach", -ca.dot(ax, n), c.approach_cos, ca.inf, **tag)
                if i == c.stances[s][0]:
                    on = P[:, :1] if c.flat else P
                    d = ca.mtimes(n.T, on - ca.repmat(x0, 1, on.shape[1]))
                    if self.elastic:
                        sl = self.variable(f"slack_{c.name}{i}", 1, 0.0, 10.0, 0.0)
                        self.slacks.append((c.name, i, sl))
                        self.constrain("on", -d - sl, -ca.inf, 0.0, **tag)
                        self.constrain("on", d - sl, -ca.inf, 0.0, **tag)
                    else:
                        self.constrain("on", d, **tag)
                    self._region(c, s, P, plane, tag)
                elif c.flat:
                    Rp, pp = self.frame(i - 1, c.frame)
                    self.constrain("stay", p - pp, **tag)
                    self.constrain("stay", ca.dot(R[:, 0] - Rp[:, 0], t2), **tag)
                else:
                    self.constrain("stay", P - self.contact_points(i - 1, c), **tag)

    def _region(self, c: ContactSpec, s: int, P: ca.MX, plane, tag: dict) -> None:  # noqa: ANN001
        lo, hi = plane.lower.copy(), plane.upper.copy()
        if c.regions[s] is not None:
            lo[0] = max(lo[0], c.regions[s][0])
            hi[0] = min(hi[0], c.regions[s][1])
        for k in range(3):
            if np.isfinite(lo[k]) or np.isfinite(hi[k]):
                self.constrain("region", P[k, :], lo[k], hi[k], **tag)

    def _limits(self) -> None:
        lim = self.body
        y0 = self.scene.geometry.inner_y
        for i in range(self.N):
            for f, cl in lim.wall_clearance.items():
                _, p = self.frame(i, f)
                self.constrain("wall", p[1], -y0 + cl, y0 - cl, contact=f, knot=i)
            if lim.foot_separation is not None:
                left, right, d = lim.foot_separation
                gap = self.frame(i, left)[1][1] - self.frame(i, right)[1][1]
                self.constrain("feet", gap, d, ca.inf, contact=f"{left}/{right}", knot=i)
            for f, deg in lim.upright.items():
                R, _ = self.frame(i, f)
                self.constrain("upright", R[2, 2], np.cos(np.deg2rad(deg)), ca.inf, contact=f,
                               knot=i)

    # ------------------------------------------------------------------ collisions
    def add_collisions(self, col: SceneCollisions, q_warm: NDArray) -> int:
        """Every link's spheres off the walls and the floor at the knots and at the samples
        ``q[i-1] (+) s dv[i]`` between them, the contact exclusions and the fingertip rows of
        :mod:`cwslib.walls.collision`; pairs screened at the warm start ``q_warm`` (N, nq).
        Returns the number of sphere-face pairs with rows."""
        st = col.settings
        D0 = np.array([col.distances(self.robot, q) for q in q_warm])  # N x S x P
        ks, js = np.nonzero(D0.min(axis=0) <= st.screen)
        if len(ks):
            self._sphere_rows(col, ks, js)
        for c in self.scene.contacts:
            T = col.tips.get(c.name)
            if T is None or not len(T):
                continue
            plane = self.scene.plane(c)
            n, off = ca.DM(plane.normal), float(plane.normal @ plane.point)
            for i in range(self.N):
                if c.stance_at(i) is not None:
                    R, p = self.frame(i, c.frame)
                    P = ca.mtimes(R, ca.DM(T.T)) + ca.repmat(p, 1, len(T))
                    self.constrain("tips", ca.mtimes(n.T, P) - off, 0.0, ca.inf,
                                   contact=c.name, knot=i)
            self._tip_sample_rows(col, c, T, n, off)
        return len(ks)

    def _tip_sample_rows(self, col: SceneCollisions, c: ContactSpec, T: NDArray, n: ca.DM,
                         off: float) -> None:
        """The fingertip rows of ``c`` also at the samples ``q[i-1] (+) s dv[i]`` between two
        knots of one stance (where its contact bodies' spheres are not held off its surface)."""
        kin = self.robot.kinematics
        R, p = kin.frame_placement_expr(c.frame)
        tips = ca.Function(f"tips_{c.name}", [kin.q],
                           [(ca.mtimes(n.T, ca.mtimes(R, ca.DM(T.T)) + ca.repmat(p, 1, len(T)))
                             - off).T])
        qp, dv = ca.SX.sym("q_prev", self.robot.nq), ca.SX.sym("dv", self.robot.nv)
        integ = self.robot.integrator()
        Fs = [ca.Function(f"tips_{c.name}_s{k}", [qp, dv], [tips(integ(qp, s * dv))])
              for k, s in enumerate(col.settings.fractions)]
        for i in range(1, self.N):
            if c.stance_at(i) is None or c.stance_at(i) != c.stance_at(i - 1):
                continue
            for k, Fk in enumerate(Fs):
                self.nlp.constrain_call(Fk, [self.q[i - 1], self.dv[i]], 0.0, np.inf,
                                        ("tips", f"{c.name} s={col.settings.fractions[k]:.2f}",
                                         i))

    def _sphere_rows(self, col: SceneCollisions, ks: NDArray, js: NDArray) -> None:
        """Rows ``n_j . c_k(q) - d_j - r_k - margin >= 0`` of the pairs ``(ks, js)``."""
        kin, st = self.robot.kinematics, col.settings
        C = col.centers_expr(self.robot)
        N = np.array([h.normal for h in col.planes])
        off = np.array([h.offset for h in col.planes])
        dist = (ca.sum1(C[:, ks.tolist()] * ca.DM(N[js].T)).T
                - ca.DM(off[js] + col.radii[ks] + st.margin))
        F = ca.Function("collision_knot", [kin.q], [dist])
        qp, dv = ca.SX.sym("q_prev", self.robot.nq), ca.SX.sym("dv", self.robot.nv)
        integ = self.robot.integrator()
        Fs = [ca.Function(f"collision_s{k}", [qp, dv], [F(integ(qp, s * dv))])
              for k, s in enumerate(st.fractions)]
        names = [h.name for h in col.planes]

        def lower(held: list[ContactSpec]) -> NDArray:
            lb = np.zeros(len(ks))
            for c in held:
                lb[np.isin(ks, col.contact_spheres[c.name]) & (js == names.index(c.surface))] = (
                    -np.inf)
            return lb

        for i in range(self.N):
            self.nlp.constrain_call(F, [self.q[i]], lower(self.scene.active(i)), np.inf,
                                    ("collision", "", i))
            if i == 0:
                continue
            held = [c for c in self.scene.contacts
                    if c.stance_at(i) is not None and c.stance_at(i) == c.stance_at(i - 1)]
            for k, Fk in enumerate(Fs):
                self.nlp.constrain_call(Fk, [self.q[i - 1], self.dv[i]], lower(held), np.inf,
                                        ("collision", f"s={st.fractions[k]:.2f}", i))

    def contact_forces(self, i: int, cost_weight: float) -> list[tuple[ContactSpec, list]]:
        """Contact forces (over ``m g``) of knot ``i`` in the (bounded) linearized friction
        cones summing to the wrench ``w[i]`` (Eq. 3.5-3.7), cost ``cost_weight |f|^2``: per
        active contact, its cone weights (one variable block per point) and the map
        ``scale * E`` (3 x edges) from weights to force."""
        mg = self.mg
        wsum = ca.SX.zeros(6)
        out = []
        for c in self.scene.active(i):
            plane = self.scene.plane(c)
            E = ca.DM(c.contacts(np.zeros((1, 3)), plane)[0].edges.T)  # 3 x ne
            P = self.contact_points(i, c)
            scale = (c.max_force / mg) if c.is_bounded else 1.0
            lams = []
            for k in range(len(c.points)):
                lam = self.variable(f"lambda_{c.name}{i}_{k}", c.num_edges, 0.0, 10.0,
                                    0.1 if not c.is_bounded else 0.05)
                if c.is_bounded:
                    self.constrain("bound", ca.sum1(lam), -ca.inf, 1.0, contact=c.name, knot=i)
                f = scale * ca.mtimes(E, lam)
                wsum += ca.vertcat(f, ca.cross(P[:, k], f))
                self.nlp.minimize(cost_weight * ca.sumsqr(f))
                lams.append(lam)
            out.append((c, lams, scale * E))
        self.constrain("wrench", self.w[i] - wsum, knot=i)
        return out

    def add_torque_limits(self, fraction: float) -> None:
        """Beyond the thesis: at every knot, contact forces (:meth:`contact_forces`) and the
        quasi-static joint torques (:func:`cwslib.walls.torques.static_torque_function`)
        within ``fraction`` of the effort limits."""
        from cwslib.walls.torques import static_torque_function

        lim = np.asarray(self.robot.model.effortLimit, float)[6:] / self.mg * fraction
        fns: dict[tuple[str, ...], ca.Function] = {}
        for i in range(self.N):
            fc = self.contact_forces(i, self.weights.forces)
            key = tuple(c.name for c, _, _ in fc)
            if key not in fns:
                fns[key] = static_torque_function(
                    self.robot, [(c, SE) for c, _, SE in fc], self.mg)
            args = [self.q[i]] + [lam for _, lams, _ in fc for lam in lams]
            self.nlp.constrain_call(fns[key], args, -lim, lim, ("torque", "", i))

    # ------------------------------------------------------------------ cost
    def add_costs(self) -> None:
        """The regularization terms of Eq. (5.57), summed over the knots."""
        w = self.weights
        qn = ca.DM(self.robot.q_nominal[7:])
        ez = ca.DM([0.0, 0.0, 1.0])
        for i in range(self.N):
            acc = _G * (self.w[i][:3] - ez)  # rddot = w / m + g
            self.nlp.minimize(w.com_acc * ca.sumsqr(acc)
                              + w.joint_velocity * ca.sumsqr(self.v[i][6:])
                              + w.posture * ca.sumsqr(self.q[i][7:] - qn)
                              + w.cam * self.mass**2 * ca.sumsqr(self.h[i][3:]))

    def solve(self, ipopt: dict, name: str) -> NLPSolution:
        """Solve the NLP (IPOPT)."""
        return self.nlp.solve(ipopt, name)

    def slices(self) -> dict[str, slice]:
        """Position of every variable block in ``x``."""
        return self.nlp.slices()

    @property
    def meta(self) -> list[tuple[str, str, int]]:
        """Tag of every constraint block (after :meth:`solve`)."""
        return [m for m, _ in self.nlp.blocks_meta]

    def constraint_slices(self) -> list[slice]:
        """Rows of every constraint block (after :meth:`solve`)."""
        return [sl for _, sl in self.nlp.blocks_meta]
