"""Hybrid simulators of the pusher-block system (Sec. 6.2.1).

:func:`simulate_events` is event-driven: inside a contact mode (which pushers are in sustained
contact, the block sliding right / left or sticking) the closed loop is a smooth ODE
integrated with ``scipy.integrate.solve_ivp`` and its events (a guard closing, a contact force
vanishing, the block velocity crossing zero, the sticking force reaching ``mu m g``); at an
event, inelastic impacts (:func:`cwslib.lyapunov.model.impact_map`) and the next consistent
mode (enumerated, complementarity checked) are applied. :func:`simulate_steps` is a
velocity-level time-stepping scheme (impulses per step, friction impulse bounded by
``mu m g dt``) for the cross-check.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from cwslib.lyapunov.model import (
    P0,
    P1,
    P2,
    V0,
    V1,
    V2,
    Z1,
    Z2,
    Controller,
    PusherBlock,
    contact_forces,
    flow,
    guard_rates,
    guards,
    impact_map,
)

__all__ = ["Mode", "Trajectory", "find_mode", "simulate_events", "simulate_steps"]

TOL = 1e-9


@dataclass(frozen=True)
class Mode:
    """A contact mode: pushers in sustained contact and the block's friction state."""

    active: tuple[bool, bool]
    friction: int          # +1 sliding right, -1 sliding left, 0 sticking

    @property
    def label(self) -> str:
        """e.g. ``c1-stick``, ``free-slide+``."""
        contacts = "".join(str(i + 1) for i in range(2) if self.active[i])
        friction = {0: "stick", 1: "slide+", -1: "slide-"}[self.friction]
        return f"{'c' + contacts if contacts else 'free'}-{friction}"


@dataclass
class Trajectory:
    """Times (n,), states (n, 8), mode labels (n,), number of impacts."""

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    mode: list[str]
    impacts: int


def find_mode(x: NDArray[np.float64], u: NDArray[np.float64], params: PusherBlock,
              avoid: Mode | None = None) -> Mode:
    """The consistent contact mode at ``x`` (after impacts): enumerate the closed, non-
    separating guards and the friction states, keep the one satisfying complementarity. At a
    switching point (a force at zero, the friction at its limit) two modes are consistent;
    then the one other than ``avoid`` (the mode that just ended) is returned."""
    found = []
    phi, rate = guards(x, params), guard_rates(x)
    cand = [i for i in range(2) if phi[i] <= 1e-7 and rate[i] <= 1e-7]
    frictions = [int(np.sign(x[V0]))] if abs(x[V0]) > 1e-9 else [0, 1, -1]
    fmax = params.mu * params.m * params.g
    for friction in frictions:
        for n_act in range(len(cand), -1, -1):
            for act in itertools.combinations(cand, n_act):
                active = (0 in act, 1 in act)
                lam, acc = contact_forces(x, u, active, friction, params)
                rel = np.array([acc[0] - acc[1], acc[2] - acc[0]])
                ok = all(lam[1 + i] >= -1e-9 for i in act)
                ok &= all(rel[i] >= -1e-9 for i in cand if i not in act)
                if friction == 0:
                    ok &= abs(lam[0]) <= fmax * (1 + 1e-12)
                elif abs(x[V0]) <= 1e-9:
                    ok &= friction * acc[0] > -1e-9    # at the friction limit: may start
                if ok:
                    found.append(Mode(active, friction))
    if not found:
        raise RuntimeError(f"no consistent contact mode at {x}")
    return next((m for m in found if m != avoid), found[0])


def _project(x: NDArray[np.float64], mode: Mode, params: PusherBlock) -> NDArray[np.float64]:
    """Snap the state onto its mode's manifold (closed guards, zero relative velocity)."""
    x = x.copy()
    if mode.friction == 0:
        x[V0] = 0.0
    if mode.active[0]:
        x[P1], x[V1] = x[P0] - params.l, x[V0]
    if mode.active[1]:
        x[P2], x[V2] = x[P0] + params.l, x[V0]
    return x


