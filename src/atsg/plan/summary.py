"""A plan's figures in one line, as the commands print them after planning or validating."""

from __future__ import annotations

from .cell import seconds
from .timeline import Plan


def summary(plan: Plan) -> str:
    """Return one line: product, cell, scheduler, makespan against its lower bound, tool changes and idle
    time per arm; the proof status says whether the makespan is optimal, how far it may be, or unknown."""
    m = plan.metrics
    changes = ", ".join(f"{lane.arm} {n}" for lane, n in zip(plan.lanes, m.tool_changes, strict=True))
    idle = ", ".join(f"{lane.arm} {seconds(t):g} s" for lane, t in zip(plan.lanes, m.idle, strict=True))
    proof = {True: "optimal", False: f"gap {m.gap:.1%}", None: "heuristic"}[m.optimal]
    return (f"{plan.product} on {plan.cell} ({plan.holding.value}), {plan.scheduler}: makespan "
            f"{seconds(m.makespan):g} s, lower bound {seconds(m.lower_bound):g} s (ratio {m.ratio:.3f}, {proof}); "
            f"tool changes: {changes}; idle: {idle}")
