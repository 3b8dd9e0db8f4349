"""The schedulers, by name (``atsg plan --scheduler``): each maps a Problem and Options to a Schedule.

    sequential   one task at a time, the ATSG's own order, one arm: the baseline (what the paper's robot did)
    list         greedy list scheduling, critical-path priority, prefers the arm carrying the right tool
    cpsat        OR-Tools CP-SAT: optimal makespan, then fewest tool changes, within a time limit

Each scheduler's module is imported when it first schedules, so that the CLI can build its help from
this registry without loading the schedulers.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..schedule import Options, Schedule, Scheduler
    from ..tasks import Problem


class _Module:
    """The ``schedule`` function of a module of this package, imported on first call."""

    def __init__(self, module: str) -> None:
        self.module = module

    def __call__(self, problem: Problem, options: Options) -> Schedule:
        fn: Scheduler = importlib.import_module(f"{__name__}.{self.module}").schedule
        return fn(problem, options)


SCHEDULERS: dict[str, Scheduler] = {
    "sequential": _Module("sequential"),
    "list": _Module("list_scheduling"),
    "cpsat": _Module("cpsat"),
}

__all__ = ["SCHEDULERS"]
