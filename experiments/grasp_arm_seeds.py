"""Per-seed runs of the arm grasp (issue 20): Algorithm 1 with the kinematic BMI from 5 seeds.

The seed randomizes Algorithm 4's directions in every contact step (the per-seed runs keep the
pipeline's tip start: ``start.seed`` 0), so one run of the arm grasp is one draw of a
sequential SDP that is sensitive to the last bits of floating point. The multirun
``python -m experiments.grasp_arm --multirun +sweep=seeds out_dir=results/grasp_arm_seeds``
(grid in ``conf/grasp_arm/sweep/seeds.yaml``, seeds 1-4; the dvc stage ``grasp_arm_seeds``)
runs the whole pipeline per seed into ``<out_dir>/s<seed>/``; the pipeline's own run is seed 0
and collects the others (:func:`collect_arm_seeds`) into ``tables/seeds.csv``
(``case,seed,metric,value``) and the metrics ``seeds.grasp_arm.<metric>.{median,min,max}``,
``seeds.grasp_arm.runs``. A claim row judged on the median of 5 runs holds exactly when its
rule holds in at least 3 of 5.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf

from experiments.config import ConfigError
from experiments.provenance import is_provenance

__all__ = ["ARM_SEEDS_SWEEP", "ARM_SUMMARIZED", "ArmSeedsConfig", "arm_seed_grid",
           "arm_seed_paths", "collect_arm_seeds"]

ARM_SEEDS_SWEEP = (Path(__file__).resolve().parent.parent / "conf" / "grasp_arm" / "sweep"
                   / "seeds.yaml")

#: The metrics summarized over the seeds (the claim rows' and what explains them).
ARM_SUMMARIZED: dict[str, tuple[str, ...]] = {"grasp_arm": (
    "contact_height_final_m", "eps_ratio", "eps_final", "hold.worst_ratio",
    "sos_excess_rel_max", "fk_contact_error_max_m", "penetration_object_max_m", "iterations",
    "num_sdp")}


@dataclass
class ArmSeedsConfig:
    """The per-seed runs: whether this run collects them (``enabled``, from ``points_dir``)
    or is one of them (``job``: results in ``<out_dir>/s<seed>``, nothing collected)."""

    enabled: bool = True
    points_dir: str = "results/grasp_arm_seeds"
    job: bool = False


def arm_seed_grid() -> list[int]:
    """The seeds of ``conf/grasp_arm/sweep/seeds.yaml`` (defined once there)."""
    params = OmegaConf.load(ARM_SEEDS_SWEEP).hydra.sweeper.params
    return [int(v) for v in str(params["seed"]).split(",")]


def _rows(seed: int, metrics: dict) -> list[dict]:
    return [{"case": "grasp_arm", "seed": seed, "metric": k, "value": v}
            for k, v in metrics.items()
            if k == "run.git_rev" or (not is_provenance(k) and isinstance(v, (bool, int, float)))]


def arm_seed_paths(cfg: ArmSeedsConfig, grid: list[int] | None = None) -> dict[int, Path]:
    """``metrics.json`` of every per-seed run under ``cfg.points_dir``; a missing run is an
    error naming the command that makes it (checked before the pipeline solves anything)."""
    paths = {}
    for seed in arm_seed_grid() if grid is None else grid:
        path = Path(cfg.points_dir) / f"s{seed}" / "metrics.json"
        if not path.exists():
            raise ConfigError("seeds.points_dir", f"no run {path}: run `python -m "
                              "experiments.grasp_arm --multirun +sweep=seeds "
                              f"out_dir={cfg.points_dir}` (or `dvc repro grasp_arm_seeds`), "
                              "or set seeds.enabled=false")
        paths[seed] = path
    return paths


def collect_arm_seeds(cfg: ArmSeedsConfig, own: dict, own_seed: int,
                      grid: list[int] | None = None) -> pd.DataFrame:
    """This run's metrics (seed ``own_seed``) and those of the per-seed runs
    (:func:`arm_seed_paths`) as ``case,seed,metric,value`` rows."""
    rows = _rows(own_seed, own)
    for seed, path in arm_seed_paths(cfg, grid).items():
        rows += _rows(seed, json.loads(path.read_text()))
    return pd.DataFrame(rows, columns=["case", "seed", "metric", "value"])
