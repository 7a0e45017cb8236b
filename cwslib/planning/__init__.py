"""Chapter-4 planning: footsteps and terrain, contact schedules, the CWS and ZMP planners, and
the one evaluator every plan goes through.

Modules: :mod:`~cwslib.planning.footsteps` (footsteps, cinderblocks, sole frames and corners),
:mod:`~cwslib.planning.schedule` (knots and stances), :mod:`~cwslib.planning.plan` (the plan and
its wrench, Eq. 4.5), :mod:`~cwslib.planning.integration` (Eq. 4.1),
:mod:`~cwslib.planning.cam_bound` (the CAM bound, Eq. 4.19 / 4.35),
:mod:`~cwslib.planning.solve` (compile, solve, stats), :mod:`~cwslib.planning.cws_planner`,
:mod:`~cwslib.planning.zmp_planner` and :mod:`~cwslib.planning.evaluate`.
"""

from __future__ import annotations

from cwslib.lazy import lazy_attributes

#: Public name -> the module that defines it; imported on first access (PEP 562), so
#: importing one submodule (e.g. from a plot) does not load the others' solver stack.
_EXPORTS: dict[str, str] = {
    "Block": "cwslib.planning.footsteps",
    "CWSPlannerWeights": "cwslib.planning.cws_planner",
    "ContactSchedule": "cwslib.planning.schedule",
    "Footstep": "cwslib.planning.footsteps",
    "Plan": "cwslib.planning.plan",
    "PlanEvaluation": "cwslib.planning.evaluate",
    "build_schedule": "cwslib.planning.schedule",
    "cinderblock_course": "cwslib.planning.footsteps",
    "cinderblock_footsteps": "cwslib.planning.footsteps",
    "evaluate_plan": "cwslib.planning.evaluate",
    "flat_footsteps": "cwslib.planning.footsteps",
    "plan_cws": "cwslib.planning.cws_planner",
    "plan_zmp": "cwslib.planning.zmp_planner",
    "rectangle_corners": "cwslib.planning.footsteps",
    "surface_rotation": "cwslib.planning.footsteps",
}

__all__ = [
    "Block",
    "CWSPlannerWeights",
    "ContactSchedule",
    "Footstep",
    "Plan",
    "PlanEvaluation",
    "build_schedule",
    "cinderblock_course",
    "cinderblock_footsteps",
    "evaluate_plan",
    "flat_footsteps",
    "plan_cws",
    "plan_zmp",
    "rectangle_corners",
    "surface_rotation",
]


__getattr__, __dir__ = lazy_attributes(__name__, _EXPORTS, globals())
