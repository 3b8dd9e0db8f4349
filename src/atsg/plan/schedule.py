"""What a scheduler returns: for each arm, the tasks it carries out in order and when each starts.

A :class:`Schedule` is deliberately thin (task, role, start); :func:`atsg.plan.timeline.expand` turns it into
the robot primitives of a :class:`~atsg.plan.timeline.Plan`, inserting a tool change wherever an arm's next
task needs another tool. The change takes ``tool_change`` ticks right before the task starts, so a scheduler
must leave that much room after the arm's previous task: :class:`Arms` keeps that bookkeeping for the
schedulers that place tasks one at a time.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

from .cell import Holding
from .tasks import Problem, Task


class Role(StrEnum):
    WORK = "work"  # picks, moves, joins and releases the part, with the task's tool
    HOLD = "hold"  # holds the main assembly for the whole task, with the holding tool (``holding: arm``)


class Slot(NamedTuple):
    """One task on one arm. A NamedTuple, as cheap to create as a value gets (there is one per task)."""

    task: int
    role: Role
    start: int  # ticks: when the task's pick starts (its tool change, if any, ends then)


@dataclass(frozen=True, slots=True)
class Schedule:
    """Per arm (in the cell's order) the slots it runs, in order; what the solver proved, if anything."""

    lanes: tuple[tuple[Slot, ...], ...]
    optimal: bool | None = None  # None: a heuristic, which proves nothing
    solver_bound: float = 0.0  # a lower bound on the makespan proved by the solver (ticks)
    solve_time: float = 0.0  # seconds
    status: str = ""


@dataclass(frozen=True, slots=True)
class Options:
    time_limit: float = 10.0  # seconds, for solvers
    workers: int = 2  # solver threads: the machine is shared
    seed: int = 0


Scheduler = Callable[[Problem, Options], Schedule]


class Arms:
    """The state of every arm while tasks are placed one by one: when it is free, which tool it carries."""

    def __init__(self, problem: Problem) -> None:
        cell = problem.cell
        self.problem = problem
        self.change = cell.tool_change
        self.free = [0] * len(cell.arms)
        self.tool = [a.start_tool for a in cell.arms]
        self.lanes: list[list[Slot]] = [[] for _ in cell.arms]
        self.arm_mode = cell.holding is Holding.ARM
        self._carriers: dict[str, tuple[int, ...]] = {}

    def carriers(self, tool: str) -> tuple[int, ...]:
        found = self._carriers.get(tool)
        if found is None:
            found = self._carriers[tool] = self.problem.cell.carriers(tool)
        return found

    def _earliest(self, arm: int, tool: str) -> tuple[int, int]:
        """Return when ``arm`` could start a task needing ``tool``, and whether it must change tools."""
        if self.tool[arm] == tool:
            return self.free[arm], 0
        return self.free[arm] + self.change, 1

    def best(self, task: Task, ready: int, *, first_only: bool = False) -> tuple[int, int, int | None, int]:
        """Return ``(start, worker, holder, cost)`` for ``task``, not before ``ready``, at the least cost.

        The cost is the start plus one more tool-change time per change the choice needs: a change ties up
        its arm, so an arm already carrying the right tool is preferred unless another can start earlier by
        more than the change itself. Ties go to fewer changes, then to the earlier arm. ``first_only``
        restricts the choice to the first able arm(s): a one-arm robot's order.
        """
        workers = self.carriers(task.tool)
        if first_only:
            workers = workers[:1]
        best: tuple[int, int, int, int, int] | None = None
        if not self.arm_mode:
            for w in workers:
                s, c = self._earliest(w, task.tool)
                s = max(ready, s)
                key = (s + c * self.change, c, w, -1, s)
                if best is None or key < best:
                    best = key
        else:
            for w in workers:
                sw, cw = self._earliest(w, task.tool)
                for h in self.carriers(task.holding_tool):
                    if h == w:
                        continue
                    sh, ch = self._earliest(h, task.holding_tool)
                    s = max(ready, sw, sh)
                    key = (s + (cw + ch) * self.change, cw + ch, w, h, s)
                    if best is None or key < best:
                        best = key
                if first_only and best is not None:
                    break
        assert best is not None  # problem() checked that an arm (and a holding arm) exists for every task
        cost, _, w, h, start = best
        return start, w, (h if h >= 0 else None), cost

    def assign(self, task: Task, start: int, worker: int, holder: int | None) -> int:
        """Place ``task`` on its arm(s) at ``start``; return when it ends."""
        end = start + task.duration
        self.lanes[worker].append(Slot(task.num, Role.WORK, start))
        self.free[worker] = end
        self.tool[worker] = task.tool
        if holder is not None:
            self.lanes[holder].append(Slot(task.num, Role.HOLD, start))
            self.free[holder] = end
            self.tool[holder] = task.holding_tool
        return end

    def schedule(self, status: str = "") -> Schedule:
        """Return the slots placed so far as a :class:`Schedule` (a heuristic's: it proves nothing)."""
        return Schedule(tuple(tuple(lane) for lane in self.lanes), status=status)
