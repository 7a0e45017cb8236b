"""Figures of the chapter-4 pipeline (placeholder until the plotting module lands)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["plot_all"]


def plot_all(tables: Path, figures: Path) -> list[Path]:
    """Every chapter-4 figure."""
    return []
