"""Property tests: whatever the ATSG and the cell, a plan never double-books an arm and always validates."""

from __future__ import annotations

import itertools
import random
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from atsg.plan import Options, Plan, problem
from atsg.plan.cell import parse_cell
from atsg.plan.timeline import Kind
from tests.plan.helpers import cell_dict, checked, random_atsg

TOOLS = ("gripper", "wrench", "driver")


@st.composite
def cells(draw: st.DrawFn) -> dict[str, Any]:
    n = draw(st.integers(1, 3))
    arms: list[dict[str, Any]] = []
    for k in range(n):
        tools: list[str] = draw(st.lists(st.sampled_from(TOOLS), min_size=1, max_size=3, unique=True))
        arms.append({"name": f"arm{k}", "tools": tools, "start_tool": draw(st.sampled_from(tools))})
    holding = draw(st.sampled_from(["fixture", "arm"])) if n > 1 else "fixture"
    # every tool on some arm (with holding by arm, on two arms), so the cell can build any random ATSG
    need = 2 if holding == "arm" else 1
    for tool in TOOLS:
        while sum(tool in a["tools"] for a in arms) < need:
            draw(st.sampled_from([a for a in arms if tool not in a["tools"]]))["tools"].append(tool)
    return cell_dict(arms=arms, holding=holding, tool_change=draw(st.sampled_from([0.0, 1.0, 5.0])))


def assert_no_double_booking(plan: Plan) -> None:
    for lane in plan.lanes:
        spans = sorted((p.start, p.end) for p in lane.primitives)
        for (_, end), (start, _) in itertools.pairwise(spans):
            assert start >= end, f"arm {lane.arm} double-booked"


def plans(seed: int, parts: int, cell: dict[str, Any], schedulers: tuple[str, ...], opts: Options) -> list[Plan]:
    prob = problem(random_atsg(parts, TOOLS, random.Random(seed)), parse_cell(cell))
    return [checked(prob, s, opts) for s in schedulers]


@pytest.mark.slow
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.integers(1, 40), cells())
def test_heuristic_plans_never_double_book_an_arm(seed: int, parts: int, cell: dict[str, Any]) -> None:
    for plan in plans(seed, parts, cell, ("sequential", "list"), Options()):
        assert_no_double_booking(plan)
        work = [p for lane in plan.lanes for p in lane.primitives if p.kind is Kind.MOTION]
        assert len(work) == parts - 1
        assert plan.metrics.makespan >= plan.metrics.lower_bound


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10**6), st.integers(1, 7), cells())
def test_cpsat_plans_never_double_book_an_arm(seed: int, parts: int, cell: dict[str, Any]) -> None:
    lst, opt = plans(seed, parts, cell, ("list", "cpsat"), Options(time_limit=1.0, workers=1))
    assert_no_double_booking(opt)
    assert opt.metrics.makespan <= lst.metrics.makespan
