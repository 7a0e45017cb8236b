"""Chapter 6 pipeline: a force-feedback grasp controller with an SOS Lyapunov certificate.

``python -m experiments.lyapunov`` (dvc stage ``lyapunov``): the pusher-block model
(:mod:`cwslib.lyapunov`), the thesis's initial guess (LQR + gamma zeta, ``V0`` the LQR
cost-to-go, ``rho`` by bisection) and Algorithm 3 as written, each step's solver status
recorded (Clarabel, SCS as second opinion); then the "make it work" variants of the
diagnostic table; the best variant that survives the independent checks (sampled
falsification, containment by eigenvalues and sampling, event-driven and pybullet
simulations) is the final certificate. Writes ``results/lyapunov/``.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from typing import Any

import hydra
import numpy as np
import pandas as pd
from omegaconf import DictConfig

from cwslib.lyapunov.alternation import Variant, VariantResult, run_variant, thesis_steps
from cwslib.lyapunov.checks import (
    VACUOUS_RTOL,
    G_stats,
    boundary_layer_states,
    check_run,
    containment_eig,
    containment_sampled,
    level_in_ball,
    mode_upper_level,
    physical_level,
    seal_level,
    seal_sampled,
    started_outside_frac,
    sublevel_radius,
)
from cwslib.lyapunov.conditions import CONDITIONS
from cwslib.lyapunov.falsify import FALSIFY_MODES, falsify, superposition_residual
from cwslib.lyapunov.initial import initial_certificate
from cwslib.lyapunov.model import STATE, Controller, PusherBlock
from cwslib.lyapunov.polynomials import rescale
from cwslib.lyapunov.program import Certificate, Options, region_of, solve_step
from cwslib.lyapunov.region import Region, ball
from cwslib.lyapunov.simulate import simulate_events, simulate_steps
from experiments.app import launch, run_app
from experiments.io import ResultWriter, progress, stage
from experiments.lyapunov_config import LyapunovConfig

__all__ = ["run", "guess"]

#: ``final.certified`` needs at least this many runs per simulator and falsification
#: samples per non-empty mode (issue 25).
MIN_RUNS, MIN_SAMPLES = 200, 1_000_000


def _all_conditions(v: Variant) -> bool:
    """The variant certifies all four conditions (not a diagnostic subset)."""
    return set(v.conditions) == set(CONDITIONS)


def guess(cfg: LyapunovConfig, params: PusherBlock, v: Variant) -> Certificate:
    """The thesis's initial guess (Eq. 6.35-6.36) in the variant's state scaling."""
    c = cfg.controller
    scale = np.asarray(cfg.scale, float) if v.scaled else np.ones(8)
    return initial_certificate(params, c.q_pos, c.q_vel, c.r, c.gamma, scale)


def _region(cert: Certificate, v: Variant, radius: float) -> tuple[float, float | None]:
    """The sampling radius and the upper level of the set the SOS conditions cover: the ball
    ``|z - z*| <= region`` (no level) or the sublevel set ``{V <= kappa rho}`` (a ball
    around it, the level ``kappa rho``)."""
    if v.sublevel is not None:
        level = v.sublevel * cert.rho
        return sublevel_radius(cert, level), level
    return (v.region if v.region is not None else radius), None


def _region_obj(cert: Certificate, v: Variant, params: PusherBlock, radius: float) -> Region:
    """The region the variant's conditions hold on (:func:`region_of`); the sampling ball of
    ``radius`` for a formulation without one (its conditions are global)."""
    reg = region_of(v, cert, params)
    return reg if reg is not None else ball(radius, cert.scale, cert.center)


def _sealed_level(cert: Certificate, v: Variant, params: PusherBlock) -> float:
    """The level below which the sublevel set lies in the covered set: ``kappa rho`` for the
    sublevel form, else the lowest ``V`` on the region's sphere (over the physical states,
    by an SOS lower bound, when the variant seals on physical states)."""
    if v.sublevel is not None:
        return v.sublevel * cert.rho
    if v.region is None:
        return float("inf")
    if v.region_shape != "ball":          # the variant's own region (issue 25), not a ball
        return seal_level(cert, region_of(v, cert, params), params, v.ball_domains)[0]
    if v.ball_domains:
        return physical_level(cert, v.region, params)
    return level_in_ball(cert, v.region)


def _quick_checks(cert: Certificate, params: PusherBlock, v: Variant, n: int,
                  radius: float, tol: float, rng: np.random.Generator) -> dict[str, Any]:
    r, level = _region(cert, v, radius)
    fr = (1.0,) if v.impact == "jump" else (0.1, 0.25, 0.5, 0.75, 1.0)
    reg = region_of(v, cert, params) if v.sublevel is None else None
    res = falsify(cert, params, n, rng, r, tol, fractions=fr, level=level, region=reg)
    in_region = _sealed_level(cert, v, params)
    lam, logdet = G_stats(cert.G)
    out = {"falsify_counterexamples": int(sum(f.count for f in res)),
           "falsify_samples_min": int(min(f.samples for f in res)),
           "falsify_max_dV": float(np.nanmax([f.max_dV for f in res])),
           "containment_eig": containment_eig(cert) if cert.V.degree <= 2 else float("nan"),
           "level_in_region": in_region, "G_min_eig": lam, "logdet_G": logdet}
    if reg is not None:      # issue 25: the seal by an SDP on the physical states
        out["level_sealed"], out["seal_sdp_status"] = seal_level(cert, reg, params)
    else:
        out["level_sealed"] = in_region
    out["region_covers_level"] = bool(out["level_sealed"] > cert.rho)
    return out


def _statuses(res: VariantResult) -> str:
    """The SDP statuses of a variant, ``step/solver: status xN`` in order of first use."""
    counts: dict[tuple[str, str, str], int] = {}
    for r in res.records:
        key = (r.step, r.solver, r.status.split(":")[0] if r.status.startswith("solver error")
               else r.status)
        counts[key] = counts.get(key, 0) + 1
    return "; ".join(f"{st}/{so}: {sta}" + (f" x{n}" if n > 1 else "")
                     for (st, so, sta), n in counts.items())


def _reason(res: VariantResult, v: Variant, checks: dict[str, Any]) -> str:
    """The measured reason a variant fails the quick checks (or ``passes``)."""
    if res.final is None:
        return f"no certificate: {res.init_status}"
    why = []
    if not _all_conditions(v):
        why.append(f"diagnostic: conditions {','.join(v.conditions)} only")
    if v.strict <= 0:
        why.append("no strict decrease")
    if checks.get("falsify_counterexamples", 0):
        why.append(f"{checks['falsify_counterexamples']} counterexamples "
                   f"(max dV {checks['falsify_max_dV']:.3g})")
    if checks.get("containment_eig", 0.0) < 0:
        why.append(f"containment eig {checks['containment_eig']:.3g} < 0")
    if not checks.get("region_covers_level", False):
        why.append(f"not sealed: level {checks.get('level_sealed', float('nan')):.4g} "
                   f"<= rho {res.final.rho:.4g}")
    return "; ".join(why) if why else "passes the quick checks"


def _variant_row(res: VariantResult, v: Variant, checks: dict[str, Any]) -> dict:
    ok = [r for r in res.records if r.status == "optimal"]
    return {"variant": res.name, "init": v.init, "domains": v.domains, "products": v.products,
            "region_shape": v.region_shape, "objective": v.objective,
            "strict": v.strict, "impact": v.impact, "region": v.region, "scaled": v.scaled,
            "free_domain_multipliers": v.free_domain_multipliers,
            "sublevel": v.sublevel, "inner_radius": v.inner_radius,
            "ball_level": v.ball_level, "ball_domains": v.ball_domains,
            "conditions": "all" if _all_conditions(v) else ",".join(v.conditions),
            "init_status": res.init_status, "sdp_solves": len(res.records),
            "sdp_optimal": len(ok),
            "initial_trace_G": float(np.trace(res.initial.G)) if res.initial else np.nan,
            "final_trace_G": float(np.trace(res.final.G)) if res.final else np.nan,
            "rho": res.final.rho if res.final else np.nan, **checks,
            "statuses": _statuses(res), "reason": _reason(res, v, checks)}


def _v_table(cert: Certificate) -> pd.DataFrame:
    Vx = rescale(cert.V, cert.scale)
    rows = [dict(zip([f"e{j}" for j in range(8)], m, strict=True)) | {"coef": c}
            for m, c in zip(Vx.monomials, Vx.coeffs, strict=True) if c != 0.0]
    return pd.DataFrame(rows)


def _starts(cfg: LyapunovConfig, cert: Certificate, params: PusherBlock, region: Region,
            level: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` start states on the boundary layer of the certified set (issue 25): inside the
    region and, when it is sealed, below the sealed ``level``; most with ``V >= rho``."""
    return boundary_layer_states(rng, n, cert, params, region, level)


