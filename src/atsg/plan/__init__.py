"""From an ATSG to a timed, validated plan for a robot cell.

    cell.parse_cell        the cell YAML -> Cell (arms, tools, primitive times, holding)
    tasks.problem          ATSG units -> tasks with precedence, durations, critical path, lower bound
    schedulers.SCHEDULERS  sequential | list | cpsat: Problem -> Schedule (which arm does what, when)
    timeline.expand        Schedule -> Plan: primitives per arm, tool changes, metrics
    validate.validate      Plan -> None or PlanViolationError naming the first broken constraint
    plan_json              Plan <-> plan.json;  export.EXPORTERS: PDDL, BehaviorTree.CPP XML, CSV

::

    from atsg.plan import make_plan, parse_cell
    plan = make_plan(graph, parse_cell(yaml.safe_load(text)), "list")
"""

from __future__ import annotations

from ..errors import InputError
from ..gcpause import collector_paused
from ..model import Atsg
from . import tasks
from . import validate as validation
from .cell import Cell, Holding, parse_cell
from .schedule import Options
from .schedulers import SCHEDULERS
from .tasks import Problem
from .timeline import Plan, expand

# This package's functions are the planner's public entry points: they pause the cyclic collector (see
# atsg.gcpause) around the hundreds of thousands of tasks and primitives a large plan makes; the modules
# they call leave it alone.
problem = collector_paused()(tasks.problem)
validate = collector_paused()(validation.validate)

__all__ = ["SCHEDULERS", "Cell", "Holding", "Options", "Plan", "Problem", "make_plan", "parse_cell", "problem",
           "schedule", "validate"]


@collector_paused()
def schedule(prob: Problem, scheduler: str = "list", options: Options | None = None) -> Plan:
    """Return the plan of ``prob`` by the named scheduler, checked by the validator.

    Raises :class:`InputError` for an unknown scheduler name and
    :class:`~atsg.errors.PlanViolationError` if the scheduler broke a constraint (a bug, never expected).
    """
    fn = SCHEDULERS.get(scheduler)
    if fn is None:
        raise InputError(f"unknown scheduler {scheduler!r}; choose from {', '.join(SCHEDULERS)}")
    plan = expand(prob, fn(prob, options or Options()), scheduler)
    validate(prob, plan)
    return plan


@collector_paused()
def make_plan(graph: Atsg, cell: Cell, scheduler: str = "list", options: Options | None = None) -> Plan:
    """Return the validated plan of ``graph`` in ``cell`` by the named scheduler."""
    return schedule(problem(graph, cell), scheduler, options)
