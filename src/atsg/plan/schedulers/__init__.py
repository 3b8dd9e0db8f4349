"""The schedulers, by name (``atsg plan --scheduler``): each maps a Problem and Options to a Schedule.

    sequential   one task at a time, the ATSG's own order, one arm: the baseline (what the paper's robot did)
    list         greedy list scheduling, critical-path priority, prefers the arm carrying the right tool
    cpsat        OR-Tools CP-SAT: optimal makespan, then fewest tool changes, within a time limit
"""

from __future__ import annotations

from ..schedule import Scheduler
from . import cpsat, list_scheduling, sequential

SCHEDULERS: dict[str, Scheduler] = {
    "sequential": sequential.schedule,
    "list": list_scheduling.schedule,
    "cpsat": cpsat.schedule,
}

__all__ = ["SCHEDULERS"]
