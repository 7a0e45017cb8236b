"""Scalability of force-closure synthesis (thesis Fig. 5-9 to 5-11), one Hydra job per point.

A job synthesizes a force-closure grasp (Eq. 5.27, linearized cones, facet search of
Eq. 5.34-5.36) with ``num_contacts`` contacts on a random polyhedron with ``num_facets``
facets (:func:`cwslib.polyhedron.random_polyhedron`, drawn from ``seed``; the same seed
randomizes the sequential SDP) and records the number of SDP calls, the time per SDP and
the size of the SDP, with the run's provenance (``run.*``, ``env.*``), in
``<out_dir>/<sweep>/c<contacts>_f<facets>_s<seed>.json`` (written
atomically; a synthesis that does not converge is a data point too). The sweeps are Hydra
multiruns, defined once in ``conf/grasp_scaling/sweep/{contacts,facets}.yaml``::

    python -m experiments.grasp_scaling --multirun +sweep=contacts   # Fig. 5-9, 5-10
    python -m experiments.grasp_scaling --multirun +sweep=facets     # Fig. 5-11

Like every sweep, each job writes into its own Hydra folder
(``multirun/grasp_scaling/<sweep>/<date>/<job>/results/grasp_scaling``) unless ``out_dir=`` is
given: the dvc stage ``grasp_scaling`` asks for ``out_dir=results/grasp_scaling``. They run on
the joblib launcher here (``conf/grasp_scaling/config.yaml``) and on a SLURM cluster with
``hydra/launcher=submitit_slurm``. ``python -m experiments.grasp`` collects the points of both
grids from ``scaling.points_dir`` (``results/grasp_scaling``, or a multirun folder) into
``results/grasp/tables/scaling.csv``, Fig. 5-9 to 5-11 and the ``scaling.*`` metrics.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig

from cwslib.grasp.synthesis import synthesize_force_closure
from cwslib.polyhedron import random_polyhedron
from experiments.app import launch, run_context, validated_config
from experiments.config import Check, at_least, nonnegative, positive
from experiments.grasp_common import point_path
from experiments.io import atomic_write_text
from experiments.provenance import environment_record, run_record

__all__ = ["ScalingConfig", "scaling_point"]


@dataclass
class ScalingConfig:
    """One point of the scalability sweep (``conf/grasp_scaling/config.yaml``)."""

    out_dir: str = "results/grasp_scaling"
    sweep: str = "single"
    num_contacts: int = 4
    num_facets: int = 30
    seed: int = 0
    mu: float = 1.0
    num_edges: int = 4
    radius: float = 0.05
    max_iterations: int = 100
    restarts: int = 2

    def checks(self) -> list[Check]:
        return [
            *at_least(self, 2, "num_contacts"),
            ("num_facets", lambda: self.num_facets >= 4 and self.num_facets % 2 == 0,
             f"must be even and >= 4, got {self.num_facets}"),
            *positive(self, "mu"),
            *at_least(self, 3, "num_edges"),
            *positive(self, "radius"),
            *at_least(self, 1, "max_iterations"),
            *nonnegative(self, "restarts"),
        ]


ConfigStore.instance().store(name="grasp_scaling_schema", node=ScalingConfig)


def scaling_point(cfg: ScalingConfig) -> dict:
    """Synthesize one grasp and measure the sequential SDP (Fig. 5-9 to 5-11)."""
    poly = random_polyhedron(cfg.num_facets, cfg.seed, radius=cfg.radius)
    t0 = time.perf_counter()
    res = synthesize_force_closure(poly, cfg.num_contacts, cfg.mu, cfg.num_edges,
                                   seeds=(cfg.seed,), max_iterations=cfg.max_iterations,
                                   restarts=cfg.restarts)
    wall = time.perf_counter() - t0
    bmi = res.bmi
    sdp_times = np.asarray(bmi.sdp_times_s if bmi is not None else [], float)
    psd = bmi.psd_sizes if bmi is not None else []
    return {
        "sweep": cfg.sweep, "num_contacts": cfg.num_contacts, "num_facets": cfg.num_facets,
        "seed": cfg.seed, "success": bool(res.success), "status": res.status,
        "num_sdp": int(res.num_sdp), "time_per_sdp_s": float(sdp_times.mean())
        if sdp_times.size else float("nan"), "sdp_time_total_s": float(sdp_times.sum()),
        "compile_time_s": float(bmi.compile_time_s) if bmi is not None else float("nan"),
        "wall_time_s": wall, "num_psd": len(psd), "max_psd_size": max(psd, default=0),
        "epsilon": float(res.verification.epsilon) if res.verification is not None else 0.0,
    }


@hydra.main(version_base="1.3", config_path="../conf/grasp_scaling", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point: one sweep point."""
    cfg = validated_config(dcfg)
    ctx = run_context("grasp_scaling", cfg.out_dir)
    record = scaling_point(cfg)
    record.update(environment_record())
    record.update(run_record(ctx.profile, ctx.overrides, ctx.started))
    out_dir = hydra.utils.to_absolute_path(str(ctx.out_dir))
    path = point_path(out_dir, cfg.sweep, cfg.num_contacts, cfg.num_facets, cfg.seed)
    atomic_write_text(path, json.dumps(record, indent=2, sort_keys=True) + "\n")
    print(f"wrote {path}: {record['status']}, {record['num_sdp']} SDPs, "
          f"{record['time_per_sdp_s']:.3f} s per SDP")


if __name__ == "__main__":
    launch(main)
