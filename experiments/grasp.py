"""Section 5.3 pipeline: force-closure grasp synthesis and optimization by sequential SDP.

``python -m experiments.grasp`` writes ``results/grasp/``: the 2 x 4 synthesis grid
(sphere, ellipsoid, cylinder band, polyhedron x linearized / second-order cones, Fig. 5-8),
the 3-contact sphere alternation (Algorithm 1, Fig. 5-14 to 5-16) and the diamond binary
search (Algorithm 2, Fig. 5-18 to 5-20), each with the per-iteration contact tables
``<case>_contacts.csv`` (``iteration``, the common per-contact columns of
:func:`cwslib.contact_sets.contacts_table_rows`, ``sos_eps,exact_eps``; ``num_edges`` empty
for second-order cones), ``iterations.csv`` (one row per iteration of
each optimization), ``meshes.csv`` (the objects' surfaces, for drawing) and the
scalability points of the Hydra multirun sweeps of :mod:`experiments.grasp_scaling`
collected into ``scaling.csv`` (Fig. 5-9 to 5-11). Figures: :mod:`experiments.plots.grasp`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import hydra
import numpy as np
import pandas as pd
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig
from tqdm import tqdm

from cwslib.contact_sets import contacts_table_rows
from cwslib.contacts import Contact
from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.bisection import binary_search
from cwslib.grasp.examples import (
    CYLINDER_Q_W,
    ELLIPSOID_Q_W,
    POLYHEDRON_Q_W,
    SPHERE_Q_W,
    diamond_polyhedron,
)
from cwslib.grasp.mesh import surface_mesh
from cwslib.grasp.quadrics import Cylinder, Ellipsoid, Sphere
from cwslib.grasp.records import OptimizationResult, facets_of, pairwise_angles
from cwslib.grasp.synthesis import synthesize_force_closure
from experiments.app import run_app
from experiments.config import Check, ConfigError, at_least, positive
from experiments.grasp_scaling import point_path, sweep_grid
from experiments.io import ResultWriter, stage

__all__ = ["GraspConfig", "run"]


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
    binary_search_steps: int = 8

    def checks(self) -> list[Check]:
        return [*at_least(self, 1, "alternation_iterations"),
                ("soc_alternation_iterations", lambda: self.soc_alternation_iterations >= 0,
                 "must be >= 0 (0 skips Fig. 5-17)"),
                *positive(self, "soc_time_limit_s"),
                *at_least(self, 1, "binary_search_steps")]


@dataclass
class ScalingCollectConfig:
    """Where the scalability points of ``experiments.grasp_scaling`` are read from."""

    enabled: bool = True
    #: ``results/grasp_scaling`` (the dvc stage's sweeps), or a multirun folder
    #: (``multirun/grasp_scaling``): :func:`find_point`
    points_dir: str = "results/grasp_scaling"
    sweeps: list[str] = field(default_factory=lambda: ["contacts", "facets"])

    def checks(self) -> list[Check]:
        return [("sweeps", lambda: set(self.sweeps) <= {"contacts", "facets"},
                 f"contacts and/or facets, got {self.sweeps}")]


@dataclass
class GraspConfig:
    """Section-5.3 pipeline configuration (``conf/grasp/config.yaml``)."""

    out_dir: str = "results/grasp"
    synthesis: SynthesisConfig = field(default_factory=SynthesisConfig)
    optimization: OptimizationConfig = field(default_factory=OptimizationConfig)
    scaling: ScalingCollectConfig = field(default_factory=ScalingCollectConfig)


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
    """Triangles of an object's surface (``meshes.csv``)."""
    V, T = surface_mesh(geometry)
    return [{"object": name, "triangle": k, **{f"{a}{j}": V[t[j]][i] for j in range(3)
                                               for i, a in enumerate("xyz")}}
            for k, t in enumerate(T)]


def _alternation_metrics(prefix: str, res: OptimizationResult, centre: np.ndarray) -> dict:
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
        f"{prefix}.num_sdp": int(res.num_sdp),
        f"{prefix}.wall_time_s": float(res.solve_time_s),
    }


def find_point(points_dir: str | Path, sweep: str, num_contacts: int, num_facets: int,
               seed: int) -> Path:
    """The record of a sweep point under ``points_dir``: where a sweep with
    ``out_dir=<points_dir>`` wrote it, else the newest one a multirun wrote into its job
    folders below ``points_dir`` (``<date>/<job>/results/grasp_scaling/<sweep>/...``); the
    direct path when there is none."""
    path = point_path(points_dir, sweep, num_contacts, num_facets, seed)
    if path.exists():
        return path
    found = Path(points_dir).glob(f"**/results/grasp_scaling/{sweep}/{path.name}")
    return max(found, key=lambda p: p.stat().st_mtime, default=path)


def collect_scaling(cfg: ScalingCollectConfig) -> pd.DataFrame:
    """The points of the configured sweeps (:func:`find_point`), in grid order (a missing
    point is an error that names the multirun command to run)."""
    rows = []
    for sweep in cfg.sweeps:
        for c, f, s in sweep_grid(sweep):
            path = find_point(cfg.points_dir, sweep, c, f, s)
            if not path.exists():
                raise ConfigError("scaling.points_dir", f"no point {path}: run `python -m "
                                  f"experiments.grasp_scaling --multirun +sweep={sweep}` (or "
                                  f"`dvc repro grasp_scaling`), or set scaling.enabled=false")
            rows.append(json.loads(Path(path).read_text()))
    return pd.DataFrame(rows)