def _run_metrics(prefix: str, cert: Certificate, region: Region, checks: list,
                 trajs: list) -> dict[str, Any]:
    """Converged fraction, runs started with ``V >= rho`` and runs that left the region."""
    left = sum(bool((region.q(tr.x) > 1.0 + 1e-9).any()) for tr in trajs)
    return {f"{prefix}.started_outside_frac": started_outside_frac(checks, cert.rho),
            f"{prefix}.left_region_runs": int(left)}


def _simulate(cfg: LyapunovConfig, cert: Certificate, params: PusherBlock, region: Region,
              X0: np.ndarray) -> tuple[pd.DataFrame, dict[str, Any], np.ndarray]:
    """Event-driven runs from ``X0`` (and the time-stepping cross-check of the first ones)."""
    ctrl = Controller(cert.K, cert.b)
    rows, conv, finals, incomplete, checks, trajs = [], 0, [], 0, [], []
    for run_id, x0 in enumerate(progress(X0, "event-driven runs")):
        traj = simulate_events(x0, ctrl, params, cfg.verify.sim_t_end, dt_out=0.02,
                               max_norm=1e3)
        complete = traj.t[-1] >= cfg.verify.sim_t_end - 1e-9
        incomplete += not complete
        chk = check_run(cert, traj)
        checks.append(chk)
        trajs.append(traj)
        conv += chk.converged and complete     # a run cut short (event limit) does not count
        finals.append(traj.x[-1])
        for t, x, V, mode in zip(traj.t, traj.x, chk.V, traj.mode, strict=True):
            rows.append({"simulator": "events", "run": run_id, "t": t,
                         **{f"x{j}": x[j] for j in range(8)}, "V": V, "mode": mode})
    diffs = []
    for ev, x0 in zip(trajs[:cfg.verify.steps_runs], X0, strict=False):
        st = simulate_steps(x0, ctrl, params, cfg.verify.sim_t_end, dt=2e-4, dt_out=0.02)
        n = min(len(ev.t), len(st.t))
        diffs.append(float(np.max(np.abs(ev.x[:n, :3] - st.x[:n, :3]))))
    metrics = {"sim.runs": len(X0), "sim.converged_frac": conv / max(len(X0), 1),
               "sim.incomplete_runs": int(incomplete),
               **_run_metrics("sim", cert, region, checks, trajs),
               "steps_check.runs": len(diffs),
               "steps_check.max_position_diff_m": max(diffs) if diffs else 0.0}
    return pd.DataFrame(rows), metrics, np.array(finals)


