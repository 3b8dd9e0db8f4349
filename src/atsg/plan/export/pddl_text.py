"""PDDL: a domain and a problem any classical planner can take, and the plan as a PDDL action sequence.

The domain is STRIPS with typing and action costs (``:strips :typing :action-costs``): the ATSG's object
nodes are objects; an ``assemble`` action consumes the unit's two input nodes (``available``) and makes its
output available, with an arm that carries the unit's tool, so precedence needs no extra predicate: a unit
can only run once the units that built its inputs have. ``change-tool`` swaps an arm's tool for another it
may carry. With ``holding: arm`` a second, different arm must carry the holding tool.

Each action costs its duration in milliseconds, so a cost-optimal plan minimises the total robot time (PDDL
2.1 durations and makespans are left to temporal planners; ``plan.json`` has the timed plan). Action costs
must be constants here: a cost read from a per-unit function would need ``:numeric-fluents``, which planners
such as Fast Downward refuse. So there is one ``assemble-<ms>ms`` action per distinct unit duration, each
unit marked ``(lasts-<ms>ms ?u)``; the domain is written for its problem. The goal is every node no unit
consumes: the finished product.
"""

from __future__ import annotations

import re

from ..cell import Holding
from ..tasks import Problem
from ..timeline import Kind, Plan

DOMAIN = "atsg-assembly"


def name(prefix: str, text: str) -> str:
    """Return ``text`` as a PDDL name: lower case, letters, digits, ``-`` and ``_``, after ``prefix``."""
    return prefix + re.sub(r"[^a-z0-9_-]", "_", text.lower())


def _assemble(ms: int, holding: Holding) -> str:
    held = holding is Holding.ARM
    params = "?a - arm ?t - tool " + ("?h - arm ?ht - tool " if held else "") + "?u - unit ?main ?part ?out - node"
    hold = "\n                       (holds-with ?u ?ht) (carries ?h ?ht) (other-arm ?a ?h)" if held else ""
    return f"""  (:action assemble-{ms}ms
    :parameters ({params})
    :precondition (and (lasts-{ms}ms ?u) (joins ?u ?main ?part ?out) (uses ?u ?t) (carries ?a ?t){hold}
                       (available ?main) (available ?part))
    :effect (and (not (available ?main)) (not (available ?part)) (available ?out) (done ?u)
                 (increase (total-cost) {ms})))"""


def spans(prob: Problem) -> list[int]:
    """Return the distinct task durations (ms): one ``assemble`` action each."""
    return sorted({t.duration for t in prob.tasks})


def domain(prob: Problem) -> str:
    """Return the domain for ``prob``'s cell (its holding, its tool-change time, its task durations)."""
    lasts = "".join(f"\n    (lasts-{ms}ms ?u - unit)" for ms in spans(prob))
    actions = "\n".join(_assemble(ms, prob.holding) for ms in spans(prob))
    return f"""; An ATSG as a planning domain (atsg plan); cell {prob.cell.name}, holding: {prob.holding.value}
(define (domain {DOMAIN})
  (:requirements :strips :typing :action-costs)
  (:types arm tool unit node)
  (:predicates
    (carries ?a - arm ?t - tool)
    (can-carry ?a - arm ?t - tool)
    (other-tool ?x - tool ?y - tool)
    (other-arm ?x - arm ?y - arm)
    (uses ?u - unit ?t - tool)
    (holds-with ?u - unit ?t - tool)
    (joins ?u - unit ?main - node ?part - node ?out - node)
    (available ?n - node)
    (done ?u - unit){lasts})
  (:functions (total-cost) - number)
  (:action change-tool
    :parameters (?a - arm ?from - tool ?to - tool)
    :precondition (and (carries ?a ?from) (can-carry ?a ?to) (other-tool ?from ?to))
    :effect (and (not (carries ?a ?from)) (carries ?a ?to) (increase (total-cost) {prob.cell.tool_change})))
{actions})
"""


