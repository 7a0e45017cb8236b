"""Chapter-4 planning: footsteps and terrain, contact schedules, the CWS and ZMP planners, and
the one evaluator every plan goes through."""

from cwslib.planning.cws_planner import CWSPlannerWeights, plan_cws
from cwslib.planning.evaluate import PlanEvaluation, evaluate_plan
from cwslib.planning.footsteps import (
    Block,
    Footstep,
    cinderblock_course,
    cinderblock_footsteps,
    flat_footsteps,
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
]
