"""Helpers shared by the per-pipeline plotting modules (importing it selects the Agg backend)."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

__all__ = ["save_figure", "draw_available", "redraw_main", "equal_axes_3d", "read_table",
           "optional_table", "table_path"]

log = logging.getLogger(__name__)

Figures = Mapping[str, tuple[Callable[[Path, Path], Path], Sequence[str]]]


def table_path(tables: Path, name: str) -> Path | None:
    """``tables/<name>.csv``, else its gzip-compressed ``tables/<name>.csv.gz`` (a large
    table, :meth:`experiments.io.ResultWriter.table` with ``compress``), else None."""
    for path in (Path(tables) / f"{name}.csv", Path(tables) / f"{name}.csv.gz"):
        if path.exists():
            return path
    return None


def read_table(tables: Path, name: str) -> pd.DataFrame:
    """``tables/<name>.csv`` (or ``<name>.csv.gz``)."""
    path = table_path(tables, name)
    return pd.read_csv(path if path is not None else Path(tables) / f"{name}.csv")


def optional_table(tables: Path, name: str) -> pd.DataFrame | None:
    """``tables/<name>.csv`` (or ``<name>.csv.gz``), or None when absent."""
    path = table_path(tables, name)
    return pd.read_csv(path) if path is not None else None


def save_figure(fig: plt.Figure, figures: Path, name: str, dpi: int = 120) -> Path:
    """Write ``figures/<name>.png`` and close the figure."""
    out = figures / f"{name}.png"
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    return out


def equal_axes_3d(ax, points, pad: float = 0.0) -> None:  # noqa: ANN001 - Axes3D
    """Limits around ``points`` (n, 3) with one scale on all three axes."""
    import numpy as np

    P = np.asarray(points, float).reshape(-1, 3)
    lo, hi = P.min(axis=0), P.max(axis=0)
    pad = max(pad, 0.05 * float(np.max(hi - lo)))
    lo, hi = lo - pad, hi + pad
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
    ax.set_box_aspect(hi - lo)


def draw_available(figures_spec: Figures, tables: Path, figures: Path) -> list[Path]:
    """Draw every figure whose required tables exist (``name -> (draw, tables needed)``),
    skipping and logging the others."""
    tables, figures = Path(tables), Path(figures)
    figures.mkdir(parents=True, exist_ok=True)
    out = []
    for name, (draw, needs) in figures_spec.items():
        missing = [n for n in needs if table_path(tables, n) is None]
        if missing:
            log.info("skipping %s: no %s", name, ", ".join(f"{n}.csv" for n in missing))
            continue
        out.append(draw(tables, figures))
    return out


def redraw_main(plot_all: Callable[[Path, Path], list[Path]], pipeline: str) -> None:
    """``python -m experiments.plots.<pipeline> [results/<pipeline>]``: redraw from tables."""
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(f"results/{pipeline}")
    if not (root / "tables").is_dir():
        sys.exit(f"no tables in {root / 'tables'}: run `python -m experiments.{pipeline}` first")
    for p in plot_all(root / "tables", root / "figures"):
        print(p)
