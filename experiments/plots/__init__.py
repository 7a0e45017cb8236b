"""Figures drawn from the committed tables only (``python -m experiments.plots.<pipeline>``).

Modules: :mod:`~experiments.plots.common` (shared helpers, Agg backend),
:mod:`~experiments.plots.cws` (chapter 3), :mod:`~experiments.plots.walking` (chapter 4),
:mod:`~experiments.plots.grasp` (Sec. 5.3), :mod:`~experiments.plots.posture` (Sec. 5.4),
:mod:`~experiments.plots.posture_scene` (one posture panel: overlays over the robot image),
:mod:`~experiments.plots.render` (URDF meshes through pybullet's TinyRenderer, cameras).
"""