def _mode_rhs(mode: Mode, ctrl: Controller, params: PusherBlock):
    def rhs(_t: float, x: NDArray[np.float64]) -> NDArray[np.float64]:
        u = ctrl(x)
        lam, _ = contact_forces(x, u, mode.active, mode.friction, params)
        return flow(x, u, lam, params)

    return rhs


def _mode_events(mode: Mode, ctrl: Controller, params: PusherBlock,
                 max_norm: float = np.inf) -> list:
    fmax = params.mu * params.m * params.g
    events = []
    if np.isfinite(max_norm):
        def ev_norm(_t, x):
            return max_norm - np.max(np.abs(x))
        ev_norm.terminal, ev_norm.direction = True, -1
        events.append(ev_norm)

    def force(i: int):
        return lambda _t, x: contact_forces(x, ctrl(x), mode.active, mode.friction, params)[0][i]

    for i in range(2):
        if mode.active[i]:
            ev = force(1 + i)
        else:
            def ev(_t, x, i=i):
                return guards(x, params)[i]
        ev.terminal, ev.direction = True, -1
        events.append(ev)
    if mode.friction != 0:
        def ev_v(_t, x):
            return x[V0]
        ev_v.terminal, ev_v.direction = True, -mode.friction
        events.append(ev_v)
    else:
        def ev_f(_t, x):
            return fmax - abs(force(0)(_t, x))
        ev_f.terminal, ev_f.direction = True, -1
        events.append(ev_f)
    return events


def simulate_events(x0: ArrayLike, ctrl: Controller, params: PusherBlock, t_end: float,
                    max_events: int = 400, dt_out: float = 0.01,
                    rtol: float = 1e-8, max_norm: float = np.inf) -> Trajectory:
    """Event-driven simulation from ``x0`` over ``[0, t_end]`` (output every ``dt_out``);
    stops early (the last time below ``t_end``) after ``max_events`` events or when
    ``|x|`` exceeds ``max_norm`` (a diverging run)."""
    x = np.asarray(x0, dtype=float).copy()
    t = 0.0
    ts, xs, modes = [0.0], [x.copy()], [""]
    impacts = 0
    previous: Mode | None = None
    for _ in range(max_events):
        if not np.all(np.abs(x) < max_norm):
            break
        phi, rate = guards(x, params), guard_rates(x)
        if np.any((phi <= 1e-7) & (rate < -1e-7)):
            x = impact_map(x, params)
            impacts += 1
        mode = find_mode(x, ctrl(x), params, avoid=previous)
        previous = mode
        x = _project(x, mode, params)
        modes[0] = modes[0] or mode.label
        if t >= t_end:
            break
        grid = np.append(np.arange(np.ceil(t / dt_out) * dt_out, t_end - 1e-9, dt_out), t_end)
        grid = grid[(grid > t) & (grid <= t_end)]
        sol = solve_ivp(_mode_rhs(mode, ctrl, params), (t, t_end), x, method="DOP853",
                        t_eval=grid, events=_mode_events(mode, ctrl, params, max_norm),
                        rtol=rtol, atol=1e-10)
        t_out = np.asarray(sol.t, dtype=float).reshape(-1)
        if t_out.size:
            ts.extend(t_out.tolist())
            xs.extend(np.asarray(sol.y).reshape(8, -1).T)
            modes.extend([mode.label] * t_out.size)
        if sol.status == 1:
            hit = [e for e in sol.t_events if e.size]
            t_new = min(e[0] for e in hit)
            x = sol.y_events[[k for k, e in enumerate(sol.t_events) if e.size and
                              e[0] == t_new][0]][0].copy()
            if t_new <= t + 1e-12:     # a repeated event: step past it in the next mode
                t_new = t + 1e-9
            t = t_new
        else:
            t = t_end
            break
    return Trajectory(np.array(ts), np.array(xs), modes, impacts)