def problem(prob: Problem) -> str:
    """Return the PDDL problem of ``prob``: its arms, tools, units and nodes, the start state and the goal."""
    cell = prob.cell
    tasks = prob.tasks
    arms = [name("arm-", a.name) for a in cell.arms]
    tools = sorted({t for a in cell.arms for t in a.tools} | {t.tool for t in tasks} | {t.holding_tool for t in tasks})
    tool = {t: name("tool-", t) for t in tools}
    produced = {t.output_node for t in tasks}
    consumed = {n for t in tasks for n in (t.target_node, t.part_node)}
    nodes = sorted(produced | consumed, key=lambda n: (len(n), n))
    node = {n: name("", n) for n in nodes}
    init: list[str] = ["(= (total-cost) 0)"]
    for a, arm in zip(arms, cell.arms, strict=True):
        init.append(f"(carries {a} {tool[arm.start_tool]})")
        init.extend(f"(can-carry {a} {tool[t]})" for t in arm.tools)
    init.extend(f"(other-tool {tool[x]} {tool[y]})" for x in tools for y in tools if x != y)
    init.extend(f"(other-arm {x} {y})" for x in arms for y in arms if x != y)
    init.extend(f"(available {node[n]})" for n in nodes if n not in produced)
    for t in tasks:
        u = name("", t.unit)
        init.append(f"(joins {u} {node[t.target_node]} {node[t.part_node]} {node[t.output_node]})")
        init.append(f"(uses {u} {tool[t.tool]})")
        if cell.holding is Holding.ARM:
            init.append(f"(holds-with {u} {tool[t.holding_tool]})")
        init.append(f"(lasts-{t.duration}ms {u})")
    goal = [f"(available {node[n]})" for n in nodes if n in produced and n not in consumed]
    lines = [f"; {prob.product} in cell {cell.name} (atsg plan)",
             f"(define (problem {name('', prob.product)})", f"  (:domain {DOMAIN})", "  (:objects"]
    lines.append("    " + " ".join(arms) + " - arm")
    lines.append("    " + " ".join(tool.values()) + " - tool")
    if tasks:
        lines.append("    " + " ".join(name("", t.unit) for t in tasks) + " - unit")
        lines.append("    " + " ".join(node.values()) + " - node")
    lines.append("  )")
    lines.append("  (:init")
    lines.extend("    " + fact for fact in init)
    lines.append("  )")
    lines.append(f"  (:goal (and {' '.join(goal)}))" if goal else "  (:goal (and))")
    lines.append("  (:metric minimize (total-cost)))")
    return "\n".join(lines) + "\n"


def plan_actions(prob: Problem, plan: Plan) -> str:
    """Return ``plan`` as a sequential PDDL plan (one ground action a line, by start time, then its cost)."""
    cell = prob.cell
    tasks = {t.unit: t for t in prob.tasks}
    arm_mode = cell.holding is Holding.ARM
    holder = {p.unit: lane.arm for lane in plan.lanes for p in lane.primitives if p.kind is Kind.HOLD}
    steps: list[tuple[int, int, str]] = []
    cost = 0
    for lane in plan.lanes:
        a = name("arm-", lane.arm)
        tool = lane.start_tool
        for p in lane.primitives:
            if p.kind is Kind.CHANGE_TOOL:
                steps.append((p.start, 0, f"(change-tool {a} {name('tool-', tool)} {name('tool-', p.tool)})"))
                cost += cell.tool_change
                tool = p.tool
            elif p.kind is Kind.PICK:
                t = tasks[p.unit]
                args = f"{name('', t.unit)} {name('', t.target_node)} {name('', t.part_node)} {name('', t.output_node)}"
                if arm_mode:
                    h = holder[t.unit]
                    tools = f"{name('tool-', t.tool)} {name('arm-', h)} {name('tool-', t.holding_tool)}"
                else:
                    tools = name("tool-", t.tool)
                act = f"(assemble-{t.duration}ms {a} {tools} {args})"
                steps.append((p.start, 1 + t.num, act))
                cost += t.duration
    steps.sort()
    return "\n".join(s for _, _, s in steps) + f"\n; cost = {cost} (ms of robot time)\n"
