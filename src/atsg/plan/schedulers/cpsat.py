"""OR-Tools CP-SAT: the optimal makespan (then the fewest tool changes), or the best found in the time limit.

The model, per task ``i`` with start ``s_i`` and duration ``d_i`` (pick to release):

- one optional interval per arm that may carry the task's tool (with ``holding: arm``, also one per arm
  that may carry the holding tool, in the holding role); exactly one arm per role, never both roles of a
  task on one arm; the intervals of an arm never overlap;
- sequence-dependent tool changes: two tasks needing different tools on one arm are at least a tool change
  apart, in one order or the other (the order is free unless precedence fixes it), and a task needing
  another tool than the arm starts with starts no earlier than one change. With one change time for every
  pair of tools this is exact: consecutive tasks get their change, and any others are further apart still;
- precedence ``s_j >= s_i + d_i``; the makespan is at least ``s_i + tail_i`` for every task, at least the
  total work over the arms, and at least each arm's work plus one change per tool it uses beyond its
  start tool. These bounds are what let the solver prove optimality quickly.

Phase 1 minimises the makespan. Phase 2 keeps that makespan and minimises the number of tool changes, which
needs each arm's order: it adds one circuit per arm (``AddCircuit`` through its chosen tasks, a depot node
starting and ending it), whose arcs between tasks of different tools count the changes. Both phases start
from a hint (the list schedule, then phase 1's), and phase 2 gets whatever time phase 1 leaves. The time
limit is CP-SAT's deterministic time, with its workers interleaved: the plan is reproducible. The result
says whether the makespan is proven optimal and carries the solver's lower bound. Pairs and arcs grow with
the square of the tasks, so above :data:`MAX_TASKS` the list schedule is returned as it is, saying so.
"""

from __future__ import annotations

import itertools
import time
from typing import Any

from ..cell import Holding
from ..schedule import Options, Role, Schedule, Slot
from ..tasks import Problem
from . import list_scheduling

MAX_TASKS = 400
WALL_CAP = 4.0  # wall-clock seconds per second of deterministic budget: a safety for a very slow machine

Key = tuple[int, Role, int]  # (task, role, arm)


def _ancestors(problem: Problem) -> list[int]:
    """Return, per task, the bit set of the tasks that must end before it starts."""
    anc = [0] * len(problem.tasks)
    for i in problem.order:
        for p in problem.tasks[i].preds:
            anc[i] |= anc[p] | (1 << p)
    return anc


