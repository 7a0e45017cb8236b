"""The chapter-6 pusher-block runs in meshcat (Sec. 6.2-6.4).

Tables (``results/lyapunov/tables``): ``trajectories.csv.gz`` (``simulator, run, t, x0..x7,
V, mode``: the state ``x = (p0, p1, p2, zeta1, zeta2, pd0, pd1, pd2)`` of every simulated run)
and ``certificate.json`` (the model: block half-width ``l``). The block (a box of half-width
``l`` centred at ``p0``) and the two pushers (fingertips at ``p1`` left and ``p2`` right) move
along the run ``--case <simulator>:<run>`` in real time; the sensed contact forces ``zeta1``
(pushing +x) and ``zeta2`` (pushing -x) are arrows at the pushers' tips, 5 mm per N.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from experiments.scenes.common import (
    COLORS,
    Timeline,
    arrow,
    arrow_transform,
    box,
    camera,
    read,
    translation,
)

__all__ = ["CHOICE", "FORCE_SCALE", "MARKER", "TITLE", "build", "cases", "choices", "detect"]

TITLE = "the block and the two pushers along a simulated run (Ch. 6)"
MARKER = "trajectories.csv.gz"
CHOICE = "run"
FORCE_SCALE = 0.005  # m per N
_PUSHER = 0.03  # m, drawn pusher length


def detect(tables: Path) -> bool:
    """Whether ``tables`` holds the simulated runs."""
    return any((Path(tables) / f"trajectories{s}").exists() for s in (".csv", ".csv.gz"))


def cases(tables: Path) -> list[str]:
    """``<simulator>:<run>`` of every run."""
    if not detect(tables):
        return []
    t = read(tables, "trajectories")[["simulator", "run"]].drop_duplicates()
    return [f"{s}:{int(r)}" for s, r in zip(t["simulator"], t["run"], strict=True)]


def choices(tables: Path, case: str) -> list[str]:
    """Nothing to choose."""
    return []


def _poses(x: np.ndarray, half: float) -> dict[str, np.ndarray]:
    p0, p1, p2, z1, z2 = x[:5]
    h = half
    return {"block": translation([p0, 0.0, h]),
            "pusher_1": translation([p1 - 0.5 * _PUSHER, 0.0, h]),
            "pusher_2": translation([p2 + 0.5 * _PUSHER, 0.0, h]),
            "force_1": arrow_transform([p1, 0.0, 1.8 * h], [max(z1, 0.0), 0.0, 0.0],
                                       FORCE_SCALE),
            "force_2": arrow_transform([p2, 0.0, 1.8 * h], [-max(z2, 0.0), 0.0, 0.0],
                                       FORCE_SCALE)}


def build(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
          timeline: Timeline) -> str:
    """Table, block, pushers and forces along run ``case``; returns a summary line."""
    sim, run = case.split(":")
    traj = read(tables, "trajectories")
    d = traj[(traj["simulator"] == sim) & (traj["run"] == int(run))].sort_values("t")
    cert = Path(tables) / "certificate.json"
    half = float(json.loads(cert.read_text())["model"]["l"]) if cert.exists() else 0.05
    X = d[[f"x{k}" for k in range(8)]].to_numpy(float)
    root = "lyapunov"
    camera(viewer, [0.0, 0.0, 0.0], 0.5)
    box(viewer, f"{root}/table", [-0.4, -0.15, -0.01], [0.4, 0.15, 0.0], COLORS["floor"])
    box(viewer, f"{root}/block", [-half, -half, -half], [half, half, half], COLORS["object"])
    for k in (1, 2):
        box(viewer, f"{root}/pusher_{k}", [-0.5 * _PUSHER, -0.01, -0.01],
            [0.5 * _PUSHER, 0.01, 0.01], 0x1F77B4)
        arrow(viewer, f"{root}/force_{k}", COLORS["force"], 0.003)
    for name, T in _poses(X[0], half).items():
        viewer[f"{root}/{name}"].set_transform(T)
    for t, x in zip(d["t"].to_numpy(float), X, strict=True):
        for name, T in _poses(x, half).items():
            timeline.transform(f"{root}/{name}", t, T)
    return (f"{case}: {len(d)} samples over {d['t'].iloc[-1]:.2f} s, V {d['V'].iloc[0]:.3g} -> "
            f"{d['V'].iloc[-1]:.3g}; block half-width {half:g} m, forces {FORCE_SCALE:g} m/N")
