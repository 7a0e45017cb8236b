"""meshcat scenes of the committed results, one module per pipeline (see
:mod:`experiments.view`).

Every module has ``TITLE`` (one line), ``MARKER`` (the table that tells its tables apart),
``detect(tables)``, ``cases(tables)`` (the viewable cases, the default first),
``choices(tables, case)`` (the variants ``--show`` can pick, the default first; may be empty)
and ``build(viewer, tables, case, show, timeline) -> str`` (draws the scene, records its
motion, returns a one-line summary).
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["PIPELINES", "scene_module"]

#: Viewable pipelines, in the order ``--list`` prints them.
PIPELINES = ("walls", "grasp_arm", "posture", "grasp", "walking", "grasp_reachability",
             "lyapunov")


def scene_module(pipeline: str) -> ModuleType:
    """The scene module of ``pipeline`` (one of :data:`PIPELINES`)."""
    if pipeline not in PIPELINES:
        raise KeyError(pipeline)
    return importlib.import_module(f"experiments.scenes.{pipeline}")
