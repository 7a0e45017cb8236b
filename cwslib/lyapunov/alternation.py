"""Algorithm 3 (tri-linear alternation) from an initial guess, with every SDP's solver status.

:func:`run_variant` starts either from the thesis's guess (LQR policy, ``V0`` the LQR
cost-to-go, ``rho`` by bisection, then the multipliers maximizing ``trace G_O``) or from the
``v_init`` SDP (``V``, ``rho``, ``G_O`` and the domain multipliers searched with the level
multipliers fixed to constants) or the ``v_feasible`` SDP (the same at ``rho = 1`` without
``G_O``, for the sealed formulations), then runs steps 1-3 until ``trace G_O`` stops growing.
:func:`thesis_steps` runs each step once from the initial guess, as Sec. 6.3 reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from cwslib.lyapunov.model import PusherBlock
from cwslib.lyapunov.program import (
    SOLVERS,
    STEPS,
    Certificate,
    Options,
    StepResult,
    bisect_rho,
    solve_step,
)
from cwslib.settings import at_least, one_of, positive, require

__all__ = ["INITS", "AlternationSettings", "Record", "Variant", "VariantResult", "run_variant",
           "thesis_steps"]

#: How a variant starts: the thesis's LQR guess with ``rho`` by bisection, the ``v_init`` SDP,
#: or the ``v_feasible`` SDP (issue 25: ``V`` searched at ``rho = 1`` with the region sealed,
#: no ``G_O``; the multipliers step then finds ``G_O``).
INITS = ("lqr", "v_init", "v_feasible", "sim_fit")

#: ``sim_fit``: runs of the initial policy from the region's boundary layer (seed 0), their
#: length (s) and the bisection's upper end below the fitted seal level 1.
SIM_FIT_RUNS, SIM_FIT_T, SIM_FIT_TOP = 60, 2.0, 0.999


@dataclass(frozen=True)
class Variant(Options):
    """One formulation of the diagnostic table: the :class:`Options` of its SDPs, its name,
    how it starts (:data:`INITS`) and whether the SOS programs use the scaled state
    ``z = D^-1 x`` (``scaled``; false: ``D = I``)."""

    name: str = "thesis"
    init: str = "lqr"
    scaled: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        require(one_of(self, "init", INITS))


@dataclass(frozen=True)
class AlternationSettings:
    """Algorithm 3's loop: at most ``iterations`` rounds of steps 1-3 until ``trace G_O``
    grows by less than ``rel_tol`` (relative); the initial level by ``bisect_iterations``
    bisections in ``rho_bounds``; ``second_solver`` retries the initial multipliers (None:
    no retry)."""

    iterations: int = 5
    rel_tol: float = 1.0e-3
    rho_bounds: tuple[float, float] = (1.0e-3, 1.0e4)
    bisect_iterations: int = 12
    second_solver: str | None = "SCS"

    def __post_init__(self) -> None:
        require(at_least(self, 1, "iterations", "bisect_iterations"),
                positive(self, "rel_tol"),
                [("rho_bounds", lambda: len(self.rho_bounds) == 2
                  and 0 < self.rho_bounds[0] < self.rho_bounds[1], "[lo, hi] with 0 < lo < hi")],
                [] if self.second_solver is None else one_of(self, "second_solver", SOLVERS))


@dataclass
class Record:
    """A row of ``alternation.csv``."""

    variant: str
    iteration: int
    step: str
    solver: str
    status: str
    rho: float
    trace_G: float
    time_s: float


@dataclass
class VariantResult:
    """The records, the initial and final certificates (None when none was found)."""

    name: str
    records: list[Record] = field(default_factory=list)
    initial: Certificate | None = None
    final: Certificate | None = None
    init_status: str = ""


def _record(out: VariantResult, it: int, res: StepResult, rho: float) -> None:
    cert = res.certificate
    out.records.append(Record(out.name, it, res.step, res.solver, res.status,
                              cert.rho if cert is not None else rho,
                              res.trace_G, res.time_s))


def run_variant(variant: Variant, guess: Certificate, params: PusherBlock,
                settings: AlternationSettings | None = None) -> VariantResult:
    """One row group of the diagnostic table (see the module docstring)."""
    s = settings or AlternationSettings()
    opts, rho_bounds = variant, s.rho_bounds
    out = VariantResult(variant.name)
    if variant.init == "lqr":
        rho, log = bisect_rho(guess, params, opts, *rho_bounds, s.bisect_iterations)
        for r in log:
            _record(out, 0, r, float("nan"))
        if rho is None:
            out.init_status = f"no feasible rho in [{rho_bounds[0]:g}, {rho_bounds[1]:g}]" \
                              f" ({log[0].status} at the largest)"
            return out
        start = guess.copy(rho=rho)
    elif variant.init == "sim_fit":
        cand, status = _sim_fit(guess, params, opts)
        if cand is None:
            out.init_status = f"sim_fit {status}"
            return out
        rho, log = bisect_rho(cand, params, opts, *cand_bounds(cand), s.bisect_iterations)
        for r in log:
            _record(out, 0, r, float("nan"))
        if rho is None:
            out.init_status = (f"sim_fit {status}; no feasible rho in [{cand.rho:.3g}, "
                               f"{SIM_FIT_TOP}] ({log[0].status} at the largest)")
            return out
        start = cand.copy(rho=rho)
    elif variant.init == "v_feasible":
        res = solve_step("v_feasible", guess.copy(rho=1.0), params, opts)
        _record(out, 0, res, 1.0)
        if res.status.startswith("solver error") and s.second_solver:
            res = solve_step("v_feasible", guess.copy(rho=1.0), params, opts,
                             solver=s.second_solver)
            _record(out, 0, res, 1.0)
        if res.certificate is None:
            out.init_status = f"v_feasible {res.status}"
            return out
        start = res.certificate
    elif variant.init == "v_init":
        # a sublevel formulation starts from the ball-region v_init (constant level
        # multipliers cannot carry both V >= rho and V <= kappa rho)
        o = opts if opts.init_region is None else replace(
            opts, region=opts.init_region, sublevel=None, inner_radius=None, sos_degree=2,
            init_region=None)
        res = solve_step("v_init", guess, params, o)
        _record(out, 0, res, float("nan"))
        if res.status.startswith("solver error") and s.second_solver:
            # issue 25: a solver error decides nothing; the second solver decides it
            res = solve_step("v_init", guess, params, o, solver=s.second_solver)
            _record(out, 0, res, float("nan"))
        if res.certificate is None:
            out.init_status = f"v_init {res.status}"
            return out
        start = res.certificate
    else:
        raise ValueError(f"init {variant.init!r}: one of {', '.join(INITS)}")
    res = solve_step("multipliers", start, params, opts)
    _record(out, 0, res, start.rho)
    if res.certificate is None and s.second_solver:
        res = solve_step("multipliers", start, params, opts, solver=s.second_solver)
        _record(out, 0, res, start.rho)
    if res.certificate is None:
        out.init_status = f"multipliers {res.status}"
        return out
    out.init_status = "ok"
    out.initial = out.final = res.certificate
    current, trace = res.certificate, res.trace_G
    for it in range(1, s.iterations + 1):
        for step in STEPS:
            res = solve_step(step, current, params, opts)
            _record(out, it, res, current.rho)
            if res.certificate is not None:
                current = res.certificate
        new = float(np.trace(current.G))
        out.final = current
        if abs(new - trace) <= s.rel_tol * max(abs(trace), 1e-12):
            break
        trace = new
    return out


def cand_bounds(cand: Certificate) -> tuple[float, float]:
    """The bisection interval of a fitted candidate: from its ``gamma`` to below its seal."""
    return max(cand.rho, 1e-3), SIM_FIT_TOP


def _sim_fit(guess: Certificate, params: PusherBlock, opts: Options
             ) -> tuple[Certificate | None, str]:
    """Approach 4 of issue 25: ``V`` fitted to runs of the guess's policy
    (:func:`cwslib.lyapunov.seed.fit_to_runs`), returned with ``rho = gamma``."""
    from cwslib.lyapunov.checks import boundary_layer_states
    from cwslib.lyapunov.model import Controller
    from cwslib.lyapunov.program import region_of
    from cwslib.lyapunov.seed import fit_to_runs
    from cwslib.lyapunov.simulate import simulate_events

    region = region_of(opts, guess, params)
    if region is None:
        return None, "needs a region"
    X0 = boundary_layer_states(np.random.default_rng(0), SIM_FIT_RUNS, guess.copy(rho=0.0),
                               params, region, -1.0, layer=1.0)
    ctrl = Controller(guess.K, guess.b)
    runs = [simulate_events(x, ctrl, params, SIM_FIT_T, dt_out=0.02, max_norm=1e3)
            for x in X0]
    V, gamma, slack, status = fit_to_runs(runs, guess.scale, guess.center, region, params,
                                          opts.epsilon)
    if V is None:
        return None, status
    return guess.copy(V=V, rho=gamma), f"fit {status} (gamma {gamma:.3g}, slack {slack:.3g})"


def thesis_steps(name: str, initial: Certificate | None, guess: Certificate,
                 params: PusherBlock, opts: Options,
                 solvers: tuple[str, ...] = ("CLARABEL", "SCS")) -> tuple[list[Record], int, int]:
    """Steps 1-3 of Algorithm 3, each directly from the initial guess (Sec. 6.3), with each
    solver. Steps 1 and 2 need the initial multipliers, so they are formed only when the
    initial guess exists; step 3 searches them and is always formed (with ``G_O`` from the
    initial guess, or without the containment). Returns the records, how many steps were
    formed and how many failed (not ``optimal`` with the first solver)."""
    records, formed, failed = [], 0, 0
    for step in STEPS:
        base = initial
        if base is None:
            if step != "step3":
                for solver in solvers:
                    records.append(Record(name, 1, step, solver, "not formed: no initial "
                                          "multipliers", float("nan"), float("nan"), 0.0))
                continue
            base = guess.copy(rho=guess.rho if np.isfinite(guess.rho) else 1.0, G=None)
        formed += 1
        for k, solver in enumerate(solvers):
            res = solve_step(step, base, params, opts, solver=solver)
            rho = res.certificate.rho if res.certificate is not None else base.rho
            records.append(Record(name, 1, step, solver, res.status, rho, res.trace_G,
                                  res.time_s))
            if k == 0 and res.status != "optimal":
                failed += 1
    return records, formed, failed
