"""The plan validator: does a plan keep every constraint of its ATSG and its cell? (VAL for robot plans.)

It reads only the :class:`~atsg.plan.timeline.Plan` (as a scheduler wrote it, or as ``plan.json`` was edited
by hand) and the :class:`~atsg.plan.tasks.Problem` built from the ATSG and the cell, never a scheduler's own
data, so a scheduler cannot vouch for itself. The checks, in the order their violations are reported:

1. the plan is for this product and cell: every arm of the cell once, each starting with its start tool;
2. per arm, in time order: one primitive at a time (no overlap), a task's pick, move, motion and release
   back to back in that order with nothing between them, the tool the arm carries at every step (it starts
   with its start tool and only a ``change_tool`` changes it, to another tool the arm may carry, taking the
   cell's tool-change time);
3. every part instance picked once, every unit carried out exactly once with its own tool, part, target
   and the cell's durations, and with ``holding: arm`` held by another arm with the holding tool from
   pick to release (with ``fixture``, never);
4. precedence: a unit starts only after the units that built its inputs have ended;
5. the reported figures: tool changes per arm and the makespan match the timelines.
"""

from __future__ import annotations

from ..errors import PlanViolationError
from .cell import Holding, seconds
from .tasks import Problem
from .timeline import Kind, Lane, Plan, Primitive, measure

_NEXT = {Kind.PICK: Kind.MOVE, Kind.MOVE: Kind.MOTION, Kind.MOTION: Kind.RELEASE}
_NEXT_OF = frozenset(_NEXT.values())  # the kinds that must follow another of the same task


def _at(t: int) -> str:
    return f"{seconds(t):g} s"


def _what(p: Primitive) -> str:
    if p.kind is Kind.CHANGE_TOOL:
        return f"the tool change before {p.unit}" if p.unit else "a tool change"
    return f"{p.kind.value} of {p.unit}"


def _header(problem: Problem, plan: Plan) -> str | None:
    cell = problem.cell
    if plan.product != problem.product:
        return f"the plan is for product {plan.product!r}, the ATSG is {problem.product!r}"
    if plan.cell != cell.name:
        return f"the plan is for cell {plan.cell!r}, not {cell.name!r}"
    if plan.holding is not cell.holding:
        return f"the plan holds the main assembly by {plan.holding.value!r}, the cell by {cell.holding.value!r}"
    names = [lane.arm for lane in plan.lanes]
    for arm in cell.arms:
        if names.count(arm.name) != 1:
            return f"arm {arm.name!r} has {names.count(arm.name)} timelines; it needs exactly one"
    for lane in plan.lanes:
        found = next((a for a in cell.arms if a.name == lane.arm), None)
        if found is None:
            return f"arm {lane.arm!r} is not an arm of cell {cell.name!r} ({', '.join(cell.arm_names)})"
        if lane.start_tool != found.start_tool:
            return f"arm {lane.arm}: the plan starts it with {lane.start_tool!r}, the cell with {found.start_tool!r}"
    return None


def _lane(problem: Problem, lane: Lane, prims: list[Primitive]) -> str | None:
    """Check one arm's timeline in time order: overlap, task continuity, tools, tool-change time."""
    arm = next(a for a in problem.cell.arms if a.name == lane.arm)
    tool = arm.start_tool
    prev: Primitive | None = None
    change = problem.cell.tool_change
    for p in prims:
        fault = None
        expect = _NEXT.get(prev.kind) if prev is not None else None
        if p.start < 0:
            fault = "starts before time 0"
        elif p.end < p.start:
            fault = f"ends before it starts ({_at(p.end)})"
        elif prev is not None and p.start < prev.end:
            fault = f"starts before {_what(prev)} ends ({_at(prev.end)}): one task per arm at a time"
        elif prev is not None and expect is not None and (p.kind is not expect or p.unit != prev.unit):
            fault = f"comes between {prev.kind.value} and {expect.value} of {prev.unit}"
        elif expect is None and p.kind in _NEXT_OF:
            fault = f"is not preceded by the {Kind.PICK.value} of its part"
        elif p.kind is Kind.CHANGE_TOOL:
            if p.tool not in arm.tools:
                fault = f"cannot change to {p.tool!r}: the arm carries only {', '.join(arm.tools)}"
            elif p.tool == tool:
                fault = f"changes to {p.tool!r}, the tool the arm already carries"
            elif p.end - p.start != change:
                fault = f"takes {_at(p.end - p.start)}; the cell's tool change takes {_at(change)}"
            tool = p.tool
        elif p.tool != tool:
            fault = f"uses {p.tool!r}, but the arm carries {tool!r}: a tool change is missing"
        if fault is not None:
            return f"arm {lane.arm}: {_what(p)} at {_at(p.start)} {fault}"
        prev = p
    if prev is not None and prev.kind in _NEXT:
        return f"arm {lane.arm}: {_what(prev)} is the arm's last step; {_NEXT[prev.kind].value} is missing"
    return None


# One unit's work as found on an arm: (arm, pick, move, motion, release); the lane check made them contiguous.
_Work = tuple[str, Primitive, Primitive, Primitive, Primitive]


