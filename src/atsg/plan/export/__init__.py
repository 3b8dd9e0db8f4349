"""Exports of a plan for the tools robot people use, by format: each returns ``{file name: text}``.

    pddl   domain.pddl, problem.pddl (STRIPS + action costs) and plan.pddl (the plan as PDDL actions)
    bt     plan.bt.xml: a BehaviorTree.CPP v4 tree, one action node per primitive
    csv    plan.csv: one row per primitive
"""

from __future__ import annotations

from collections.abc import Callable

from ..tasks import Problem
from ..timeline import Plan
from . import behavior_tree, csv_table, pddl_text

Exporter = Callable[[Problem, Plan], dict[str, str]]


def _pddl(prob: Problem, plan: Plan) -> dict[str, str]:
    return {"domain.pddl": pddl_text.domain(prob), "problem.pddl": pddl_text.problem(prob),
            "plan.pddl": pddl_text.plan_actions(prob, plan)}


EXPORTERS: dict[str, Exporter] = {
    "pddl": _pddl,
    "bt": lambda prob, plan: {"plan.bt.xml": behavior_tree.xml(prob, plan)},
    "csv": lambda prob, plan: {"plan.csv": csv_table.table(prob, plan)},
}

__all__ = ["EXPORTERS", "Exporter"]
