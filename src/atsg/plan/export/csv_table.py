"""The plan as CSV: one row per primitive, arm by arm in time order, times in seconds."""

from __future__ import annotations

import csv
import io

from ..cell import seconds
from ..tasks import Problem
from ..timeline import Plan

COLUMNS = ("arm", "start", "end", "kind", "unit", "motion", "part", "part_instance", "target", "target_node",
           "tool")


def table(prob: Problem, plan: Plan) -> str:
    """Return the CSV text of ``plan`` (``prob`` is not needed, but every exporter takes it)."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(COLUMNS)
    for lane in plan.lanes:
        for p in lane.primitives:
            w.writerow((lane.arm, f"{seconds(p.start):g}", f"{seconds(p.end):g}", p.kind.value, p.unit, p.motion,
                        p.part, "" if p.part_instance is None else p.part_instance, p.target, p.target_node, p.tool))
    return out.getvalue()