class _Model:
    """The CP-SAT model of one problem; ``circuits`` adds the per-arm orders that count tool changes."""

    def __init__(self, problem: Problem, horizon: int, circuits: bool) -> None:
        from ortools.sat.python import cp_model

        self.problem = problem
        tasks, cell = problem.tasks, problem.cell
        n, change = len(tasks), cell.tool_change
        dur = [t.duration for t in tasks]
        anc = _ancestors(problem)
        m = self.m = cp_model.CpModel()
        self.start = [m.new_int_var(problem.heads[i], max(problem.heads[i], horizon - problem.tails[i]), f"s{i}")
                      for i in range(n)]
        start = self.start
        self.makespan = m.new_int_var(0, horizon, "makespan")
        for i in range(n):
            m.add(self.makespan >= start[i] + problem.tails[i])
            for p in tasks[i].preds:
                m.add(start[i] >= start[p] + dur[p])
        m.add(self.makespan * len(cell.arms) >= problem.total_work)

        roles = [Role.WORK] + ([Role.HOLD] if cell.holding is Holding.ARM else [])
        self.placed: dict[Key, tuple[Any, str]] = {}  # -> (literal, tool)
        self.arcs: dict[tuple[int, Key | None, Key | None], Any] = {}  # (arm, from, to), None = the depot
        self.changes: list[Any] = []
        for a, arm in enumerate(cell.arms):
            mine: list[tuple[Key, Any, str]] = []
            for i, t in enumerate(tasks):
                here = []
                for role in roles:
                    tool = t.tool if role is Role.WORK else t.holding_tool
                    if tool in arm.tools:
                        lit = m.new_bool_var(f"x{i}{role.value[0]}{a}")
                        self.placed[i, role, a] = (lit, tool)
                        mine.append(((i, role, a), lit, tool))
                        here.append(lit)
                        if tool != arm.start_tool and change:
                            m.add(start[i] >= change).only_enforce_if(lit)
                if len(here) > 1:
                    m.add_at_most_one(here)
            m.add_no_overlap([m.new_optional_fixed_size_interval_var(start[k[0]], dur[k[0]], lit, "")
                              for k, lit, _ in mine])
            for k, (ki, li, ti) in enumerate(mine):
                for kj, lj, tj in mine[k + 1:]:
                    i, j = ki[0], kj[0]
                    if ti == tj or i == j or not change:
                        continue
                    if anc[j] >> i & 1:
                        m.add(start[j] >= start[i] + dur[i] + change).only_enforce_if([li, lj])
                    elif anc[i] >> j & 1:
                        m.add(start[i] >= start[j] + dur[j] + change).only_enforce_if([li, lj])
                    else:
                        first = m.new_bool_var("")
                        m.add(start[j] >= start[i] + dur[i] + change).only_enforce_if([li, lj, first])
                        m.add(start[i] >= start[j] + dur[j] + change).only_enforce_if([li, lj, ~first])
            used = []
            for tool in {tool for _, _, tool in mine} - {arm.start_tool}:
                u = m.new_bool_var("")
                m.add_max_equality(u, [lit for _, lit, t in mine if t == tool])
                used.append(u)
            work = sum(dur[k[0]] * lit for k, lit, _ in mine)
            if circuits:
                arm_changes = self._circuit(a, arm.start_tool, mine, anc)
                m.add(sum(arm_changes) >= sum(used))
                m.add(self.makespan >= work + change * sum(arm_changes))
                self.changes += arm_changes
            else:
                m.add(self.makespan >= work + change * sum(used))
        for i in range(n):
            for role in roles:
                m.add_exactly_one(self.placed[k][0] for k in ((i, role, a) for a in range(len(cell.arms)))
                                  if k in self.placed)

    def _circuit(self, a: int, start_tool: str, mine: list[tuple[Key, Any, str]], anc: list[int]) -> list[Any]:
        """Add arm ``a``'s circuit; return the literals of its arcs that mean a tool change."""
        m, start, change = self.m, self.start, self.problem.cell.tool_change
        dur = [t.duration for t in self.problem.tasks]
        used = m.new_bool_var("")
        arcs: list[tuple[int, int, Any]] = [(0, 0, ~used)]
        changes: list[Any] = []
        for n1, (k1, l1, t1) in enumerate(mine, start=1):
            arcs.append((n1, n1, ~l1))
            for frm, to, key in ((0, n1, (a, None, k1)), (n1, 0, (a, k1, None))):
                lit = self.arcs[key] = m.new_bool_var("")
                arcs.append((frm, to, lit))
                if frm == 0 and t1 != start_tool:
                    changes.append(lit)
            for n2, (k2, _, t2) in enumerate(mine, start=1):
                if k2[0] == k1[0] or anc[k1[0]] >> k2[0] & 1:
                    continue  # one task, or the second must precede the first: no arc
                lit = self.arcs[a, k1, k2] = m.new_bool_var("")
                arcs.append((n1, n2, lit))
                setup = change if t1 != t2 else 0
                m.add(start[k2[0]] >= start[k1[0]] + dur[k1[0]] + setup).only_enforce_if(lit)
                if t1 != t2:
                    changes.append(lit)
        m.add_circuit(arcs)
        return changes

    def hint(self, lanes: tuple[tuple[Slot, ...], ...]) -> None:
        """Hint the model with a schedule: starts, arms and, with circuits, each arm's order."""
        m = self.m
        on: dict[tuple[int, Role], int] = {}
        starts: dict[int, int] = {}
        for a, lane in enumerate(lanes):
            for s in lane:
                starts[s.task] = s.start  # both roles of a task share its start: hint it once
                on[s.task, s.role] = a
        for i, t in starts.items():
            m.add_hint(self.start[i], t)
        for (i, role, a), (lit, _) in self.placed.items():
            m.add_hint(lit, on.get((i, role)) == a)
        if self.arcs:
            follows: set[tuple[int, Key | None, Key | None]] = set()
            for a, lane in enumerate(lanes):
                keys: list[Key | None] = [None, *((s.task, s.role, a) for s in lane), None]
                follows.update((a, x, y) for x, y in itertools.pairwise(keys) if len(lane))
            for key, lit in self.arcs.items():
                m.add_hint(lit, key in follows)

    def lanes(self, solver: Any) -> tuple[tuple[Slot, ...], ...]:
        """Return each arm's slots in the solver's solution, in start order (precedence breaks ties)."""
        order = {i: k for k, i in enumerate(self.problem.order)}
        out: list[list[Slot]] = [[] for _ in self.problem.cell.arms]
        for (i, role, a), (lit, _) in self.placed.items():
            if solver.boolean_value(lit):
                out[a].append(Slot(i, role, solver.value(self.start[i])))
        return tuple(tuple(sorted(lane, key=lambda s: (s.start, order[s.task]))) for lane in out)