def _tasks(problem: Problem, work: dict[str, _Work], holds: dict[str, list[tuple[str, Primitive]]]) -> str | None:
    """Check every unit: done once, with its own tool, part, target and durations, held if it must be."""
    picked: dict[int, Primitive] = {}
    for unit, (_, pick, *_rest) in work.items():
        if pick.part_instance is not None:
            other = picked.get(pick.part_instance)
            if other is not None:
                return (f"part instance {pick.part_instance} is picked twice: by {other.unit} ({other.part}) and "
                        f"{unit} ({pick.part})")
            picked[pick.part_instance] = pick
    arm_mode = problem.holding is Holding.ARM
    for task in problem.tasks:
        got = work.get(task.unit)
        if got is None:
            return f"unit {task.unit} ({task.motion} {task.part} onto {task.main}) is never carried out"
        arm, pick, move, motion, release = got
        if pick.part != task.part or pick.part_instance != task.part_instance:
            return (f"unit {task.unit} picks {pick.part} instance {pick.part_instance}, but joins "
                    f"{task.part} instance {task.part_instance}: every part is used once")
        for p, want in ((pick, task.pick), (move, task.move), (motion, task.motion_time), (release, task.release)):
            if p.tool != task.tool:
                return f"unit {task.unit}: its {p.kind.value} uses {p.tool!r}; the unit needs {task.tool!r}"
            if p.target != task.main:
                return f"unit {task.unit}: its {p.kind.value} targets {p.target!r}, not {task.main!r}"
            if p.end - p.start != want:
                return f"unit {task.unit}: its {p.kind.value} takes {_at(p.end - p.start)}; the cell says {_at(want)}"
        if motion.motion != task.motion:
            return f"unit {task.unit}: the motion is {motion.motion!r}, not {task.motion!r}"
        held = holds.get(task.unit)
        if not arm_mode:
            if held:
                return f"unit {task.unit} is held by arm {held[0][0]}, but the cell holds assemblies in a fixture"
            continue
        if held is None or len(held) != 1:
            return f"unit {task.unit} is held by {len(held or ())} arms; with holding 'arm' it needs exactly one"
        by, h = held[0]
        if by == arm:
            return f"unit {task.unit}: arm {arm} cannot both hold the {task.main} and join the {task.part}"
        if h.tool != task.holding_tool:
            return f"unit {task.unit}: arm {by} holds with {h.tool!r}; the holding hand is {task.holding_tool!r}"
        if h.start > pick.start or h.end < release.end:
            return f"unit {task.unit}: arm {by} does not hold the {task.main} from pick to release"
    if len(work) != len(problem.tasks) or len(holds) > len(problem.tasks):
        known = problem.by_unit()
        for unit in list(work) + list(holds):
            if unit not in known:
                return f"unit {unit!r} is not a unit of the ATSG"
    return None


def _precedence(problem: Problem, work: dict[str, _Work], holds: dict[str, list[tuple[str, Primitive]]]) -> str | None:
    tasks = problem.tasks
    ends = [work[t.unit][4].end for t in tasks]
    for task in tasks:
        begin = work[task.unit][1].start
        if task.unit in holds:
            begin = min([begin] + [h.start for _, h in holds[task.unit]])
        for p in task.preds:
            if begin < ends[p]:
                return (f"unit {task.unit} starts at {_at(begin)}, before unit {tasks[p].unit}, which builds its "
                        f"input, ends at {_at(ends[p])}")
    return None


def violation(problem: Problem, plan: Plan) -> str | None:
    """Return the first constraint ``plan`` breaks, in words, or None when it keeps them all."""
    found = _header(problem, plan)
    if found:
        return found
    work: dict[str, _Work] = {}
    holds: dict[str, list[tuple[str, Primitive]]] = {}
    for lane in plan.lanes:
        prims = sorted(lane.primitives, key=lambda p: (p.start, p.end))
        found = _lane(problem, lane, prims)
        if found:
            return found
        for k, p in enumerate(prims):
            if p.kind is Kind.PICK:
                if p.unit in work:
                    return f"unit {p.unit} is carried out twice (arms {work[p.unit][0]} and {lane.arm})"
                work[p.unit] = (lane.arm, p, prims[k + 1], prims[k + 2], prims[k + 3])
            elif p.kind is Kind.HOLD:
                holds.setdefault(p.unit, []).append((lane.arm, p))
    found = _tasks(problem, work, holds) or _precedence(problem, work, holds)
    if found:
        return found
    actual = measure(problem, plan.lanes)
    if len(plan.metrics.tool_changes) != len(plan.lanes):
        return f"the plan reports tool changes for {len(plan.metrics.tool_changes)} arms, not {len(plan.lanes)}"
    for lane, said, counted in zip(plan.lanes, plan.metrics.tool_changes, actual.tool_changes, strict=True):
        if said != counted:
            return f"arm {lane.arm}: the plan reports {said} tool changes, its timeline has {counted}"
    if plan.metrics.makespan != actual.makespan:
        return (f"the plan reports a makespan of {_at(plan.metrics.makespan)}, its timelines end at "
                f"{_at(actual.makespan)}")
    return None


def validate(problem: Problem, plan: Plan) -> None:
    """Raise :class:`PlanViolationError` naming the first constraint ``plan`` breaks; return if it keeps all."""
    found = violation(problem, plan)
    if found is not None:
        raise PlanViolationError(found)