def _conditions_table(cfg: LyapunovConfig, start: Certificate, params: PusherBlock,
                      opts: Options) -> pd.DataFrame:
    """Each SOS condition of the thesis formulation alone, with and without the mode-domain
    multipliers, as a feasibility program at the largest ``rho`` of the bisection."""
    rho = cfg.sos.rho_bounds[1]
    rows = []
    for c in opts.conditions:
        for dom in (True, False):
            o = Options(conditions=(c,), domains=dom)
            r = solve_step("feasibility", start.copy(rho=rho), params, o)
            rows.append({"condition": c, "domains": dom, "rho": rho,
                         "status": r.status, "time_s": r.time_s})
    return pd.DataFrame(rows)


def _thesis(cfg: LyapunovConfig, params: PusherBlock, rng: np.random.Generator,
            writer: ResultWriter) -> tuple[dict[str, Any], list, VariantResult]:
    """The formulation as written: the superposition residual of the guess (draws from
    ``rng``), the per-condition table, Algorithm 3 from the LQR guess and the single steps
    tried from the guess. Returns the metrics, the alternation records and the result."""
    v = cfg.thesis
    start = guess(cfg, params, v)
    metrics: dict[str, Any] = {
        "superposition_residual": superposition_residual(start.copy(rho=1.0), params, rng)}
    writer.table("conditions", _conditions_table(cfg, start, params, v))
    res = run_variant(v, start, params, cfg.sos)
    steps, formed, failed = thesis_steps(v.name, res.initial, start, params, v)
    metrics["initial_rho_feasible"] = int(res.initial is not None)
    metrics["steps_formed"], metrics["steps_failed"] = formed, failed
    metrics["thesis_formulation.status"] = res.init_status + "; steps from the guess: " \
        + ", ".join(f"{r.step}/{r.solver}: {r.status}" for r in steps)
    return metrics, res.records + steps, res