def schedule(problem: Problem, options: Options) -> Schedule:
    """Return the CP-SAT schedule of ``problem`` within ``options.time_limit`` seconds."""
    clock = time.perf_counter()
    hint = list_scheduling.schedule(problem, options)
    n = len(problem.tasks)
    if n == 0:
        return Schedule(hint.lanes, True, 0.0, 0.0, "optimal: nothing to do")
    if n > MAX_TASKS:
        return Schedule(hint.lanes, None, 0.0, time.perf_counter() - clock,
                        f"{n} tasks is over cpsat's {MAX_TASKS}: the list schedule, unimproved")
    from ortools.sat.python import cp_model

    dur = [t.duration for t in problem.tasks]
    horizon = max(s.start + dur[s.task] for lane in hint.lanes for s in lane)

    # The budget is the solver's deterministic time (a count of its work, about a second of one quiet core
    # each) and the search interleaves its workers deterministically: the same problem gets the same plan
    # on any machine under any load. A wall-clock limit only would cut the search wherever the machine's
    # load left it (the colour box's plan changed from run to run). The wall clock still caps it, far off.
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = max(1, options.workers)
    solver.parameters.interleave_search = True
    solver.parameters.random_seed = options.seed
    solver.parameters.max_time_in_seconds = WALL_CAP * options.time_limit
    solver.parameters.max_deterministic_time = max(0.01, options.time_limit)
    phase1 = _Model(problem, horizon, circuits=False)
    phase1.hint(hint.lanes)
    phase1.m.minimize(phase1.makespan)
    status = solver.solve(phase1.m)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return Schedule(hint.lanes, None, 0.0, time.perf_counter() - clock,
                        "cpsat found no schedule in the time limit: the list schedule, unimproved")
    optimal = status == cp_model.OPTIMAL
    best, bound = solver.value(phase1.makespan), solver.best_objective_bound
    lanes = phase1.lanes(solver)
    note = "makespan optimal" if optimal else "makespan not proven optimal"

    left = options.time_limit - solver.deterministic_time
    if left > 0.05:
        phase2 = _Model(problem, best, circuits=True)
        phase2.hint(lanes)
        phase2.m.minimize(sum(phase2.changes))
        solver.parameters.max_deterministic_time = left
        solver.parameters.max_time_in_seconds = max(0.01, WALL_CAP * options.time_limit - (time.perf_counter() - clock))
        status = solver.solve(phase2.m)
        if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            lanes = phase2.lanes(solver)
            note += "; tool changes " + ("optimal" if status == cp_model.OPTIMAL else "not proven optimal")
    return Schedule(lanes, optimal, float(bound), time.perf_counter() - clock, note)
