"""One job of the grasp pipeline's per-seed runs (issue 20): a sequential-SDP case from one start.

``python -m experiments.grasp_seeds --multirun +sweep=seeds out_dir=results/grasp_seeds`` runs
the grid of ``conf/grasp/sweep/seeds.yaml`` (cases x seeds; joblib here,
``hydra/launcher=submitit_slurm`` on a cluster) with the grasp pipeline's own configuration
(``conf/grasp/config.yaml``, its profiles too), one job per ``(seeds.case, seeds.seed)``:

* ``force_closure``: the 2 x 4 synthesis grid (Fig. 5-8) with the randomizations of
  Algorithm 4 shifted by ``seed`` (seed 0: the pipeline's ``synthesis.seeds``);
* ``sphere_lin``, ``sphere_lin_thesis``: Algorithm 1 on the sphere (Fig. 5-14 to 5-16; this
  workspace's step 2 / the thesis's step 2 as written) from the pipeline's force-closure start;
* ``polyhedron``: Algorithm 2 on the diamond (Fig. 5-18 to 5-20) from the synthesized grasp.

Seeds >= 1 move every contact of the start by ``seeds.perturbation`` x the object's size along
a random tangent (:func:`cwslib.grasp.starts.perturb_contacts`, redrawn until the start is in
force closure). Each job writes ``<out_dir>/<case>_s<seed>.json`` atomically: the case's
metrics under the names the grasp pipeline gives them, the start, and the provenance.
``python -m experiments.grasp`` collects them (:mod:`experiments.grasp_seeds_metrics`).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import hydra
import numpy as np
from omegaconf import DictConfig

from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact
from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.examples import POLYHEDRON_Q_W, SPHERE_Q_W
from cwslib.grasp.sos_bound import exact_epsilon
from cwslib.grasp.starts import perturb_contacts
from cwslib.grasp.synthesis import characteristic_length
from experiments.app import launch, run_context, validated_config
from experiments.grasp import (
    GraspConfig,
    alternation_metrics,
    binary_search_metrics,
    diamond_binary_search,
    geometries,
    sphere_cases,
    synthesize_case,
)
from experiments.grasp_seeds_metrics import seed_point_path
from experiments.io import atomic_write_text
from experiments.provenance import environment_record, run_record

__all__ = ["perturbed_start", "seed_record"]

MAX_DRAWS = 20
"""Draws of a perturbed start before a job gives up (each must be in force closure)."""


def perturbed_start(start: list[Contact], geometry: ContactGeometry, Q_w: np.ndarray,
                    fraction: float, seed: int) -> tuple[list[Contact], dict]:
    """``start`` itself for seed 0, else its contacts moved by ``fraction`` x the object's size
    (redrawn from the same generator until the exact epsilon is positive); with a record of
    the move (``start.eps``, ``start.draws``, ``start.max_move_m``)."""
    rng = np.random.default_rng(seed)
    distance = fraction * characteristic_length(geometry) if seed > 0 else 0.0
    for draw in range(1, MAX_DRAWS + 1):
        moved = perturb_contacts(start, geometry, distance, rng)
        eps = exact_epsilon(moved, Q_w, geometry)[0]
        if eps > 0:
            move = max(float(np.linalg.norm(a.position - b.position))
                       for a, b in zip(moved, start, strict=True))
            return moved, {"start.eps": float(eps), "start.draws": draw,
                           "start.max_move_m": move}
    raise RuntimeError(f"no force-closure start in {MAX_DRAWS} draws of a {distance:.4f} m move")


def seed_record(cfg: GraspConfig) -> dict:
    """The metrics of case ``cfg.seeds.case`` from the start of seed ``cfg.seeds.seed``."""
    job = cfg.seeds
    if job.case == "force_closure":
        base = list(cfg.synthesis.seeds)
        shift = job.seed * (max(base) + 1)
        rec: dict = {"force_closure.seeds": ",".join(str(s + shift) for s in base)}
        found = 0
        for name in geometries():
            for cone in ("lin", "soc"):
                res = synthesize_case(cfg.synthesis, name, cone, [s + shift for s in base])
                key = f"force_closure.{name}.{cone}"
                rec[f"{key}.found"] = bool(res.success)
                rec[f"{key}.num_sdp"] = int(res.num_sdp)
                rec[f"{key}.epsilon"] = float(res.verification.epsilon
                                              if res.verification is not None else 0.0)
                found += bool(res.success)
        rec["force_closure.found_count"] = found
        return rec
    if job.case.startswith("sphere_lin"):
        sphere = geometries()["sphere"][0]
        # both sphere cases, whether or not the profile's pipeline run includes them
        opt = dataclasses.replace(cfg.optimization, sphere_start="fc", thesis_step2_case=True)
        cases = {c: (s, kw) for c, s, kw in sphere_cases(opt, {}, sphere)}
        start, kwargs = cases[job.case]
        start, rec = perturbed_start(start, sphere, SPHERE_Q_W, job.perturbation, job.seed)
        res = bilinear_alternation(sphere, start, SPHERE_Q_W, **kwargs)
        return {**rec, **alternation_metrics(job.case, res, sphere.centre)}
    diamond = geometries()["polyhedron"][0]
    syn = synthesize_case(cfg.synthesis, "polyhedron", "lin")
    if not syn.success:
        raise RuntimeError(f"no force-closure start on the diamond ({syn.status})")
    start, rec = perturbed_start(syn.contacts, diamond, POLYHEDRON_Q_W, job.perturbation,
                                 job.seed)
    res = diamond_binary_search(cfg.optimization, start)
    return {**rec, **binary_search_metrics(diamond, res)}


@hydra.main(version_base="1.3", config_path="../conf/grasp", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point: one (case, seed) job."""
    cfg = validated_config(dcfg)
    ctx = run_context("grasp_seeds", cfg.out_dir)
    explicit = any(o.lstrip("+~").startswith("out_dir=") for o in ctx.overrides)
    out_dir = ctx.out_dir if explicit or not ctx.canonical else Path(cfg.seeds.points_dir)
    record = {"case": cfg.seeds.case, "seed": cfg.seeds.seed,
              "perturbation": cfg.seeds.perturbation, **seed_record(cfg)}
    record.update(environment_record())
    record.update(run_record(ctx.profile, ctx.overrides, ctx.started))
    path = seed_point_path(hydra.utils.to_absolute_path(str(out_dir)), cfg.seeds.case,
                           cfg.seeds.seed)
    atomic_write_text(path, json.dumps(record, indent=2, sort_keys=True) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    launch(main)