def simulate_steps(x0: ArrayLike, ctrl: Controller, params: PusherBlock, t_end: float,
                   dt: float = 1e-4, dt_out: float = 0.01) -> Trajectory:
    """Velocity-level time stepping: per step the contact impulses ``P_i >= 0`` (inelastic,
    only on guards that would close within the step) and the friction impulse
    ``|F| <= mu m g dt`` solve a small complementarity problem by enumeration; positions by
    semi-implicit Euler, the sensor by implicit Euler ``zeta+ = (zeta + k P) / (1 + k dt)``."""
    x = np.asarray(x0, dtype=float).copy()
    m = np.array([params.m, params.m1, params.m2])
    fmax_dt = params.mu * params.m * params.g * dt
    Dv = np.array([[1.0 / m[0], -1.0 / m[1], 0.0], [-1.0 / m[0], 0.0, 1.0 / m[2]]])  # per P_i
    G = np.array([[1.0, -1.0, 0.0], [-1.0, 0.0, 1.0]])
    n_steps = int(round(t_end / dt))
    every = max(1, int(round(dt_out / dt)))
    ts, xs = [0.0], [x.copy()]
    for s in range(1, n_steps + 1):
        u = ctrl(x)
        v_free = x[[V0, V1, V2]] + dt * np.array([0.0, u[0] / m[1], u[1] / m[2]])
        phi = guards(x, params)
        near = [i for i in range(2) if phi[i] + dt * (G[i] @ v_free) <= 0.0]
        best = None
        for friction in (0, 1, -1):
            for n_act in range(len(near), -1, -1):
                for act in itertools.combinations(near, n_act):
                    idx = list(act)
                    # unknowns: P (active), F (stick) ; solve linear conditions
                    res = _step_solve(v_free, phi, dt, idx, friction, Dv, G, m, fmax_dt)
                    if res is None:
                        continue
                    P, F, v = res
                    rel = phi + dt * (G @ v)
                    ok = all(P[i] >= -1e-12 for i in idx)
                    ok &= all(rel[i] >= -1e-12 for i in near if i not in idx)
                    ok &= abs(F) <= fmax_dt * (1 + 1e-9) if friction == 0 else \
                        friction * v[0] > 0
                    if ok:
                        best = (P, v)
                        break
                if best:
                    break
            if best:
                break
        P, v = best if best else (np.zeros(2), v_free)
        x[[V0, V1, V2]] = v
        x[[P0, P1, P2]] += dt * v
        x[[Z1, Z2]] = (x[[Z1, Z2]] + params.k * np.maximum(P, 0.0)) / (1.0 + params.k * dt)
        if s % every == 0:
            ts.append(s * dt)
            xs.append(x.copy())
    return Trajectory(np.array(ts), np.array(xs), ["steps"] * len(ts), 0)


def _step_solve(v_free, phi, dt, idx, friction, Dv, G, m, fmax_dt):
    """Velocities after the impulses ``P_idx`` (closing the active guards exactly at the end of
    the step) and the friction impulse ``F`` (stick: block at rest; slide: ``-+fmax dt``)."""
    n = len(idx) + (1 if friction == 0 else 0)
    fric = 0.0 if friction == 0 else -friction * fmax_dt
    base = v_free + np.array([fric / m[0], 0.0, 0.0])
    cols = [Dv[i] for i in idx]
    if friction == 0:
        cols.append(np.array([1.0 / m[0], 0.0, 0.0]))
    if n == 0:
        return np.zeros(2), fric, base
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    rows = [(G[i], -phi[i] / dt) for i in idx]
    if friction == 0:
        rows.append((np.array([1.0, 0.0, 0.0]), 0.0))
    for r, (g, target) in enumerate(rows):
        for c, col in enumerate(cols):
            A[r, c] = g @ col
        rhs[r] = target - g @ base
    try:
        sol = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        return None
    P = np.zeros(2)
    P[idx] = sol[: len(idx)]
    F = sol[-1] if friction == 0 else fric
    v = base + sum(c * s for c, s in zip(cols, sol, strict=True))
    return P, F, v
