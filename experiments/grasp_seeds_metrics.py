"""Per-seed distributions of the grasp claims that rest on a sequential SDP (issue 20).

Algorithm 4 (the sequential SDP inside force-closure synthesis and Algorithms 1 and 2) is
sensitive to the last bits of floating point, so one run of a case is one draw. The Hydra
multirun ``python -m experiments.grasp_seeds --multirun +sweep=seeds`` (grid in
``conf/grasp/sweep/seeds.yaml``) runs each case from ``N`` starts — seed 0 is the pipeline's
own start, seeds 1.. move every contact by ``seeds.perturbation`` x the object's size along a
random tangent (:func:`cwslib.grasp.starts.perturb_contacts`); force-closure synthesis draws
other randomizations instead — and writes one record per (case, seed). ``python -m
experiments.grasp`` collects them (:func:`collect_seeds`) into ``tables/seeds.csv``
(``case,seed,metric,value``) and the metrics ``seeds.<case>.<metric>.{median,min,max}``,
``seeds.<case>.runs``. A claim row judged on ``.median`` of an odd ``N`` holds exactly when
its rule holds in a majority of the runs (at least 3 of 5).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from cwslib.settings import one_of
from experiments.config import Check, ConfigError, nonnegative
from experiments.provenance import is_provenance

__all__ = ["SEEDS_SWEEP", "SUMMARIZED", "SeedsConfig", "collect_seeds", "seed_grid",
           "seed_point_path", "seeds_metrics"]

SEEDS_SWEEP = Path(__file__).resolve().parent.parent / "conf" / "grasp" / "sweep" / "seeds.yaml"

#: The metrics of each case summarized over the seeds (the claim rows' metrics and the
#: quantities that explain them); every recorded metric is in ``seeds.csv``.
SUMMARIZED: dict[str, tuple[str, ...]] = {
    "force_closure": ("force_closure.found_count",),
    "sphere_lin": ("sphere_lin.eps_final", "sphere_lin.eps_ratio",
                   "sphere_lin.contact_angle_spread_deg", "sphere_lin.num_sdp"),
    "sphere_lin_thesis": ("sphere_lin_thesis.eps_final", "sphere_lin_thesis.eps_ratio",
                          "sphere_lin_thesis.contact_angle_spread_deg",
                          "sphere_lin_thesis.num_sdp"),
    "polyhedron": ("polyhedron.facets_changed_by_bmi", "polyhedron.eps_ratio_by_bmi",
                   "polyhedron.contact_resultant_by_bmi", "polyhedron.facets_changed",
                   "polyhedron.eps_ratio", "polyhedron.contact_resultant_final_over_initial",
                   "polyhedron.eps_final", "polyhedron.num_sdp"),
}
CASES = tuple(SUMMARIZED)


@dataclass
class SeedsConfig:
    """The per-seed runs: what a job of ``experiments.grasp_seeds`` runs (``case``, ``seed``,
    ``perturbation``) and where ``experiments.grasp`` reads them (``enabled``,
    ``points_dir``)."""

    enabled: bool = True
    points_dir: str = "results/grasp_seeds"
    case: str = "polyhedron"
    seed: int = 0
    #: length of each contact's move, as a fraction of the object's size (characteristic
    #: length: sphere radius 4 cm, diamond 5.1 cm), seeds >= 1
    perturbation: float = 0.05

    def checks(self) -> list[Check]:
        return [*one_of(self, "case", CASES), *nonnegative(self, "seed", "perturbation")]


def seed_point_path(out_dir: str | Path, case: str, seed: int) -> Path:
    """Where the job of ``(case, seed)`` writes its record."""
    return Path(out_dir) / f"{case}_s{seed}.json"


def seed_grid() -> list[tuple[str, int]]:
    """The ``(case, seed)`` jobs of ``conf/grasp/sweep/seeds.yaml`` (defined once there)."""
    params = OmegaConf.load(SEEDS_SWEEP).hydra.sweeper.params
    cases = str(params["seeds.case"]).split(",")
    seeds = [int(v) for v in str(params["seeds.seed"]).split(",")]
    return [(c.strip(), s) for c in cases for s in seeds]


def collect_seeds(cfg: SeedsConfig, grid: list[tuple[str, int]] | None = None) -> pd.DataFrame:
    """The records of ``grid`` (default :func:`seed_grid`) as ``case,seed,metric,value`` rows
    (numbers and booleans; provenance dropped but ``run.git_rev``); a missing record is an
    error naming the command that writes it."""
    rows = []
    for case, seed in seed_grid() if grid is None else grid:
        path = seed_point_path(cfg.points_dir, case, seed)
        if not path.exists():
            raise ConfigError("seeds.points_dir", f"no record {path}: run `python -m "
                              "experiments.grasp_seeds --multirun +sweep=seeds "
                              f"out_dir={cfg.points_dir}` (or `dvc repro grasp_seeds`), or "
                              "set seeds.enabled=false")
        for key, value in json.loads(path.read_text()).items():
            if key == "run.git_rev" or (not is_provenance(key) and isinstance(
                    value, (bool, int, float)) and key not in ("seed",)):
                rows.append({"case": case, "seed": seed, "metric": key, "value": value})
    return pd.DataFrame(rows, columns=["case", "seed", "metric", "value"])


def seeds_metrics(df: pd.DataFrame,
                  summarized: dict[str, tuple[str, ...]] | None = None) -> dict:
    """``seeds.<case>.runs`` and ``seeds.<case>.<metric>.{median,min,max}`` of the
    ``summarized`` metrics per case (default :data:`SUMMARIZED`; a metric key loses its
    ``<case>.`` prefix, e.g. ``seeds.polyhedron.eps_ratio_by_bmi.median``)."""
    out: dict = {}
    for case, keys in (SUMMARIZED if summarized is None else summarized).items():
        sub = df[df["case"] == case]
        if sub.empty:
            continue
        out[f"seeds.{case}.runs"] = int(sub["seed"].nunique())
        for key in keys:
            v = pd.to_numeric(sub.loc[sub["metric"] == key, "value"]).to_numpy(float)
            if v.size:
                short = key.removeprefix(f"{case}.")
                out[f"seeds.{case}.{short}.median"] = float(np.median(v))
                out[f"seeds.{case}.{short}.min"] = float(v.min())
                out[f"seeds.{case}.{short}.max"] = float(v.max())
    return out