def scaling_metrics(df: pd.DataFrame) -> dict:
    """Fig. 5-9 to 5-11 in numbers. The time per SDP (a property of the SDP's size) is
    averaged over every point; SDP calls are counted over the points whose synthesis
    converged (the success rate is reported beside them)."""
    out: dict = {}
    out["scaling.points"] = len(df)
    out["scaling.success_rate"] = float(df["success"].mean()) if len(df) else 0.0
    c = df[df["sweep"] == "contacts"]
    if c["num_contacts"].nunique() >= 2:
        g = c.groupby("num_contacts")
        n, t = np.array(g.size().index, float), g["time_per_sdp_s"].mean().to_numpy()
        slope, icpt = np.polyfit(n, t, 1)
        resid = t - (slope * n + icpt)
        out["scaling.contacts_time_slope_s"] = float(slope)
        out["scaling.contacts_time_r2"] = float(1 - resid @ resid / np.sum((t - t.mean())**2))
        out["scaling.contacts_success_rate"] = float(c["success"].mean())
        calls = c[c["success"]].groupby("num_contacts")["num_sdp"].median().to_numpy()
        if calls.size:
            out["scaling.contacts_sdp_calls_median_min"] = float(calls.min())
            out["scaling.contacts_sdp_calls_median_max"] = float(calls.max())
            out["scaling.contacts_sdp_calls_ratio"] = float(calls.max() / calls.min())
        out["scaling.contacts_max_psd_size"] = int(c["max_psd_size"].max())
        out["scaling.contacts_max_psd_size_min"] = int(c["max_psd_size"].min())
    f = df[df["sweep"] == "facets"]
    if f["num_facets"].nunique() >= 2:
        t = f.groupby("num_facets")["time_per_sdp_s"].mean()
        out["scaling.facets_time_ratio"] = float(t.iloc[-1] / t.iloc[0])
        out["scaling.facets_time_ratio_max"] = float(t.max() / t.min())
        out["scaling.facets_success_rate"] = float(f["success"].mean())
        calls = f[f["success"]].groupby("num_facets")["num_sdp"].median()
        if calls.size:
            out["scaling.facets_sdp_calls_ratio"] = float(calls.max() / calls.min())
        out["scaling.facets_psd_sizes_constant"] = bool(f["max_psd_size"].nunique() == 1
                                                        and f["num_psd"].nunique() == 1)
    return out


def synthesis_grid(cfg: SynthesisConfig, writer: ResultWriter,
                   metrics: dict) -> dict[str, list[Contact]]:
    """The 2 x 4 force-closure grid (Fig. 5-8): metrics, contact tables and meshes; returns
    the grasps found, by ``<object>_<lin|soc>``."""
    found: dict[str, list[Contact]] = {}
    meshes = []
    for name, (geom, mu, Q_w) in tqdm(geometries().items(), desc="grasp synthesis",
                                      disable=None):
        meshes += mesh_rows(name, geom)
        for cone, edges in (("lin", cfg.num_edges), ("soc", None)):
            with stage(f"synthesis/{name}/{cone}"):
                res = synthesize_force_closure(geom, cfg.num_contacts if name != "polyhedron"
                                               else 4, mu, edges, Q_w=Q_w,
                                               seeds=tuple(cfg.seeds))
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
    writer.table("meshes", pd.DataFrame(meshes))
    metrics["force_closure.found_count"] = sum(
        bool(v) for k, v in metrics.items() if k.endswith(".found"))
    return found


def _binary_search_metrics(diamond: object, res: OptimizationResult) -> dict:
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
    }


def optimizations(cfg: OptimizationConfig, found: dict[str, list[Contact]],
                  writer: ResultWriter, metrics: dict) -> None:
    """Algorithm 1 on the sphere (both cone models, Fig. 5-14 to 5-17) and Algorithm 2 on
    the diamond (Fig. 5-18 to 5-20), from the synthesized grasps: contact tables, metrics and
    ``iterations.csv``."""
    sphere = geometries()["sphere"][0]
    results: dict[str, OptimizationResult] = {}
    for cone, iterations, time_limit in (("lin", cfg.alternation_iterations, None),
                                         ("soc", cfg.soc_alternation_iterations,
                                          cfg.soc_time_limit_s)):
        case = f"sphere_{cone}"
        if case in found and iterations > 0:
            with stage(f"{case}/alternation"):
                results[case] = bilinear_alternation(sphere, found[case], SPHERE_Q_W,
                                                     max_iterations=iterations,
                                                     time_limit_s=time_limit)
            metrics.update(_alternation_metrics(case, results[case], sphere.centre))
    if "polyhedron_lin" in found:
        diamond = geometries()["polyhedron"][0]
        with stage("polyhedron/binary_search"):
            results["polyhedron"] = binary_search(diamond, found["polyhedron_lin"],
                                                  POLYHEDRON_Q_W,
                                                  max_steps=cfg.binary_search_steps)
        metrics.update(_binary_search_metrics(diamond, results["polyhedron"]))
    for case, res in results.items():
        writer.table(f"{case}_contacts", pd.DataFrame(history_rows(res)))
    writer.table("iterations", pd.DataFrame(
        [row for case, res in results.items() for row in iteration_rows(case, res)],
        columns=ITERATION_COLUMNS))


def run(cfg: GraspConfig, writer: ResultWriter) -> dict:
    """Synthesis grid, sphere alternation (both cones), diamond binary search, scaling."""
    metrics: dict = {}
    found = synthesis_grid(cfg.synthesis, writer, metrics)
    optimizations(cfg.optimization, found, writer, metrics)
    if cfg.scaling.enabled:
        with stage("scaling/collect"):
            points = collect_scaling(cfg.scaling)
        writer.table("scaling", points)
        metrics.update(scaling_metrics(points))
    with stage("figures"):
        from experiments.plots.grasp import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/grasp", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "grasp")


if __name__ == "__main__":
    main()
