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

One greedy pass is a heuristic that a single unlucky choice early on can cost dearly on a small instance.
So, up to :data:`MULTI_RULE_TASKS` tasks, the greedy runs several times (:func:`_rules`): with well-known
priority rules (critical path; critical path then most successors; most successors; longest processing time;
critical path plus duration), tool-change penalties, task choice by start or by priority, and a lookahead
that lets a pass wait for an urgent task about to be ready; then with seeded jitter on the critical-path
priorities. It keeps the plan with the smallest makespan, then the fewest tool changes. The first pass is
the plain one above, so the result is never worse than it; the passes are capped by :data:`PASS_BUDGET`
tasks in all, so a 5,000-task instance takes well under a second. Deterministic (seed 0). Larger instances
get the plain pass only.
"""

from __future__ import annotations

import heapq
import itertools
import random
from collections.abc import Iterator, Sequence
from typing import NamedTuple

from ..cell import Holding
from ..schedule import Arms, Options, Role, Schedule
from ..tasks import Problem

MULTI_RULE_TASKS = 5000  # above this, one pass: 100,000 tasks stay at about a second
PASS_BUDGET = 50_000  # tasks placed over all passes (about 0.6 s), so passes = this // tasks, at most:
MAX_PASSES = 800
PENALTIES = (1, 0, 2)  # tool-change penalties tried, the single pass's first
LOOKAHEADS = (0, 2, 1, 4)  # how far ahead (in tool-change times) a pass may look for tasks about to be ready
JITTER = 0.2  # perturbed passes scale each critical-path priority by a seeded factor in [1 - JITTER, 1 + JITTER]


class Rule(NamedTuple):
    """One greedy pass's settings: see :func:`greedy`."""

    prio: Sequence[int]
    penalty: int
    urgent: bool
    lookahead: int  # in tool-change times


def schedule(problem: Problem, options: Options) -> Schedule:
    """Return the best list schedule of ``problem`` over the rules (``options`` are not used).

    Best is smallest makespan, then fewest tool changes (then the earliest rule): the figures every
    schedule is judged by. The first rule is the plain critical-path pass, so the result is never worse than
    it. Above :data:`MULTI_RULE_TASKS` tasks only that pass runs, to stay O(n log n) and fast.
    """
    n = len(problem.tasks)
    change = problem.cell.tool_change
    passes = 1 if n > MULTI_RULE_TASKS else max(1, min(MAX_PASSES, PASS_BUDGET // max(1, n)))
    best: Schedule | None = None
    best_key = (0, 0)
    for rule in itertools.islice(_rules(problem), passes):
        cand = greedy(problem, rule.prio, rule.penalty, urgent=rule.urgent, lookahead=rule.lookahead * change)
        key = _figures(problem, cand)
        if best is None or key < best_key:
            best, best_key = cand, key
    assert best is not None
    return best


def _rules(problem: Problem) -> Iterator[Rule]:
    """Yield the passes' settings, the plain critical-path pass first, then the classic rules, then jitter.

    The classic priority rules: critical path; critical path then most successors (all descendants, by
    bitsets); most successors; longest processing time; critical path plus duration; each with every
    penalty, task choice and lookahead. Then, without end, critical path scaled by seeded random factors
    (seed 0: deterministic), which breaks the near-ties a small instance's fate hangs on.
    """
    n = len(problem.tasks)
    tails = problem.tails
    yield Rule(tails, 1, False, 0)
    desc = [0] * n
    for i in reversed(problem.order):
        bits = 0
        for j in problem.succs[i]:
            bits |= desc[j] | (1 << j)
        desc[i] = bits
    succ = [d.bit_count() for d in desc]
    dur = [t.duration for t in problem.tasks]
    top = max(tails, default=0) + 1
    prios: list[Sequence[int]] = [
        tails,
        [tails[i] * (n + 1) + succ[i] for i in range(n)],
        [succ[i] * top + tails[i] for i in range(n)],
        [dur[i] * top + tails[i] for i in range(n)],
        [tails[i] + dur[i] for i in range(n)],
    ]
    for look in LOOKAHEADS:
        for prio in prios:
            for penalty in PENALTIES:
                for urgent in (False, True):
                    yield Rule(prio, penalty, urgent, look)
    rng = random.Random(0)
    for k in itertools.count():
        jittered = [round(t * rng.uniform(1 - JITTER, 1 + JITTER)) for t in tails]
        yield Rule(jittered, PENALTIES[k % 3], bool(k // 3 % 2), LOOKAHEADS[k // 6 % 4])


def _figures(problem: Problem, sched: Schedule) -> tuple[int, int]:
    """Return ``(makespan, tool changes)`` of ``sched``: what the rules are compared by, smaller better."""
    tasks = problem.tasks
    makespan = 0
    changes = 0
    for arm, lane in zip(problem.cell.arms, sched.lanes, strict=True):
        tool = arm.start_tool
        for slot in lane:
            task = tasks[slot.task]
            need = task.tool if slot.role is Role.WORK else task.holding_tool
            if need != tool:
                changes += 1
                tool = need
            makespan = max(makespan, slot.start + task.duration)
    return makespan, changes


def greedy(problem: Problem, prio: Sequence[int], penalty: int, *, urgent: bool = False,
           lookahead: int = 0) -> Schedule:
    """Return one greedy pass with priority ``prio`` (higher first) and tool-change ``penalty``.

    ``penalty`` is how many change times a needed tool change counts for when choosing the next task; the
    arm for a task is always chosen with one (see :meth:`Arms.best`). ``urgent`` picks the next task by
    priority first and (penalised) start second, the textbook list scheduler; otherwise start comes first.
    """
    tasks = problem.tasks
    succs = problem.succs
    arms = Arms(problem)
    change = problem.cell.tool_change
    arm_mode = problem.cell.holding is Holding.ARM
    group = [(t.tool, t.holding_tool if arm_mode else "") for t in tasks]
    waiting = [len(t.preds) for t in tasks]
    ready_at = [0] * len(tasks)
    pending: list[tuple[int, int, int]] = [(0, -prio[i], i) for i in range(len(tasks)) if not waiting[i]]
    heapq.heapify(pending)
    ready: dict[tuple[str, str], list[tuple[int, int]]] = {}
    count = 0  # ready tasks
    now = 0
    for _ in range(len(tasks)):
        now = max(now, min(arms.free))
        if not count and pending[0][0] > now:
            now = pending[0][0]
        while pending and pending[0][0] <= now + lookahead:
            _, p, i = heapq.heappop(pending)
            heapq.heappush(ready.setdefault(group[i], []), (p, i))
            count += 1
        best: tuple[int, int, int, int, int, int | None] | None = None
        for heap in ready.values():
            if heap:
                p, i = heap[0]
                start, worker, holder, cost = arms.best(tasks[i], ready_at[i])
                if penalty != 1 and change:
                    cost = start + penalty * (cost - start)
                key = (p, cost, i, start, worker, holder) if urgent else (cost, p, i, start, worker, holder)
                if best is None or key[:3] < best[:3]:
                    best = key
        assert best is not None
        i, start, worker, holder = best[2:]
        heapq.heappop(ready[group[i]])
        count -= 1
        end = arms.assign(tasks[i], start, worker, holder)
        for j in succs[i]:
            waiting[j] -= 1
            if end > ready_at[j]:
                ready_at[j] = end
            if not waiting[j]:
                heapq.heappush(pending, (ready_at[j], -prio[j], j))
    return arms.schedule()
