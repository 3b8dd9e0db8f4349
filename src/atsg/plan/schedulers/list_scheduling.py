"""Greedy list scheduling with critical-path priority: fast enough for 100,000 tasks, O(n log n).

Time advances to the moment the first arm is free; the tasks whose predecessors have all ended by then are
*ready*. Ready tasks wait in one heap per tool (per tool pair with ``holding: arm``), highest priority
first, where a task's priority is its *tail*: the longest chain of work from its start to the end, the
critical-path priority. Of the heads of those few heaps, the task that can start soonest goes next, to the
arm (arm pair) that can start it soonest, where a start that needs a tool change counts one change time
later than it is: so the arm already carrying the right tool is preferred, and an arm changes tools only
when that still gets the work done sooner. Ties go to the higher priority. An arm thus keeps its tool while
ready work for it remains, which batches work by tool across sub-assemblies and keeps tool changes, and the
makespan, down. Each task costs O(log n) plus a look at every tool heap and every arm.
"""

from __future__ import annotations

import heapq

from ..cell import Holding
from ..schedule import Arms, Options, Schedule
from ..tasks import Problem


def schedule(problem: Problem, options: Options) -> Schedule:
    """Return the list schedule of ``problem`` (``options`` are not used)."""
    tasks = problem.tasks
    tails = problem.tails
    succs = problem.succs
    arms = Arms(problem)
    arm_mode = problem.cell.holding is Holding.ARM
    group = [(t.tool, t.holding_tool if arm_mode else "") for t in tasks]
    waiting = [len(t.preds) for t in tasks]
    ready_at = [0] * len(tasks)
    pending: list[tuple[int, int, int]] = [(0, -tails[i], i) for i in range(len(tasks)) if not waiting[i]]
    heapq.heapify(pending)
    ready: dict[tuple[str, str], list[tuple[int, int]]] = {}
    count = 0  # ready tasks
    now = 0
    for _ in range(len(tasks)):
        now = max(now, min(arms.free))
        if not count and pending[0][0] > now:
            now = pending[0][0]
        while pending and pending[0][0] <= now:
            _, prio, i = heapq.heappop(pending)
            heapq.heappush(ready.setdefault(group[i], []), (prio, i))
            count += 1
        best: tuple[int, int, int, int, int, int | None] | None = None
        for heap in ready.values():
            if heap:
                prio, i = heap[0]
                start, worker, holder, cost = arms.best(tasks[i], ready_at[i])
                key = (cost, prio, i, start, worker, holder)
                if best is None or key[:3] < best[:3]:
                    best = key
        assert best is not None
        _, _, i, start, worker, holder = best
        heapq.heappop(ready[group[i]])
        count -= 1
        end = arms.assign(tasks[i], start, worker, holder)
        for j in succs[i]:
            waiting[j] -= 1
            if end > ready_at[j]:
                ready_at[j] = end
            if not waiting[j]:
                heapq.heappush(pending, (ready_at[j], -tails[j], j))
    return arms.schedule()
