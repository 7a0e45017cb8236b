"""What the grasp pipelines share: where a scalability point is written and the sweep grids.

:mod:`experiments.grasp_scaling` writes one record per ``(contacts, facets, seed)`` point of
a sweep; :mod:`experiments.grasp` collects them (Fig. 5-9 to 5-11). Both name the record
with :func:`point_path` and read the grids of ``conf/grasp_scaling/sweep/<sweep>.yaml`` with
:func:`sweep_grid`, so neither pipeline imports the other.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import OmegaConf

from experiments.config import ConfigError

__all__ = ["SWEEP_DIR", "point_path", "sweep_grid"]

SWEEP_DIR = Path(__file__).resolve().parent.parent / "conf" / "grasp_scaling" / "sweep"


def point_path(out_dir: str | Path, sweep: str, num_contacts: int, num_facets: int,
               seed: int) -> Path:
    """Where the job of a sweep point writes its record."""
    return Path(out_dir) / sweep / f"c{num_contacts}_f{num_facets}_s{seed}.json"


def sweep_grid(sweep: str) -> list[tuple[int, int, int]]:
    """The ``(num_contacts, num_facets, seed)`` points of ``conf/grasp_scaling/sweep/<sweep>``
    (the Hydra sweeper's comma lists), so the sweep is defined in one place."""
    path = SWEEP_DIR / f"{sweep}.yaml"
    if not path.exists():
        raise ConfigError("scaling.sweeps", f"no sweep file {path}")
    params = OmegaConf.load(path).hydra.sweeper.params

    def values(key: str) -> list[int]:
        return [int(v) for v in str(params[key]).split(",")]

    return [(c, f, s) for c in values("num_contacts") for f in values("num_facets")
            for s in values("seed")]
