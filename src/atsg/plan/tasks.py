"""ATSG units -> robot tasks with precedence, durations and the bounds every schedule is measured against.

Each unit becomes one task: an arm with the unit's hand (its tool) picks the joined part (or sub-assembly),
moves it to the main assembly, performs the motion and releases it. A task starts after the tasks that
built its two inputs end (the units whose output node is its main or joined input). With ``holding: arm`` a
second arm, carrying the holding hand's tool, holds the main assembly for the whole task.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import NamedTuple

from ..errors import CellError, FileFormatError
from ..gcpause import collector_paused
from ..model import Atsg, NodeKind
from .cell import Cell, Holding


class Task(NamedTuple):
    """One unit as a robot task; times in ticks. ``preds`` are task numbers (indices into the tasks).

    A NamedTuple rather than a frozen dataclass: as immutable, and five times cheaper to create, which
    counts at 100,000 tasks.
    """

    num: int
    unit: str
    motion: str
    main: str  # type of the main assembly the part is joined to (the target)
    part: str  # type of the joined part or sub-assembly
    part_instance: int  # the instance picked: the joined assembly's root
    target_node: str  # the main input's object node
    part_node: str
    output_node: str
    tool: str
    holding_tool: str
    pick: int
    move: int
    motion_time: int
    release: int
    duration: int  # pick to release: the time the task ties up its arm(s), tool changes excluded
    preds: tuple[int, ...] = ()


@dataclass(frozen=True, slots=True)
class Problem:
    """The tasks of one ATSG in one cell, with the derived figures every scheduler and the validator use.

    ``tails[i]`` is the longest chain of task durations from the start of task ``i`` to the end;
    ``heads[i]`` the longest chain that must end before it starts. ``lower_bound`` is
    max(critical path, total work / arms): no schedule can be shorter (tool changes only add to it).
    """

    product: str
    cell: Cell
    tasks: tuple[Task, ...]
    succs: tuple[tuple[int, ...], ...] = field(repr=False)
    order: tuple[int, ...] = field(repr=False)  # a topological order, the ATSG's own where possible
    heads: tuple[int, ...] = field(repr=False)
    tails: tuple[int, ...] = field(repr=False)
    critical: tuple[int, ...]  # the tasks of one longest chain, in order
    critical_path: int
    total_work: int

    @property
    def holding(self) -> Holding:
        return self.cell.holding

    @property
    def lower_bound(self) -> float:
        return float(max(self.critical_path, self.total_work / len(self.cell.arms)))

    def by_unit(self) -> dict[str, int]:
        """Return the task number of each unit id."""
        return {t.unit: t.num for t in self.tasks}


def _needs(cell: Cell, unit: str, tool: str, role: str) -> None:
    if not cell.carriers(tool):
        carried = "; ".join(f"{a.name}: {', '.join(a.tools)}" for a in cell.arms)
        raise CellError(f"unit {unit} needs tool {tool!r} ({role}), which no arm of cell {cell.name!r} carries "
                        f"({carried})")


def _topological(n: int, preds: list[tuple[int, ...]], succs: list[list[int]]) -> list[int]:
    indeg = [len(p) for p in preds]
    heap = [i for i in range(n) if indeg[i] == 0]
    order: list[int] = []
    while heap:  # smallest index first: the ATSG's own order whenever precedence allows it
        i = heapq.heappop(heap)
        order.append(i)
        for j in succs[i]:
            indeg[j] -= 1
            if indeg[j] == 0:
                heapq.heappush(heap, j)
    if len(order) != n:
        raise FileFormatError("the units form a cycle: some unit needs its own output")
    return order


@collector_paused()
def problem(graph: Atsg, cell: Cell) -> Problem:
    """Return the tasks of ``graph`` in ``cell``.

    Raises :class:`CellError` naming the unit and the tool when no arm carries a tool a unit needs (with
    ``holding: arm``, also when no two distinct arms carry the part's and the holding tool), and naming
    the unit and the motion when the cell has no duration for a motion.
    """
    names = {n.id: n.name for n in graph.nodes if n.kind is NodeKind.HAND}
    producer = {u.output: i for i, u in enumerate(graph.units)}
    arm_mode = cell.holding is Holding.ARM
    tasks: list[Task] = []
    motions: dict[tuple[str, str], int] = {}
    checked: set[tuple[str, str]] = set()
    for i, u in enumerate(graph.units):
        holding_tool = names.get(u.holding_node, u.hand)
        if (u.hand, holding_tool) not in checked:  # a few tools, many units: check each pair once
            _needs(cell, u.id, u.hand, f"to {u.motion} the {u.part}")
            if arm_mode:
                _needs(cell, u.id, holding_tool, f"to hold the {u.main}")
                work, hold = cell.carriers(u.hand), cell.carriers(holding_tool)
                if not any(a != b for a in work for b in hold):
                    raise CellError(f"unit {u.id} needs two arms, one with {u.hand!r} and one with "
                                    f"{holding_tool!r} to hold the {u.main}; cell {cell.name!r} has only "
                                    f"{cell.arms[work[0]].name!r}")
            checked.add((u.hand, holding_tool))
        key = (u.motion, u.part)
        if key not in motions:
            m = cell.motion(u.motion)
            if m is None:
                known = ", ".join(x.name for x in cell.motions)
                raise CellError(f"unit {u.id} needs motion {u.motion!r}, which cell {cell.name!r} gives no "
                                f"duration (motions: {known})")
            motions[key] = m.time(u.part)
        a, b = producer.get(u.main_input), producer.get(u.part_input)
        preds = (a, b) if a is not None and b is not None and a != b else tuple(x for x in (a, b) if x is not None)
        mt = motions[key]
        tasks.append(Task(i, u.id, u.motion, u.main, u.part, u.part_root, u.main_input, u.part_input, u.output,
                          u.hand, holding_tool, cell.pick, cell.move, mt, cell.release,
                          cell.pick + cell.move + mt + cell.release, preds))
    return _derive(graph.product, cell, tasks)


def _derive(product: str, cell: Cell, tasks: list[Task]) -> Problem:
    n = len(tasks)
    succs: list[list[int]] = [[] for _ in range(n)]
    for t in tasks:
        for p in t.preds:
            succs[p].append(t.num)
    order = _topological(n, [t.preds for t in tasks], succs)
    dur = [t.duration for t in tasks]
    heads = [0] * n
    for i in order:
        for j in succs[i]:
            heads[j] = max(heads[j], heads[i] + dur[i])
    tails = [0] * n
    for i in reversed(order):
        tails[i] = dur[i] + max((tails[j] for j in succs[i]), default=0)
    critical: list[int] = []
    if n:
        i = max((k for k in range(n) if not tasks[k].preds), key=lambda k: (tails[k], -k))
        while True:
            critical.append(i)
            nxt = [j for j in succs[i] if tails[j] == tails[i] - dur[i]]
            if not nxt:
                break
            i = min(nxt)
    work = sum(dur) * (2 if cell.holding is Holding.ARM else 1)
    return Problem(product, cell, tuple(tasks), tuple(tuple(s) for s in succs), tuple(order), tuple(heads),
                   tuple(tails), tuple(critical), max(tails, default=0), work)