def _variants(cfg: LyapunovConfig, params: PusherBlock
              ) -> tuple[list, dict[str, tuple[VariantResult, Variant]]]:
    """Algorithm 3 for each "make it work" variant of the config, in order (no random
    draws). Returns the alternation records and the results by variant name."""
    records, results = [], {}
    for v in progress(cfg.variants, "variants"):
        with stage(f"variant/{v.name}"):
            res = run_variant(v, guess(cfg, params, v), params, cfg.sos)
            records += res.records
            results[v.name] = (res, v)
    return records, results


def _select(cfg: LyapunovConfig, params: PusherBlock,
            results: dict[str, tuple[VariantResult, Variant]],
            rng: np.random.Generator) -> tuple[list[dict], list[str]]:
    """The quick checks of every variant with a certificate (in ``results`` order, drawing
    from ``rng``): the rows of the diagnostic table and the names of the passing variants,
    largest ``trace G_O`` first."""
    rows, passing = [], []
    for name, (res, v) in results.items():
        with stage(f"quick_checks/{name}"):
            chk = {}
            if res.final is not None:
                # G_O backed off by the solvers' tolerance, as in the full checks (_verify)
                backed = res.final.copy(G=res.final.G * (1.0 - cfg.verify.G_backoff))
                chk = _quick_checks(backed, params, v, cfg.verify.variant_samples,
                                    cfg.verify.sample_radius, cfg.verify.tol, rng)
                passes = (chk["falsify_counterexamples"] == 0 and chk["containment_eig"] >= 0
                          and chk["region_covers_level"] and v.strict > 0
                          and _all_conditions(v))
                chk["passes_quick_checks"] = bool(passes)
                if passes:
                    passing.append(name)
            rows.append(_variant_row(res, v, chk))
    passing.sort(key=lambda n: -float(np.trace(results[n][0].final.G)))
    return rows, passing


def _stick_metrics(fal: list) -> dict[str, Any]:
    """The free-stick mode of the falsification (Eq. 6.25-6.26: no stick condition is
    imposed, it is to follow from the two slide conditions): ``falsification.free_stick_*``
    samples, counterexamples and largest dV."""
    st = [f for f in fal if f.mode == "free-stick"]
    if not st:
        return {}
    return {"falsification.free_stick_samples": int(st[0].samples),
            "falsification.free_stick_counterexamples": int(st[0].count),
            "falsification.free_stick_max_dV": float(st[0].max_dV)}


