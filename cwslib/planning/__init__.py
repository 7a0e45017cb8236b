"""Chapter-4 planning: footsteps and terrain, contact schedules, the CWS and ZMP planners, and
the one evaluator every plan goes through.

Modules: :mod:`~cwslib.planning.footsteps` (footsteps, cinderblocks, sole frames and corners),
:mod:`~cwslib.planning.schedule` (knots and stances), :mod:`~cwslib.planning.plan` (the plan and
its wrench, Eq. 4.5), :mod:`~cwslib.planning.integration` (Eq. 4.1),
:mod:`~cwslib.planning.cam_bound` (the CAM bound, Eq. 4.19 / 4.35),
:mod:`~cwslib.planning.solve` (compile, solve, stats), :mod:`~cwslib.planning.cws_planner`,
:mod:`~cwslib.planning.zmp_planner` and :mod:`~cwslib.planning.evaluate`.
"""

from cwslib.planning.cws_planner import CWSPlannerWeights, plan_cws
from cwslib.planning.evaluate import PlanEvaluation, evaluate_plan
from cwslib.planning.footsteps import (
    Block,
    Footstep,
    cinderblock_course,
    cinderblock_footsteps,
    flat_footsteps,
    rectangle_corners,
    surface_rotation,
)
from cwslib.planning.plan import Plan
from cwslib.planning.schedule import ContactSchedule, build_schedule
from cwslib.planning.zmp_planner import plan_zmp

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
