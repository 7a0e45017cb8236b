"""Section 5.3 pipeline: force-closure grasp synthesis and optimization by sequential SDP.

``python -m experiments.grasp`` writes ``results/grasp/``: the 2 x 4 synthesis grid
(sphere, ellipsoid, cylinder band, polyhedron x linearized / second-order cones, Fig. 5-8),
the 3-contact sphere alternation (Algorithm 1, Fig. 5-14 to 5-16; case
``sphere_lin_thesis`` with the thesis' step 2 as written, cold-started, beside this
workspace's ``sphere_lin``) and the diamond binary search (Algorithm 2, Fig. 5-18 to
5-20), each with the per-iteration contact tables
``<case>_contacts.csv`` (``iteration``, the common per-contact columns of
:func:`cwslib.contact_sets.contacts_table_rows`, ``sos_eps,exact_eps``; ``num_edges`` empty
for second-order cones), ``iterations.csv`` (one row per iteration of
each optimization), ``meshes.csv.gz`` (the objects' surfaces, for drawing) and the
scalability points of the Hydra multirun sweeps of :mod:`experiments.grasp_scaling`
collected into ``scaling.csv`` (Fig. 5-9 to 5-11). Figures: :mod:`experiments.plots.grasp`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import hydra
import numpy as np
import pandas as pd
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig

from cwslib.contact_sets import contacts_table_rows
from cwslib.contacts import Contact
from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.best_grasp import best_sphere_grasp, even_sphere_grasp, sphere_grasp
from cwslib.grasp.bisection import binary_search
from cwslib.grasp.certificate_bmi import build_certificate_bmi
from cwslib.grasp.examples import (
    CYLINDER_Q_W,
    ELLIPSOID_Q_W,
    POLYHEDRON_Q_W,
    SPHERE_Q_W,
    diamond_polyhedron,
)
from cwslib.grasp.mesh import surface_mesh
from cwslib.grasp.quadrics import Cylinder, Ellipsoid, Sphere
from cwslib.grasp.quality import soc_epsilon_exact
from cwslib.grasp.records import IterationRecord, OptimizationResult, facets_of, pairwise_angles
from cwslib.grasp.sos_bound import exact_epsilon, grasp_epsilon_sos, whitening
from cwslib.grasp.synthesis import SynthesisResult, synthesize_force_closure
from experiments.app import launch, run_app
from experiments.config import Check, at_least, positive
from experiments.grasp_scaling_metrics import (
    ScalingCollectConfig,
    collect_scaling,
    scaling_metrics,
)
from experiments.grasp_seeds_metrics import SeedsConfig, collect_seeds, seeds_metrics
from experiments.io import ResultWriter, progress, stage
from experiments.parallel import Task, run_cases

__all__ = ["GraspConfig", "run", "THESIS_STEP2", "bmi_only_history", "facet_metrics",
           "soc_exact_rows", "soc_exact_metrics", "diamond_alternation_metrics"]


@dataclass
class SynthesisConfig:
    """The 2 x 4 force-closure grid (thesis code parameters)."""

    num_contacts: int = 3
    num_edges: int = 4
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])

    def checks(self) -> list[Check]:
        return at_least(self, 2, "num_contacts") + at_least(self, 3, "num_edges")


@dataclass
class OptimizationConfig:
    """Iteration limits of Algorithm 1 (sphere, both cone models) and Algorithm 2 (diamond)."""

    alternation_iterations: int = 10
    soc_alternation_iterations: int = 4
    soc_time_limit_s: float = 120.0
    #: step-2 settings of the second-order-cone case (``bilinear_alternation``'s
    #: ``trust_radius``, ``objective_weight``, ``stall_iterations``, ``rtol``, ``l0_refreshes``,
    #: ``recertify``);
    #: the linearized cases keep that function's defaults
    soc_trust_radius: float = 0.3
    soc_objective_weight: float = 20.0
    soc_stall_iterations: int = 6
    soc_rtol: float = 1e-3
    soc_l0_refreshes: int = 3
    soc_recertify: bool = False
    binary_search_steps: int = 8
    #: start of the linearized sphere case ``sphere_lin``: ``fc`` (a non-degenerate
    #: force-closure grasp, :func:`sphere_fc_start`) or ``degenerate`` (the synthesized one)
    sphere_start: str = "fc"
    #: also run the other start (case ``sphere_lin_<other>``) and the thesis' step 2 without
    #: the ``eps >= eps_k`` modification (case ``sphere_lin_feasibility``)
    extra_sphere_cases: bool = True
    #: also run the thesis' step 2 literally (case ``sphere_lin_thesis``): ``eps`` fixed at
    #: ``eps_k``, any feasible grasp accepted, and Algorithm 4 cold-started (the trace
    #: heuristic, not the incumbent: warm-started, a feasibility BMI returns its start point)
    thesis_step2_case: bool = True
    #: Algorithm 2 on the diamond: ``joint`` (multipliers and contacts together) or ``reduced``
    binary_search_variant: str = "joint"
    joint_multipliers: str = "scaled_diagonal"
    #: Algorithm 2's BMIs start at the incumbent grasp (``binary_search(warm_start=)``)
    binary_search_warm_start: bool = False
    #: upper end ``upper_factor`` x the incumbent's eps, re-opened after every accepted level
    #: when ``binary_search_regrow_upper`` (a certified ascent in steps of that factor)
    binary_search_upper_factor: float = 2.0
    binary_search_regrow_upper: bool = False
    #: stop when the bracket is narrower than this (relative)
    binary_search_rtol: float = 0.02
    #: facet search of Algorithm 2 (``binary_search(facet_candidates=)``): when a level's BMI
    #: fails, up to this many grasps with one contact moved to an adjacent facet; 0 = off
    binary_search_facet_candidates: int = 0
    #: Nelder-Mead starts of the independent best-grasp search (``sphere_lin.eps_even_optimum``)
    best_grasp_starts: int = 2
    #: Algorithm 1 on the diamond from Algorithm 2's start (case ``polyhedron_alternation``,
    #: the thesis' step 2 as written, :data:`THESIS_STEP2`; Sec. 5.3.4's comparison of the
    #: two algorithms); 0 = not run
    diamond_alternation_iterations: int = 0
    #: its safety stop (``bilinear_alternation(time_limit_s=)``), checked between iterations
    diamond_alternation_time_limit_s: float = 600.0
    #: worker processes of the independent optimizations (:func:`run_cases`); 1 = in this
    #: process. Each worker's BLAS runs single-threaded (joblib's loky limits it)
    n_jobs: int = 2

    def checks(self) -> list[Check]:
        return [*at_least(self, 1, "alternation_iterations"),
                ("sphere_start", lambda: self.sphere_start in ("fc", "degenerate"),
                 f"fc or degenerate, got {self.sphere_start}"),
                ("binary_search_variant", lambda: self.binary_search_variant in
                 ("joint", "reduced"), f"joint or reduced, got {self.binary_search_variant}"),
                ("joint_multipliers", lambda: self.joint_multipliers in
                 ("scaled", "scaled_diagonal", "full"), f"got {self.joint_multipliers}"),
                ("soc_alternation_iterations", lambda: self.soc_alternation_iterations >= 0,
                 "must be >= 0 (0 skips Fig. 5-17)"),
                *positive(self, "soc_time_limit_s"),
                *positive(self, "soc_trust_radius"), *positive(self, "soc_objective_weight"),
                *positive(self, "soc_rtol"), *at_least(self, 1, "soc_stall_iterations"),
                ("soc_l0_refreshes", lambda: self.soc_l0_refreshes >= 0,
                 f"must be >= 0, got {self.soc_l0_refreshes}"),
                ("binary_search_upper_factor", lambda: self.binary_search_upper_factor > 1.0,
                 f"must be > 1, got {self.binary_search_upper_factor}"),
                *positive(self, "binary_search_rtol"),
                ("binary_search_facet_candidates",
                 lambda: self.binary_search_facet_candidates >= 0,
                 f"must be >= 0, got {self.binary_search_facet_candidates}"),
                *at_least(self, 1, "binary_search_steps"),
                ("diamond_alternation_iterations",
                 lambda: self.diamond_alternation_iterations >= 0,
                 f"must be >= 0, got {self.diamond_alternation_iterations}"),
                *positive(self, "diamond_alternation_time_limit_s"),
                *at_least(self, 1, "n_jobs")]


@dataclass
class GraspConfig:
    """Section-5.3 pipeline configuration (``conf/grasp/config.yaml``)."""

    out_dir: str = "results/grasp"
    synthesis: SynthesisConfig = field(default_factory=SynthesisConfig)
    optimization: OptimizationConfig = field(default_factory=OptimizationConfig)
    scaling: ScalingCollectConfig = field(default_factory=ScalingCollectConfig)
    seeds: SeedsConfig = field(default_factory=SeedsConfig)


ConfigStore.instance().store(name="grasp_schema", node=GraspConfig)


def geometries() -> dict[str, tuple[object, float, np.ndarray]]:
    """The four geometries of Sec. 5.3.3 with their friction and ``Q_w`` (thesis code:
    cylinder mu = 2; every exact epsilon of the pipeline uses the geometry's ``Q_w`` and
    torques about the object's centre, the origin)."""
    return {
        "sphere": (Sphere(np.zeros(3), 0.04), 1.0, SPHERE_Q_W),
        "ellipsoid": (Ellipsoid(np.zeros(3), [0.1, 0.03, 0.02]), 1.0, ELLIPSOID_Q_W),
        "cylinder": (Cylinder(np.zeros(3), 0.04, 0.1, band=(-0.03, 0.03)), 2.0, CYLINDER_Q_W),
        "polyhedron": (diamond_polyhedron(), 1.0, POLYHEDRON_Q_W),
    }


def grasp_rows(contacts: list[Contact], iteration: int, sos_eps: float,
               exact_eps: float) -> list[dict]:
    """Rows of the public per-iteration contact table: ``iteration``, the common per-contact
    columns (:func:`cwslib.contact_sets.contacts_table_rows`), ``sos_eps, exact_eps``."""
    return contacts_table_rows(contacts, iteration=iteration,
                               extra={"sos_eps": sos_eps, "exact_eps": exact_eps})


def history_rows(res: OptimizationResult) -> list[dict]:
    """:func:`grasp_rows` of the initial grasp and of every accepted iteration of Algorithm 1
    or 2 (``exact_eps`` the bracket's lower end for second-order cones)."""
    return [row for h in res.history if h.iteration == 0 or h.accepted
            for row in grasp_rows(h.contacts, h.iteration, h.eps_sos, h.eps_exact)]


ITERATION_COLUMNS = ("case", "iteration", "accepted", "sos_eps", "exact_eps",
                     "exact_eps_upper", "trial_eps", "bmi_status", "num_sdp", "time_s", "note")
"""Columns of ``iterations.csv``."""


def iteration_rows(case: str, res: OptimizationResult) -> list[dict]:
    """One row per iteration of Algorithm 1 or 2 (rejected iterations included)."""
    return [{"case": case, "iteration": h.iteration, "accepted": h.accepted,
             "sos_eps": h.eps_sos, "exact_eps": h.eps_exact,
             "exact_eps_upper": h.eps_exact_upper, "trial_eps": h.trial_eps,
             "bmi_status": h.bmi_status, "num_sdp": h.num_sdp, "time_s": h.time_s,
             "note": h.note} for h in res.history]


def mesh_rows(name: str, geometry: object) -> list[dict]:
    """Triangles of an object's surface (``meshes.csv.gz``)."""
    V, T = surface_mesh(geometry)
    return [{"object": name, "triangle": k, **{f"{a}{j}": V[t[j]][i] for j in range(3)
                                               for i, a in enumerate("xyz")}}
            for k, t in enumerate(T)]


def alternation_metrics(prefix: str, res: OptimizationResult, centre: np.ndarray) -> dict:
    hist = [h for h in res.history if h.accepted]
    exact = np.array([h.eps_exact for h in hist])
    sos = np.array([h.eps_sos for h in hist])
    upper = np.array([h.eps_exact_upper for h in hist])
    angles0 = pairwise_angles(hist[0].contacts, centre)
    angles = pairwise_angles(hist[-1].contacts, centre)
    return {
        f"{prefix}.eps_initial": float(exact[0]), f"{prefix}.eps_final": float(exact[-1]),
        f"{prefix}.eps_ratio": float(exact[-1] / exact[0]),
        f"{prefix}.sos_initial": float(sos[0]), f"{prefix}.sos_final": float(sos[-1]),
        f"{prefix}.sos_gap_rel_max": float(np.max((upper - sos) / upper)),
        f"{prefix}.sos_excess_rel_max": float(np.max((sos - upper) / upper)),
        f"{prefix}.contact_angle_spread_initial_deg": float(np.max(np.abs(angles0 - 120.0))),
        f"{prefix}.contact_angle_spread_deg": float(np.max(np.abs(angles - 120.0))),
        f"{prefix}.eps_monotone": bool(np.all(np.diff(exact) >= -1e-9)
                                       and np.all(np.diff(sos) >= -1e-9)),
        f"{prefix}.iterations": len(res.history) - 1,
        f"{prefix}.accepted_iterations": len(hist) - 1,
        f"{prefix}.l0_refreshes": sum("l0 refreshed" in (h.note or "") for h in res.history),
        f"{prefix}.num_sdp": int(res.num_sdp),
        f"{prefix}.wall_time_s": float(res.solve_time_s),
        f"{prefix}.sos_above_lower_rel_max": float(np.max((sos - exact) / np.abs(exact))),
        **timing_metrics(prefix, res),
    }


def soc_exact_rows(res: OptimizationResult, sphere: Sphere) -> list[dict]:
    """Per accepted iteration of a second-order-cone alternation: the SOS bound, the
    linearization bracket (``exact_eps``, ``exact_eps_upper``) and the exact metric of
    Eq. (5.38) from its support function (:func:`cwslib.grasp.quality.soc_epsilon_exact`)."""
    rows = []
    for h in res.history:
        if h.iteration == 0 or h.accepted:
            ex = soc_epsilon_exact(h.contacts, SPHERE_Q_W, reference_point=sphere)
            rows.append({"iteration": h.iteration, "sos_eps": h.eps_sos,
                         "exact_eps": h.eps_exact, "exact_eps_upper": h.eps_exact_upper,
                         "exact_soc_eps": ex.epsilon})
    return rows


def soc_exact_metrics(prefix: str, rows: list[dict], even_exact: float) -> dict:
    """The second-order-cone SOS bound against the exact metric (:func:`soc_exact_rows`):
    ``sos_excess_exact_rel_max`` (largest ``(sos - exact) / exact``), ``sos_gap_exact_rel_max``,
    ``exact_outside_bracket_rel_max`` (how far the exact value leaves the linearization
    bracket, relative; <= 0 inside), ``eps_final_exact`` and ``eps_even_optimum_exact``."""
    df = pd.DataFrame(rows)
    ex, sos = df["exact_soc_eps"].to_numpy(), df["sos_eps"].to_numpy()
    out = np.maximum(df["exact_eps"] - ex, ex - df["exact_eps_upper"]).to_numpy() / ex
    return {f"{prefix}.sos_excess_exact_rel_max": float(np.max((sos - ex) / ex)),
            f"{prefix}.sos_gap_exact_rel_max": float(np.max((ex - sos) / ex)),
            f"{prefix}.exact_outside_bracket_rel_max": float(np.max(out)),
            f"{prefix}.eps_final_exact": float(ex[-1]),
            f"{prefix}.eps_even_optimum_exact": float(even_exact)}


def diamond_alternation_metrics(res: OptimizationResult, binary: OptimizationResult) -> dict:
    """Algorithm 1 on the diamond (case ``polyhedron_alternation``) against Algorithm 2 from
    the same start: its exact epsilon and ``polyhedron.binary_over_alternation``, the final
    exact eps of Algorithm 2 without the facet move (:func:`bmi_only_history`) over the
    alternation's."""
    hist = [h for h in res.history if h.iteration == 0 or h.accepted]
    p = "polyhedron_alternation"
    return {f"{p}.eps_initial": float(hist[0].eps_exact),
            f"{p}.eps_final": float(hist[-1].eps_exact),
            f"{p}.eps_ratio": float(hist[-1].eps_exact / hist[0].eps_exact),
            f"{p}.sos_final": float(hist[-1].eps_sos),
            f"{p}.iterations": len(res.history) - 1,
            f"{p}.accepted_iterations": len(hist) - 1,
            f"{p}.num_sdp": int(res.num_sdp), f"{p}.wall_time_s": float(res.solve_time_s),
            "polyhedron.binary_over_alternation": float(
                bmi_only_history(binary)[-1].eps_exact / hist[-1].eps_exact)}


def timing_metrics(prefix: str, res: OptimizationResult) -> dict:
    """``<case>.time_per_sdp_s`` (build + canonicalize + solve over the SDPs solved) and its
    split: ``build_``, ``canonicalize_`` (cvxpy, with unpacking), ``solve_`` (wall of the
    solves) and ``solver_`` (Clarabel's own) ``time_per_sdp_s``."""
    return {f"{prefix}.{k}": float(v) for k, v in res.timings.per_sdp().items()}


def sphere_fc_start(sphere: Sphere, mu: float, num_edges: int | None) -> list[Contact]:
    """A non-degenerate force-closure start for Algorithm 1 on the sphere: contacts at
    azimuths 0, 100, 215 deg and elevations 0, 25, -20 deg (pairwise 95-140 deg apart), cones
    twisted 0.3, 0.1, 0.5 rad about their normals."""
    deg = np.radians
    return sphere_grasp(sphere, [(0.0, 0.0, 0.3), (deg(100), deg(25), 0.1),
                                 (deg(215), deg(-20), 0.5)], mu, num_edges)


def synthesize_case(cfg: SynthesisConfig, name: str, cone: str,
                    seeds: list[int] | None = None) -> SynthesisResult:
    """Force-closure synthesis on geometry ``name`` (of :func:`geometries`) with linearized
    (``cone="lin"``) or second-order (``"soc"``) cones: 4 contacts on the polyhedron,
    ``cfg.num_contacts`` elsewhere, the randomizations ``seeds`` (default ``cfg.seeds``)."""
    geom, mu, Q_w = geometries()[name]
    return synthesize_force_closure(geom, cfg.num_contacts if name != "polyhedron" else 4, mu,
                                    cfg.num_edges if cone == "lin" else None, Q_w=Q_w,
                                    seeds=tuple(cfg.seeds if seeds is None else seeds))


def synthesis_grid(cfg: SynthesisConfig, writer: ResultWriter,
                   metrics: dict) -> dict[str, list[Contact]]:
    """The 2 x 4 force-closure grid (Fig. 5-8): metrics, contact tables and meshes; returns
    the grasps found, by ``<object>_<lin|soc>``."""
    found: dict[str, list[Contact]] = {}
    meshes = []
    for name, (geom, _, _) in progress(geometries().items(), "grasp synthesis"):
        meshes += mesh_rows(name, geom)
        for cone in ("lin", "soc"):
            with stage(f"synthesis/{name}/{cone}"):
                res = synthesize_case(cfg, name, cone)
            key = f"force_closure.{name}.{cone}"
            metrics[f"{key}.found"] = bool(res.success)
            metrics[f"{key}.num_sdp"] = res.num_sdp
            metrics[f"{key}.time_s"] = float(res.solve_time_s)
            eps = res.verification.epsilon if res.verification is not None else 0.0
            metrics[f"{key}.epsilon"] = float(eps)
            if res.verification is not None:
                metrics[f"{key}.surface_error_m"] = float(res.verification.max_distance)
            if res.success:
                found[f"{name}_{cone}"] = res.contacts
                writer.table(f"force_closure_{name}_{cone}_contacts",
                             pd.DataFrame(grasp_rows(res.contacts, 0, np.nan, eps)))
    writer.table("meshes", pd.DataFrame(meshes), compress=True)  # 0.76 MB as plain CSV
    metrics["force_closure.found_count"] = sum(
        bool(v) for k, v in metrics.items() if k.endswith(".found"))
    return found


def bmi_only_history(res: OptimizationResult) -> list[IterationRecord]:
    """The accepted iterations of Algorithm 2 as the thesis runs it: the initial grasp and
    the levels the BMI accepted before the first facet move of this workspace's facet search
    (``bmi_status == "facet_move"``; every accepted level when there is none). Past a facet
    move, the incumbent is one Algorithm 2 alone would not have reached."""
    out = []
    for h in res.history:
        if h.bmi_status == "facet_move":
            break
        if h.iteration == 0 or h.accepted:
            out.append(h)
    return out


def facet_metrics(diamond: object, res: OptimizationResult) -> dict:
    """Facet changes and epsilon gain of Algorithm 2 without the facet move
    (:func:`bmi_only_history`): ``polyhedron.facets_changed_by_bmi`` (contacts whose facet
    differs between the start and the last such level), ``polyhedron.eps_ratio_by_bmi``
    (its exact epsilon over the start's) and ``polyhedron.contact_resultant_by_bmi`` (its
    :func:`contact_resultant` over the start's)."""
    hist = bmi_only_history(res)
    first, last = hist[0].contacts, hist[-1].contacts
    f0, f1 = facets_of(diamond, first), facets_of(diamond, last)
    return {"polyhedron.facets_changed_by_bmi": int(sum(a != b for a, b in zip(f0, f1,
                                                                             strict=True))),
            "polyhedron.eps_ratio_by_bmi": float(hist[-1].eps_exact / hist[0].eps_exact),
            "polyhedron.contact_resultant_by_bmi": float(contact_resultant(last)
                                                         / contact_resultant(first))}


def binary_search_metrics(diamond: object, res: OptimizationResult) -> dict:
    hist = [h for h in res.history if h.accepted]
    f0, f1 = facets_of(diamond, hist[0].contacts), facets_of(diamond, hist[-1].contacts)
    exact = np.array([h.eps_exact for h in hist])
    sos = np.array([h.eps_sos for h in hist])
    return {
        "polyhedron.eps_initial": float(exact[0]),
        "polyhedron.eps_final": float(exact[-1]),
        "polyhedron.eps_ratio": float(exact[-1] / exact[0]),
        "polyhedron.sos_initial": float(sos[0]), "polyhedron.sos_final": float(sos[-1]),
        "polyhedron.sos_gap_rel_max": float(np.max((exact - sos) / exact)),
        "polyhedron.facets_changed": int(sum(a != b for a, b in zip(f0, f1, strict=True))),
        "polyhedron.eps_monotone": bool(np.all(np.diff(exact) >= -1e-9)),
        "polyhedron.steps": len(res.history) - 1,
        "polyhedron.accepted_steps": len(hist) - 1,
        "polyhedron.num_sdp": int(res.num_sdp),
        "polyhedron.wall_time_s": float(res.solve_time_s),
        "polyhedron.algorithm": res.variant,
        "polyhedron.levels_tried": int(res.levels_tried),
        "polyhedron.levels_converged": int(res.levels_converged),
        "polyhedron.facet_moves": int(res.facet_moves),
        "polyhedron.contact_resultant_final_over_initial": float(
            contact_resultant(hist[-1].contacts) / contact_resultant(hist[0].contacts)),
        **facet_metrics(diamond, res),
        **timing_metrics("polyhedron", res),
    }


def contact_resultant(contacts: list[Contact], centre: np.ndarray | None = None) -> float:
    """Length of the mean unit vector from ``centre`` to the contacts (0 when evenly spread,
    1 when all in one direction; Fig. 5-19)."""
    c = np.zeros(3) if centre is None else np.asarray(centre, float)
    U = np.array([(k.position - c) / np.linalg.norm(k.position - c) for k in contacts])
    return float(np.linalg.norm(U.mean(axis=0)))


def psd_ratio_joint_over_alternation(diamond: object, contacts: list[Contact],
                                     multipliers: str) -> dict:
    """Largest lifted PSD block (Eq. A.21) of the joint Algorithm-2 BMI over that of the
    alternation's contact step (step 2 of Algorithm 1), both built on the diamond's start."""
    cert = grasp_epsilon_sos(contacts, POLYHEDRON_Q_W, reference_point=diamond, l0="one")
    Qh = whitening(POLYHEDRON_Q_W)
    alt, _, _ = build_certificate_bmi(diamond, contacts, Qh, cert, eps_floor=cert.eps)
    joint, _, _ = build_certificate_bmi(diamond, contacts, Qh, cert, eps=cert.eps,
                                        free_l0=True, multipliers=multipliers)
    a, j = max(alt.psd_block_sizes), max(joint.psd_block_sizes)
    return {"polyhedron.max_psd_alternation": int(a), "polyhedron.max_psd_joint": int(j),
            "polyhedron.max_psd_joint_over_alternation": float(j / a)}


def sphere_cases(cfg: OptimizationConfig, found: dict[str, list[Contact]],
                  sphere: Sphere) -> list[tuple[str, list[Contact], dict]]:
    """``(case, start, keyword arguments of bilinear_alternation)`` of Algorithm 1 on the
    sphere."""
    starts = {"fc": sphere_fc_start(sphere, 1.0, 4)}
    if "sphere_lin" in found:
        starts["degenerate"] = found["sphere_lin"]
    cases = []
    lin = {"max_iterations": cfg.alternation_iterations}
    if cfg.sphere_start in starts:
        cases.append(("sphere_lin", starts[cfg.sphere_start], lin))
    if cfg.extra_sphere_cases:
        for name, start in starts.items():
            if name != cfg.sphere_start:
                cases.append((f"sphere_lin_{name}", start, lin))
        cases.append(("sphere_lin_feasibility", starts["fc"], {**lin, "step2": "feasibility"}))
    if cfg.thesis_step2_case:
        cases.append(("sphere_lin_thesis", starts["fc"], {**lin, **THESIS_STEP2}))
    if "sphere_soc" in found and cfg.soc_alternation_iterations > 0:
        cases.append(("sphere_soc", found["sphere_soc"], {
            "max_iterations": cfg.soc_alternation_iterations,
            "time_limit_s": cfg.soc_time_limit_s, "trust_radius": cfg.soc_trust_radius,
            "objective_weight": cfg.soc_objective_weight,
            "stall_iterations": cfg.soc_stall_iterations, "rtol": cfg.soc_rtol,
            "l0_refreshes": cfg.soc_l0_refreshes, "recertify": cfg.soc_recertify}))
    return cases


#: ``bilinear_alternation`` keywords of the thesis' step 2 as written (Algorithm 1): ``eps``
#: fixed, a feasible grasp, Algorithm 4 from the trace heuristic (cold start)
THESIS_STEP2 = {"step2": "feasibility", "warm_start": False}


def optimum_metrics(cfg: OptimizationConfig, sphere: Sphere) -> dict:
    """The best 3-contact sphere grasps, computed outside the SOS machinery
    (:func:`cwslib.grasp.best_grasp.best_sphere_grasp` for linearized cones; the evenly spaced
    equator grasp's bracket lower end for second-order cones, each evaluation of which costs
    seconds)."""
    best = best_sphere_grasp(sphere, 3, 1.0, 4, SPHERE_Q_W, starts=cfg.best_grasp_starts)
    soc_lo, _ = exact_epsilon(even_sphere_grasp(sphere, 3, 1.0, None), SPHERE_Q_W, sphere)
    return {"sphere_lin.eps_even_optimum": best.eps, "sphere_lin.eps_even_grasp": best.eps_even,
            "sphere_lin.eps_optimum_evaluations": best.evaluations,
            "sphere_soc.eps_even_optimum": float(soc_lo)}


def diamond_rows(diamond: object, res: OptimizationResult) -> list[dict]:
    """:func:`history_rows` with the ``facet`` index of each contact."""
    rows = []
    for h in res.history:
        if h.iteration == 0 or h.accepted:
            facets = facets_of(diamond, h.contacts)
            for row in grasp_rows(h.contacts, h.iteration, h.eps_sos, h.eps_exact):
                rows.append({**row, "facet": facets[int(row["contact"])]})
    return rows


def diamond_binary_search(cfg: OptimizationConfig, start: list[Contact]) -> OptimizationResult:
    """Algorithm 2 on the diamond (Fig. 5-18 to 5-20) from ``start`` with the configured
    variant, multipliers, levels and facet move."""
    return binary_search(geometries()["polyhedron"][0], start, POLYHEDRON_Q_W,
                         max_steps=cfg.binary_search_steps, variant=cfg.binary_search_variant,
                         multipliers=cfg.joint_multipliers,
                         warm_start=cfg.binary_search_warm_start,
                         upper_factor=cfg.binary_search_upper_factor,
                         regrow_upper=cfg.binary_search_regrow_upper,
                         rtol=cfg.binary_search_rtol,
                         facet_candidates=cfg.binary_search_facet_candidates)


#: The optimizations in the order they are handed to the workers: longest first (the
#: full-profile wall times of the committed run), so two workers finish close together.
LONGEST_FIRST = ("sphere_soc", "polyhedron_alternation", "sphere_lin_degenerate", "polyhedron",
                 "sphere_lin_thesis", "sphere_lin", "sphere_lin_feasibility", "optimum",
                 "polyhedron_psd")


def _sphere_soc_case(sphere: Sphere, start: list[Contact], kwargs: dict) -> tuple:
    """Algorithm 1 with second-order cones and the exact metric of its accepted grasps:
    ``(result, soc_exact_rows, exact eps of the evenly spaced grasp)``."""
    res = bilinear_alternation(sphere, start, SPHERE_Q_W, **kwargs)
    even = soc_epsilon_exact(even_sphere_grasp(sphere, 3, 1.0, None), SPHERE_Q_W,
                             reference_point=sphere).epsilon
    return res, soc_exact_rows(res, sphere), even


def optimizations(cfg: OptimizationConfig, found: dict[str, list[Contact]],
                  writer: ResultWriter, metrics: dict) -> None:
    """Algorithm 1 on the sphere (both cone models, Fig. 5-14 to 5-17) and Algorithm 2 on
    the diamond (Fig. 5-18 to 5-20), independent of each other and run on ``cfg.n_jobs``
    processes (:func:`experiments.parallel.run_cases`): contact tables, metrics and
    ``iterations.csv``."""
    sphere = geometries()["sphere"][0]
    diamond = geometries()["polyhedron"][0]
    tasks: dict[str, Task] = {
        "optimum": (optimum_metrics, (cfg, sphere), {})}
    for case, start, kwargs in sphere_cases(cfg, found, sphere):
        tasks[case] = ((_sphere_soc_case, (sphere, start, kwargs), {}) if case == "sphere_soc"
                       else (bilinear_alternation, (sphere, start, SPHERE_Q_W), kwargs))
    if "polyhedron_lin" in found:
        start = found["polyhedron_lin"]
        tasks["polyhedron"] = (diamond_binary_search, (cfg, start), {})
        tasks["polyhedron_psd"] = (psd_ratio_joint_over_alternation,
                                   (diamond, start, cfg.joint_multipliers), {})
        if cfg.diamond_alternation_iterations > 0:
            limits = {"max_iterations": cfg.diamond_alternation_iterations,
                      "time_limit_s": cfg.diamond_alternation_time_limit_s}
            tasks["polyhedron_alternation"] = (bilinear_alternation,
                                               (diamond, start, POLYHEDRON_Q_W),
                                               {**limits, **THESIS_STEP2})
    out = run_cases(tasks, cfg.n_jobs, LONGEST_FIRST, "grasp optimizations")
    metrics.update(out.pop("optimum"))
    if "polyhedron_psd" in out:
        metrics.update(out.pop("polyhedron_psd"))
    results: dict[str, OptimizationResult] = {}
    for case, value in out.items():
        if case == "sphere_soc":
            results[case], rows, even = value
            writer.table("sphere_soc_exact", pd.DataFrame(rows))
            metrics.update(soc_exact_metrics("sphere_soc", rows, even))
        else:
            results[case] = value
        if case.startswith("sphere"):
            metrics.update(alternation_metrics(case, results[case], sphere.centre))
    if "sphere_lin" in results:
        metrics["sphere_lin.start"] = cfg.sphere_start
    if "polyhedron" in results:
        metrics.update(binary_search_metrics(diamond, results["polyhedron"]))
    if "polyhedron_alternation" in results:
        metrics.update(diamond_alternation_metrics(results["polyhedron_alternation"],
                                                   results["polyhedron"]))
    for case, res in results.items():
        rows = (diamond_rows(diamond, res) if case.startswith("polyhedron")
                else history_rows(res))
        writer.table(f"{case}_contacts", pd.DataFrame(rows))
    writer.table("iterations", pd.DataFrame(
        [row for case, res in results.items() for row in iteration_rows(case, res)],
        columns=ITERATION_COLUMNS))


def run(cfg: GraspConfig, writer: ResultWriter) -> dict:
    """Synthesis grid, sphere alternation (both cones), diamond binary search, scaling and
    the per-seed runs (:mod:`experiments.grasp_seeds_metrics`)."""
    metrics: dict = {}
    found = synthesis_grid(cfg.synthesis, writer, metrics)
    optimizations(cfg.optimization, found, writer, metrics)
    if cfg.scaling.enabled:
        with stage("scaling/collect"):
            points = collect_scaling(cfg.scaling)
        writer.table("scaling", points)
        metrics.update(scaling_metrics(points))
    if cfg.seeds.enabled:
        with stage("seeds/collect"):
            seeds = collect_seeds(cfg.seeds)
        writer.table("seeds", seeds)
        metrics.update(seeds_metrics(seeds))
    with stage("figures"):
        from experiments.plots.grasp import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/grasp", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "grasp")


if __name__ == "__main__":
    launch(main)