def _falsification(cfg: LyapunovConfig, cert: Certificate, v: Variant,
                   params: PusherBlock, region: Region, rng: np.random.Generator,
                   writer: ResultWriter) -> dict[str, Any]:
    """Every mode proven empty in the region by an SDP (``vacuous``: ``V < rho`` on it) or
    falsified by sampling (tables ``falsification`` and ``counterexamples``)."""
    r, level = _region(cert, v, cfg.verify.sample_radius)
    fr = (1.0,) if v.impact == "jump" else (0.1, 0.25, 0.5, 0.75, 1.0)
    fal = falsify(cert, params, cfg.verify.falsify_samples, rng, r, cfg.verify.tol,
                  fractions=fr, level=level, region=None if v.sublevel is not None else region)
    rows, vacuous = [], []
    for f in fal:
        upper, status = mode_upper_level(cert, region, params, f.mode)
        empty = bool(upper <= cert.rho * (1.0 + VACUOUS_RTOL))
        if empty:
            vacuous.append(f.mode)
        rows.append({"mode": f.mode, "samples": f.samples, "max_dV": f.max_dV,
                     "counterexamples": f.count, "sdp_max_V": upper, "sdp_status": status,
                     "vacuous": empty})
    writer.table("falsification", pd.DataFrame(rows))
    ce = [dict(zip(STATE, x, strict=True)) | {"mode": f.mode}
          for f in fal for x in f.counterexamples]
    writer.table("counterexamples", pd.DataFrame(ce, columns=[*STATE, "mode"]))
    nonempty = [f.samples for f in fal if f.mode not in vacuous]
    return {"falsification.samples": int(min(f.samples for f in fal)),
            "falsification.samples_total": int(sum(f.samples for f in fal)),
            "falsification.samples_min_nonempty_mode": int(min(nonempty)) if nonempty else 0,
            "falsification.vacuous_modes": vacuous,
            "falsification.max_dV": float(np.nanmax([f.max_dV for f in fal])),
            "falsification.counterexamples": int(sum(f.count for f in fal)),
            "falsification.modes": ",".join(FALSIFY_MODES),
            **_stick_metrics(fal)}


def _containment(cfg: LyapunovConfig, cert: Certificate, v: Variant, params: PusherBlock,
                 region: Region, rng: np.random.Generator) -> dict[str, Any]:
    """Containment of the sublevel set in the grasp set (eigenvalues, sampling from
    ``rng``), ``G_O``'s shape, and the region sealed twice (issue 25): the SDP level
    :func:`seal_level` on the physical states and the lowest ``V`` over
    ``verify.falsify_samples`` physical boundary points (:func:`seal_sampled`)."""
    lam, logdet = G_stats(cert.G)
    metrics: dict[str, Any] = {
        "containment.eig_margin": containment_eig(cert),
        "containment.sampled_max_xGx": containment_sampled(
            cert, rng, cfg.verify.containment_samples),
        "final.G_min_eig": lam, "final.logdet_G": logdet,
        "final.G_max_semi_axis": float(1.0 / np.sqrt(lam)) if lam > 0 else -1.0,
        "certificate.region": v.region if v.region is not None else -1.0,
        "certificate.region_shape": region.shape}
    sealed = _sealed_level(cert, v, params)
    metrics["certificate.level_in_region"] = sealed if np.isfinite(sealed) else -1.0
    metrics["certificate.sealed"] = bool(sealed > cert.rho)
    if v.region is None and v.sublevel is None:      # global conditions: nothing to leave
        level, status, sampled = float("inf"), "global", float("inf")
    else:
        level, status = seal_level(cert, region, params)
        sampled = seal_sampled(cert, region, params, rng, cfg.verify.falsify_samples)
    metrics.update({
        "final.level_sealed": level if np.isfinite(level) else -1.0,
        "sealing.sdp_status": status, "sealing.samples": cfg.verify.falsify_samples,
        "sealing.sampled_min_V": sampled if np.isfinite(sampled) else -1.0,
        "sealing.agree": bool(sampled >= level - 1e-6 * max(1.0, abs(level))),
        "final.region_sealed": bool(level > cert.rho and sampled > cert.rho)})
    return metrics


