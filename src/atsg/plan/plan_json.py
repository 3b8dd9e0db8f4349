"""``plan.json``: a robot plan as a versioned JSON document (schema ``atsg-plan/1``), written and read back.

Times are seconds (to the millisecond). Per arm, ``timeline`` lists the primitives with start, end, part,
target and tool; ``metrics`` holds makespan, tool changes and idle time per arm, the lower bound and the
ratio to it; ``tasks`` repeats each unit's needs and predecessors for readers (the validator rebuilds them
from the ATSG and the cell instead). ``load(dump(p))`` gives back the timelines exactly (the bounds to the
millisecond); a hand-edited file goes to the validator.
"""

from __future__ import annotations

import json
from typing import Any

import orjson

from ..errors import FileFormatError
from ..io.files import check_schema
from .cell import Holding, seconds, ticks
from .tasks import Problem
from .timeline import Kind, Lane, Metrics, Plan, Primitive

SCHEMA = "atsg-plan/1"


def _prim(p: Primitive) -> dict[str, Any]:
    out: dict[str, Any] = {"kind": p.kind.value, "start": seconds(p.start), "end": seconds(p.end),
                           "unit": p.unit, "tool": p.tool}
    if p.kind is not Kind.CHANGE_TOOL:
        out.update(part=p.part, part_instance=p.part_instance, target=p.target, target_node=p.target_node)
    if p.kind is Kind.MOTION:
        out["motion"] = p.motion
    return out


def dump(plan: Plan, problem: Problem | None = None) -> dict[str, Any]:
    """Return the JSON value of ``plan``; with ``problem``, also the tasks it schedules."""
    out: dict[str, Any] = {
        "schema": SCHEMA,
        "product": plan.product,
        "cell": plan.cell,
        "holding": plan.holding.value,
        "scheduler": plan.scheduler,
        "metrics": metrics(plan),
        "critical_path": list(plan.critical),
        "arms": [{"arm": lane.arm, "start_tool": lane.start_tool, "timeline": [_prim(p) for p in lane.primitives]}
                 for lane in plan.lanes],
    }
    if problem is not None:
        tasks = problem.tasks
        out["tasks"] = [{"unit": t.unit, "motion": t.motion, "part": t.part, "part_instance": t.part_instance,
                         "target": t.main, "tool": t.tool, "holding_tool": t.holding_tool,
                         "duration": seconds(t.duration), "after": [tasks[p].unit for p in t.preds]}
                        for t in tasks]
    return out


def metrics(plan: Plan) -> dict[str, Any]:
    """Return plan.json's ``metrics``: the figures in seconds, ratios rounded, per-arm figures by arm."""
    m = plan.metrics
    names = [lane.arm for lane in plan.lanes]
    return {
        "makespan": seconds(m.makespan),
        "lower_bound": seconds(m.lower_bound),
        "critical_path": seconds(m.critical_path),
        "total_work": seconds(m.total_work),
        "ratio": round(m.ratio, 4),
        "bound": seconds(m.bound),
        "gap": round(m.gap, 4),
        "optimal": m.optimal,
        "solve_time": round(m.solve_time, 3),
        "status": m.status,
        "tool_changes": dict(zip(names, m.tool_changes, strict=True)),
        "idle": {a: seconds(t) for a, t in zip(names, m.idle, strict=True)},
    }


def dumps(plan: Plan, problem: Problem | None = None) -> str:
    """Return ``plan.json``'s text: indented when small enough to read, compact when large."""
    value = dump(plan, problem)
    if sum(len(lane.primitives) for lane in plan.lanes) <= 5000:
        return json.dumps(value, indent=1) + "\n"
    # The same JSON values, compact, by orjson: several times faster on the 85 MB of a 100,000-unit plan.
    return orjson.dumps(value, option=orjson.OPT_APPEND_NEWLINE).decode()


def _load_prim(p: dict[str, Any]) -> Primitive:
    instance = p.get("part_instance")
    if instance is not None and (not isinstance(instance, int) or isinstance(instance, bool)):
        raise TypeError(f"part_instance must be an integer, not {instance!r}")
    for key in ("start", "end"):
        if not isinstance(p[key], int | float) or isinstance(p[key], bool):
            raise TypeError(f"{key} must be a number of seconds, not {p[key]!r}")
    texts = [p[k] if k in ("unit", "tool") else p.get(k, "") for k in ("unit", "tool", "part", "target",
                                                                      "target_node", "motion")]
    if not all(isinstance(x, str) for x in texts):
        raise TypeError("unit, tool, part, target, target_node and motion must be strings")
    unit, tool, part, target, node, motion = texts
    return Primitive(Kind(p["kind"]), ticks(p["start"]), ticks(p["end"]), unit, tool, part, instance, target,
                     node, motion)


def load(data: Any) -> Plan:
    """Return the :class:`Plan` of a parsed ``plan.json``; raise if it is not one, or of another version."""
    data = check_schema(data, SCHEMA, "a plan.json")
    try:
        m = data["metrics"]
        lanes = tuple(Lane(a["arm"], a["start_tool"], tuple(_load_prim(p) for p in a["timeline"]))
                      for a in data["arms"])
        changes = m["tool_changes"]
        idle = m["idle"]
        metrics = Metrics(ticks(m["makespan"]), m["lower_bound"] * 1000, ticks(m["critical_path"]),
                          ticks(m["total_work"]), tuple(changes.get(lane.arm, -1) for lane in lanes),
                          tuple(ticks(idle.get(lane.arm, 0)) for lane in lanes), m["bound"] * 1000, m["optimal"],
                          m["solve_time"], m["status"])
        return Plan(data["product"], data["cell"], Holding(data["holding"]), data["scheduler"], lanes, metrics,
                    tuple(data["critical_path"]))
    except KeyError as exc:
        raise FileFormatError(f"not a plan.json: missing field {exc.args[0]!r}") from None
    except (TypeError, ValueError, AttributeError) as exc:
        raise FileFormatError(f"not a plan.json: {exc}") from None
