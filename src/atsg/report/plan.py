"""A plan as the report shows it: one lane of timed steps per arm, and the figures plan.json states.

The plan comes as the planner's own :class:`~atsg.plan.timeline.Plan` (read from ``plan.json`` by
:func:`atsg.plan.plan_json.load`, which knows its one versioned shape); steps link to ATSG units by id.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..plan.timeline import Plan


@dataclass(frozen=True, slots=True)
class Step:
    start: float
    end: float
    kind: str  # the primitive: pick, move, motion, change_tool, ...
    label: str  # what to print on its bar: the motion's own name for a motion primitive
    part: str
    target: str
    tool: str
    unit: str | None


@dataclass(frozen=True, slots=True)
class Lane:
    arm: str
    steps: tuple[Step, ...]


@dataclass(frozen=True, slots=True)
class PlanView:
    """A plan as the report shows it: one lane per arm, its makespan, and the figures it reports."""

    lanes: tuple[Lane, ...]
    makespan: float
    summary: tuple[tuple[str, str], ...]
    tools: tuple[str, ...]
    skipped: int = 0  # steps that could not be shown (none, from a plan the planner's reader accepted)


def _scalar(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _summary(plan: Plan) -> tuple[tuple[str, str], ...]:
    """The plan's product, cell, holding and scheduler, then its metrics as plan.json writes them (per-arm
    figures on one line); unset ones (no proof, no status) are left out."""
    from ..plan import plan_json

    out = [("product", plan.product), ("cell", plan.cell), ("holding", plan.holding.value),
           ("scheduler", plan.scheduler)]
    for k, v in plan_json.metrics(plan).items():
        if isinstance(v, dict):
            flat = [f"{a} {_scalar(x)}" for a, x in v.items()]
            if flat:
                out.append((k, ", ".join(flat)))
        elif v is not None and v != "":
            out.append((k, _scalar(v)))
    return tuple(out[:24])


def plan_view(plan: Plan, units: frozenset[str]) -> PlanView | None:
    """Return the report's view of ``plan`` (steps of units not in ``units`` link to none), or ``None``
    when it has no step at all."""
    from ..plan.cell import seconds
    from ..plan.timeline import Kind

    lanes: list[Lane] = []
    for lane in plan.lanes:
        steps = [Step(seconds(p.start), seconds(p.end), p.kind.value,
                      (p.motion if p.kind is Kind.MOTION else "") or p.kind.value, p.part, p.target, p.tool,
                      p.unit if p.unit in units else None) for p in lane.primitives]
        steps.sort(key=lambda s: (s.start, s.end))
        lanes.append(Lane(lane.arm, tuple(steps)))
    if not any(lane.steps for lane in lanes):
        return None
    makespan = max(s.end for lane in lanes for s in lane.steps)
    tools = tuple(sorted({s.tool for lane in lanes for s in lane.steps if s.tool}))
    return PlanView(tuple(lanes), makespan, _summary(plan), tools)