def _pybullet(cfg: LyapunovConfig, cert: Certificate, params: PusherBlock, region: Region,
              X0: np.ndarray) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Closed-loop pybullet runs from ``X0`` (every 20th sample kept). Returns the
    trajectory rows and the metrics."""
    from cwslib.lyapunov.pybullet_model import simulate_pybullet

    rows, conv, checks, trajs = [], 0, [], []
    for run_id, x0 in enumerate(progress(X0, "pybullet runs")):
        tr = simulate_pybullet(x0, Controller(cert.K, cert.b), params,
                               cfg.verify.sim_t_end, cfg.verify.pybullet_dt)
        chk = check_run(cert, tr)
        checks.append(chk)
        trajs.append(tr)
        conv += chk.converged
        for t, x, V in zip(tr.t[::20], tr.x[::20], chk.V[::20], strict=True):
            rows.append({"simulator": "pybullet", "run": run_id, "t": t,
                         **{f"x{j}": x[j] for j in range(8)}, "V": V, "mode": "pb"})
    metrics = {"pybullet.runs": len(X0), "pybullet.converged_frac": conv / max(len(X0), 1),
               **_run_metrics("pybullet", cert, region, checks, trajs)}
    return pd.DataFrame(rows), metrics


def _write_certificate(writer: ResultWriter, cfg: LyapunovConfig, cert: Certificate,
                       name: str, region: Region, level_sealed: float) -> None:
    """The final certificate as ``tables/certificate.json`` (``V`` itself in ``V.csv``), with
    its region ``{x : (x - center)^T Q (x - center) <= 1}`` and the sealed level."""
    Dinv = 1.0 / cert.scale
    (writer.tables_dir / "certificate.json").write_text(json.dumps({
        "rho": cert.rho, "G_O": cert.G.tolist(), "K": cert.K.tolist(), "b": cert.b.tolist(),
        "model": asdict(cfg.model), "scale": cert.scale.tolist(),
        "region": {"Q": region.Q.tolist(), "center": region.center.tolist(),
                   "shape": region.shape, "radius": region.radius,
                   "set": "{x : (x - center)^T Q (x - center) <= 1}, unscaled x"},
        "level_sealed": level_sealed,
        "variant": name, "V_in": "unscaled state x (tables/V.csv)",
        "note": f"the SOS programs use z = x * {Dinv.tolist()}"}, indent=2) + "\n")


#: The checks ``final.certified`` needs (issue 25), each a metric and its test.
def _certified(metrics: dict[str, Any], cfg: LyapunovConfig, passed: bool) -> dict[str, bool]:
    n = cfg.verify.falsify_samples
    return {
        "quick_checks": bool(passed),
        "falsification_clean": metrics["falsification.counterexamples"] == 0,
        "modes_sampled_or_vacuous": metrics["falsification.samples_min_nonempty_mode"] >= n
        and n >= MIN_SAMPLES,
        "region_sealed": bool(metrics["final.region_sealed"] and metrics["sealing.agree"]),
        "containment": metrics["containment.eig_margin"] >= 0,
        "sim_converged": metrics["sim.converged_frac"] == 1.0
        and metrics["sim.incomplete_runs"] == 0 and metrics["sim.runs"] >= MIN_RUNS,
        "pybullet_converged": metrics["pybullet.converged_frac"] == 1.0
        and metrics["pybullet.runs"] >= MIN_RUNS,
        "sim_started_outside": metrics["sim.started_outside_frac"] >= 0.5,
        "pybullet_started_outside": metrics["pybullet.started_outside_frac"] >= 0.5,
    }


def _verify(cfg: LyapunovConfig, params: PusherBlock, res: VariantResult, v: Variant,
            name: str, passed: bool, rng: np.random.Generator,
            writer: ResultWriter) -> dict[str, Any]:
    """The independent checks of the chosen certificate (``G_O`` backed off by the solvers'
    tolerance, documented): falsification with the modes' emptiness SDPs, containment and
    the seal, event-driven and pybullet runs from the boundary layer of the certified set,
    in that order of draws from ``rng``; writes their tables and the certificate.
    ``passed``: the variant passed the quick checks."""
    cert = res.final.copy(G=res.final.G * (1.0 - cfg.verify.G_backoff))
    region = _region_obj(cert, v, params, cfg.verify.sample_radius)
    metrics: dict[str, Any] = {"initial.rho": res.initial.rho,
                               "initial.trace_G": float(np.trace(res.initial.G)),
                               "final.trace_G": float(np.trace(cert.G)), "final.rho": cert.rho}
    with stage("falsification"):
        metrics.update(_falsification(cfg, cert, v, params, region, rng, writer))
    with stage("containment"):
        metrics.update(_containment(cfg, cert, v, params, region, rng))
    with stage("second_opinion"):   # V, rho, K fixed: do the multipliers exist for SCS too?
        metrics["certificate.recheck_scs"] = solve_step("feasibility", cert, params, v,
                                                        solver="SCS").status
    level = metrics["final.level_sealed"]
    level = level if metrics["final.region_sealed"] else cert.rho
    metrics["sim.start_level"] = float(level)
    with stage("simulation"):
        X0 = _starts(cfg, cert, params, region, level, cfg.verify.sim_runs, rng)
        traj, sim_m, finals = _simulate(cfg, cert, params, region, X0)
        metrics.update(sim_m)
    with stage("pybullet"):
        X0 = _starts(cfg, cert, params, region, level, cfg.verify.pybullet_runs, rng)
        pb_traj, pb_m = _pybullet(cfg, cert, params, region, X0)
        metrics.update(pb_m)
        traj = pd.concat([traj, pb_traj], ignore_index=True)
    writer.table("trajectories", traj, compress=True)   # 400 runs: 8 MB as plain text
    writer.table("finals", pd.DataFrame(finals.reshape(-1, 8), columns=list(STATE)))
    writer.table("V", _v_table(cert))
    _write_certificate(writer, cfg, cert, name, region, metrics["final.level_sealed"])
    checks = _certified(metrics, cfg, passed)
    metrics["final.checks_failed"] = [k for k, ok in checks.items() if not ok]
    metrics["final.certified"] = bool(all(checks.values()))
    metrics["final.trace_gain"] = metrics["final.trace_G"] / max(metrics["initial.trace_G"],
                                                                   1e-12)
    return metrics


def run(cfg: LyapunovConfig, writer: ResultWriter) -> dict:
    """The thesis formulation, the variants, the checks, tables and figures.

    One generator ``default_rng(cfg.seed)`` is passed along; its draws come in this order:
    the thesis superposition residual, the quick checks of each variant, then, per verified
    variant, its falsification, containment, event-driven and pybullet runs.
    """
    rng = np.random.default_rng(cfg.seed)
    params = cfg.model
    with stage("thesis"):
        metrics, records, thesis_res = _thesis(cfg, params, rng, writer)
    var_records, var_results = _variants(cfg, params)
    records += var_records
    results = {cfg.thesis.name: (thesis_res, cfg.thesis)} | var_results
    rows, passing = _select(cfg, params, results, rng)
    writer.table("variants", pd.DataFrame(rows))
    writer.table("alternation", pd.DataFrame([asdict(r) for r in records]))
    # the passing variants get the full checks, largest trace G_O first, until one survives
    # all of them (the final certificate); none passes the quick checks: the first of
    # verify.fallback_variants (fixed in the config) with a certificate, for the record
    tried: list[dict[str, Any]] = []
    final: dict[str, Any] | None = None
    for name in passing:
        res, v = results[name]
        m = _verify(cfg, params, res, v, name, True, rng, writer)
        tried.append({"variant": name, "trace_G": m["final.trace_G"], "rho": m["final.rho"],
                      "certified": m["final.certified"],
                      "checks_failed": ",".join(m["final.checks_failed"])})
        final = m | {"final.variant": name}
        if m["final.certified"]:
            break
    if final is not None and not final["final.certified"] and len(tried) > 1:
        name = passing[0]     # none survives: report the first (its tables written last)
        res, v = results[name]
        final = _verify(cfg, params, res, v, name, True, rng, writer) | {"final.variant": name}
    if final is None:
        name = next((n for n in cfg.verify.fallback_variants
                     if n in results and results[n][0].final is not None), None)
        if name is None:  # nothing to verify: fail rather than write a result without checks
            with stage("verify"):
                raise RuntimeError("no variant passed and none of verify.fallback_variants "
                                   f"({cfg.verify.fallback_variants}) has a certificate")
        res, v = results[name]
        final = _verify(cfg, params, res, v, name, False, rng, writer) | {"final.variant": name}
        tried.append({"variant": name, "trace_G": final["final.trace_G"],
                      "rho": final["final.rho"], "certified": final["final.certified"],
                      "checks_failed": ",".join(final["final.checks_failed"])})
    writer.table("verified", pd.DataFrame(tried))
    metrics.update(final)
    metrics["verify.tried"] = [t["variant"] for t in tried]
    with stage("figures"):
        from experiments.plots.lyapunov import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/lyapunov", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "lyapunov")


if __name__ == "__main__":
    launch(main)
