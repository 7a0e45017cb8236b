"""Section 5.3 pipeline: force-closure grasp synthesis and optimization by sequential SDP.

``python -m experiments.grasp`` writes ``results/grasp/``: the 2 x 4 synthesis grid
(sphere, ellipsoid, cylinder band, polyhedron x linearized / second-order cones, Fig. 5-8),
the 3-contact sphere alternation (Algorithm 1, Fig. 5-14 to 5-16) and the diamond binary
search (Algorithm 2, Fig. 5-18 to 5-20), each with the per-iteration contact tables
``<case>_contacts.csv`` (``iteration,contact,px..,nx..,tx..,mu,num_edges,sos_eps,exact_eps``).
Experimental: the scalability sweep (Fig. 5-9 to 5-11) is not written yet and the stage is
not in ``dvc.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import hydra
import numpy as np
import pandas as pd
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig
from tqdm import tqdm

from cwslib.contacts import Contact
from cwslib.grasp.geometry import Cylinder, Ellipsoid, Sphere
from cwslib.grasp.optimize import (
    POLYHEDRON_Q_W,
    SPHERE_Q_W,
    TABLE_COLUMNS,
    bilinear_alternation,
    binary_search,
    diamond_polyhedron,
    pairwise_angles,
)
from cwslib.grasp.synthesis import synthesize_force_closure
from experiments.app import run_app
from experiments.config import Check
from experiments.io import ResultWriter, stage

__all__ = ["GraspConfig", "run"]


@dataclass
class SynthesisConfig:
    """The 2 x 4 force-closure grid (thesis code parameters)."""

    num_contacts: int = 3
    num_edges: int = 4
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])

    def checks(self) -> list[Check]:
        return [("num_contacts", self.num_contacts >= 2, "must be >= 2"),
                ("num_edges", self.num_edges >= 3, "must be >= 3")]


@dataclass
class OptimizationConfig:
    """Iteration limits of Algorithm 1 (sphere) and Algorithm 2 (diamond)."""

    alternation_iterations: int = 10
    binary_search_steps: int = 8

    def checks(self) -> list[Check]:
        return [("alternation_iterations", self.alternation_iterations >= 1, "must be >= 1"),
                ("binary_search_steps", self.binary_search_steps >= 1, "must be >= 1")]


@dataclass
class GraspConfig:
    """Section-5.3 pipeline configuration (``conf/grasp/config.yaml``)."""

    out_dir: str = "results/grasp"
    synthesis: SynthesisConfig = field(default_factory=SynthesisConfig)
    optimization: OptimizationConfig = field(default_factory=OptimizationConfig)


ConfigStore.instance().store(name="grasp_schema", node=GraspConfig)


def geometries() -> dict[str, tuple[object, float]]:
    """The four geometries of Sec. 5.3.3 with their friction (notes: cylinder mu = 2)."""
    return {
        "sphere": (Sphere(np.zeros(3), 0.04), 1.0),
        "ellipsoid": (Ellipsoid(np.zeros(3), [0.1, 0.03, 0.02]), 1.0),
        "cylinder": (Cylinder(np.zeros(3), 0.04, 0.1, band=(-0.03, 0.03)), 2.0),
        "polyhedron": (diamond_polyhedron(), 1.0),
    }


def contact_rows(contacts: list[Contact], iteration: int, sos_eps: float,
                 exact_eps: float) -> list[dict]:
    """Rows of the public per-iteration contact table."""
    return [{"iteration": iteration, "contact": i, "px": c.position[0], "py": c.position[1],
             "pz": c.position[2], "nx": c.normal[0], "ny": c.normal[1], "nz": c.normal[2],
             "tx": c.tangent[0], "ty": c.tangent[1], "tz": c.tangent[2], "mu": c.mu,
             "num_edges": c.num_edges, "sos_eps": sos_eps, "exact_eps": exact_eps}
            for i, c in enumerate(contacts)]


def run(cfg: GraspConfig, writer: ResultWriter) -> dict:
    """Synthesis grid, sphere alternation and diamond binary search."""
    metrics: dict = {}
    s = cfg.synthesis
    found: dict[str, list[Contact]] = {}
    for name, (geom, mu) in tqdm(geometries().items(), desc="grasp synthesis", disable=None):
        for cone, edges in (("lin", s.num_edges), ("soc", None)):
            with stage(f"synthesis/{name}/{cone}"):
                res = synthesize_force_closure(geom, s.num_contacts if name != "polyhedron"
                                               else 4, mu, edges, seeds=tuple(s.seeds))
            ok = bool(res.success)
            metrics[f"force_closure.{name}.{cone}.found"] = ok
            metrics[f"force_closure.{name}.{cone}.num_sdp"] = res.num_sdp
            eps = res.verification.epsilon if res.verification is not None else 0.0
            metrics[f"force_closure.{name}.{cone}.epsilon"] = float(eps)
            if ok:
                found[f"{name}_{cone}"] = res.contacts
                writer.table(f"force_closure_{name}_{cone}_contacts",
                             pd.DataFrame(contact_rows(res.contacts, 0, np.nan, eps),
                                          columns=TABLE_COLUMNS))
    o = cfg.optimization
    sphere, _ = geometries()["sphere"]
    if "sphere_lin" in found:
        with stage("sphere_lin/alternation"):
            alt = bilinear_alternation(sphere, found["sphere_lin"], SPHERE_Q_W,
                                       max_iterations=o.alternation_iterations)
        writer.table("sphere_lin_contacts", pd.DataFrame(alt.table_rows(accepted_only=True),
                                                         columns=TABLE_COLUMNS))
        hist = [h for h in alt.history if h.accepted]
        exact = np.array([h.eps_exact for h in hist])
        sos = np.array([h.eps_sos for h in hist])
        angles = pairwise_angles(hist[-1].contacts, sphere.centre)
        metrics.update({
            "sphere_lin.eps_initial": float(exact[0]), "sphere_lin.eps_final": float(exact[-1]),
            "sphere_lin.sos_gap_rel_max": float(np.max((exact - sos) / exact)),
            "sphere_lin.contact_angle_spread_deg": float(np.max(np.abs(angles - 120.0))),
            "sphere_lin.eps_monotone": bool(np.all(np.diff(exact) >= -1e-9)),
            "sphere_lin.wall_time_s": float(alt.solve_time_s),
        })
    if "polyhedron_lin" in found:
        diamond, _ = geometries()["polyhedron"]
        with stage("polyhedron/binary_search"):
            bs = binary_search(diamond, found["polyhedron_lin"], POLYHEDRON_Q_W,
                               max_steps=o.binary_search_steps)
        writer.table("polyhedron_contacts", pd.DataFrame(bs.table_rows(accepted_only=True),
                                                         columns=TABLE_COLUMNS))
        hist = [h for h in bs.history if h.accepted]
        f0 = [diamond.facet_index(c.position) for c in hist[0].contacts]
        f1 = [diamond.facet_index(c.position) for c in hist[-1].contacts]
        metrics.update({
            "polyhedron.eps_initial": float(hist[0].eps_exact),
            "polyhedron.eps_final": float(hist[-1].eps_exact),
            "polyhedron.facets_changed": int(sum(a != b for a, b in zip(f0, f1, strict=True))),
            "polyhedron.wall_time_s": float(bs.solve_time_s),
        })
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/grasp", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "grasp")


if __name__ == "__main__":
    main()
