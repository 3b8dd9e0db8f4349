"""The baseline: one task at a time in the ATSG's own order, on one arm, as the paper's robot did.

Every task goes to the first arm of the cell able to carry its tool (with ``holding: arm``, the first
other arm able to carry the holding tool holds), and starts when the previous task has ended.
"""

from __future__ import annotations

from ..schedule import Arms, Options, Schedule
from ..tasks import Problem


def schedule(problem: Problem, options: Options) -> Schedule:
    """Return the sequential schedule of ``problem`` (``options`` are not used)."""
    arms = Arms(problem)
    end = 0
    for i in problem.order:
        task = problem.tasks[i]
        start, worker, holder, _ = arms.best(task, end, first_only=True)
        end = arms.assign(task, start, worker, holder)
    return arms.schedule()
