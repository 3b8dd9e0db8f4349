"""A robot plan: per arm, a timeline of primitives; and the figures that say how good it is.

:func:`expand` turns a scheduler's :class:`~atsg.plan.schedule.Schedule` into a :class:`Plan`: each slot
becomes ``pick, move, motion, release`` (or one ``hold`` for the arm that holds the main assembly), after a
``change_tool`` when the arm carries another tool. :func:`measure` computes makespan, tool changes and idle
time per arm, and compares the makespan with the lower bound max(critical path, total work / arms).
The validator reads only a :class:`Plan`, never a :class:`Schedule`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

from .cell import Holding
from .schedule import Role, Schedule
from .tasks import Problem, Task


class Kind(StrEnum):
    CHANGE_TOOL = "change_tool"
    PICK = "pick"
    MOVE = "move"
    MOTION = "motion"
    RELEASE = "release"
    HOLD = "hold"


WORK_KINDS = (Kind.PICK, Kind.MOVE, Kind.MOTION, Kind.RELEASE)


class Primitive(NamedTuple):
    """One robot primitive in ticks. ``unit`` is the task it serves (a tool change: the task after it);
    ``tool`` is the tool the arm carries while doing it (after the change, for ``change_tool``).

    A NamedTuple: immutable like the frozen dataclasses, and five times cheaper to create, which counts at
    half a million primitives for 100,000 units.
    """

    kind: Kind
    start: int
    end: int
    unit: str
    tool: str
    part: str = ""
    part_instance: int | None = None
    target: str = ""
    target_node: str = ""
    motion: str = ""


@dataclass(frozen=True, slots=True)
class Lane:
    arm: str
    start_tool: str
    primitives: tuple[Primitive, ...]


@dataclass(frozen=True, slots=True)
class Metrics:
    """How good a plan is. Times in ticks; ``bound`` is the best lower bound known (ours or the solver's)."""

    makespan: int
    lower_bound: float
    critical_path: int
    total_work: int
    tool_changes: tuple[int, ...]  # per lane
    idle: tuple[int, ...]  # per lane: makespan minus the time the arm is busy
    bound: float
    optimal: bool | None = None
    solve_time: float = 0.0
    status: str = ""

    @property
    def ratio(self) -> float:
        """Makespan over the lower bound max(critical path, total work / arms); 1.0 is unbeatable."""
        return self.makespan / self.lower_bound if self.lower_bound > 0 else 1.0

    @property
    def gap(self) -> float:
        """How far the makespan may be above the optimum: (makespan - best bound) / makespan."""
        return max(0.0, (self.makespan - self.bound) / self.makespan) if self.makespan > 0 else 0.0


@dataclass(frozen=True, slots=True)
class Plan:
    product: str
    cell: str
    holding: Holding
    scheduler: str
    lanes: tuple[Lane, ...]
    metrics: Metrics
    critical: tuple[str, ...] = ()  # the units of one longest precedence chain


def work_primitives(task: Task, start: int) -> tuple[Primitive, ...]:
    """Return the four primitives of ``task`` done by its working arm from ``start``."""
    out: list[Primitive] = []
    t = start
    for kind, d in ((Kind.PICK, task.pick), (Kind.MOVE, task.move), (Kind.MOTION, task.motion_time),
                    (Kind.RELEASE, task.release)):
        out.append(Primitive(kind, t, t + d, task.unit, task.tool, task.part, task.part_instance, task.main,
                             task.target_node, task.motion if kind is Kind.MOTION else ""))
        t += d
    return tuple(out)


def hold_primitive(task: Task, start: int) -> Primitive:
    """Return the primitive of the arm that holds ``task``'s main assembly from pick to release."""
    return Primitive(Kind.HOLD, start, start + task.duration, task.unit, task.holding_tool, task.part,
                     task.part_instance, task.main, task.target_node)


def expand(problem: Problem, schedule: Schedule, scheduler: str) -> Plan:
    """Return the plan of ``schedule``: primitives per arm, tool changes inserted, measured."""
    cell = problem.cell
    tasks = problem.tasks
    lanes: list[Lane] = []
    for arm, slots in zip(cell.arms, schedule.lanes, strict=True):
        tool = arm.start_tool
        prims: list[Primitive] = []
        for slot in slots:
            task = tasks[slot.task]
            need = task.tool if slot.role is Role.WORK else task.holding_tool
            if need != tool:
                prims.append(Primitive(Kind.CHANGE_TOOL, slot.start - cell.tool_change, slot.start, task.unit, need))
                tool = need
            if slot.role is Role.WORK:
                prims.extend(work_primitives(task, slot.start))
            else:
                prims.append(hold_primitive(task, slot.start))
        lanes.append(Lane(arm.name, arm.start_tool, tuple(prims)))
    metrics = measure(problem, lanes, schedule.optimal, schedule.solver_bound, schedule.solve_time,
                      schedule.status)
    critical = tuple(tasks[i].unit for i in problem.critical)
    return Plan(problem.product, cell.name, cell.holding, scheduler, tuple(lanes), metrics, critical)


def measure(problem: Problem, lanes: list[Lane] | tuple[Lane, ...], optimal: bool | None = None,
            solver_bound: float = 0.0, solve_time: float = 0.0, status: str = "") -> Metrics:
    """Return the figures of a plan's ``lanes``: makespan, tool changes and idle time per arm, and bounds."""
    makespan = max((p.end for lane in lanes for p in lane.primitives), default=0)
    changes = tuple(sum(1 for p in lane.primitives if p.kind is Kind.CHANGE_TOOL) for lane in lanes)
    idle = tuple(makespan - sum(p.end - p.start for p in lane.primitives) for lane in lanes)
    bound = max(problem.lower_bound, solver_bound)
    if optimal:
        bound = float(makespan)
    return Metrics(makespan, problem.lower_bound, problem.critical_path, problem.total_work, changes, idle, bound,
                   optimal, solve_time, status)
