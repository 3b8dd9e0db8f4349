"""The validator, with deliberately broken plans: one per constraint, each naming the first violation."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import pytest

from atsg.errors import PlanViolationError
from atsg.plan import plan_json, problem
from atsg.plan.timeline import Kind, Lane, Plan, Primitive
from atsg.plan.validate import validate, violation
from tests.corpus import built
from tests.plan.helpers import cell, checked, tiny

# u1 (gripper) then u2 (wrench) on the same assembly; u3 (gripper) on another
GRAPH = tiny(("a", "b", "gripper"), ("a", "s1", "wrench"), ("c", "d", "gripper"))
PROB = problem(GRAPH, cell())
PLAN = checked(PROB, "list")


def prims(plan: Plan, arm: int) -> list[Primitive]:
    return list(plan.lanes[arm].primitives)


def with_lane(plan: Plan, arm: int, primitives: list[Primitive]) -> Plan:
    lanes = list(plan.lanes)
    lanes[arm] = Lane(lanes[arm].arm, lanes[arm].start_tool, tuple(primitives))
    return dataclasses.replace(plan, lanes=tuple(lanes))


def shift(ps: list[Primitive], unit: str, by: int) -> list[Primitive]:
    return [p._replace(start=p.start + by, end=p.end + by) if p.unit == unit else p for p in ps]


def where(plan: Plan, unit: str) -> int:
    return next(a for a, lane in enumerate(plan.lanes) if any(p.unit == unit and p.kind is Kind.PICK
                                                               for p in lane.primitives))


def test_the_unbroken_plan_is_valid() -> None:
    assert violation(PROB, PLAN) is None
    validate(PROB, PLAN)
    assert where(PLAN, "u1") == where(PLAN, "u3") == 0 and where(PLAN, "u2") == 1  # the wrench arm screws


def broken_precedence() -> Plan:
    arm = where(PLAN, "u2")
    return with_lane(PLAN, arm, shift(prims(PLAN, arm), "u2", -5000))


def broken_overlap() -> Plan:
    # u2 moved onto the left arm, starting while u1 is still being moved there
    left, right = prims(PLAN, 0), prims(PLAN, 1)
    u2 = [p for p in right if p.unit == "u2"]
    by = left[1].start + 500 - u2[0].start
    return with_lane(with_lane(PLAN, 1, []), 0, sorted([*left, *shift(u2, "u2", by)], key=lambda p: p.start))


def broken_tool() -> Plan:
    arm = where(PLAN, "u2")
    return with_lane(PLAN, arm, [p._replace(tool="gripper") if p.unit == "u2" else p for p in prims(PLAN, arm)])


def broken_part_twice() -> Plan:
    arm = where(PLAN, "u3")
    return with_lane(PLAN, arm, [p._replace(part_instance=1) if p.unit == "u3" else p for p in prims(PLAN, arm)])


def broken_missing_unit() -> Plan:
    arm = where(PLAN, "u3")
    return with_lane(PLAN, arm, [p for p in prims(PLAN, arm) if p.unit != "u3"])


def broken_change_count() -> Plan:
    return dataclasses.replace(PLAN, metrics=dataclasses.replace(PLAN.metrics, tool_changes=(0, 1)))


def broken_change_time() -> Plan:
    # u2 done by the gripper arm after a tool change that is too short
    ps = [p for p in prims(PLAN, 1) if p.unit != "u2"]
    left = prims(PLAN, 0)
    u2 = [p for p in prims(PLAN, 1) if p.unit == "u2"]
    end = max(p.end for p in left)
    change = Primitive(Kind.CHANGE_TOOL, end, end + 1000, "u2", "wrench")
    moved = [p._replace(start=p.start - u2[0].start + end + 1000, end=p.end - u2[0].start + end + 1000) for p in u2]
    return with_lane(with_lane(PLAN, 1, ps), 0, [*left, change, *moved])


def broken_phantom_change() -> Plan:
    left = prims(PLAN, 0)
    end = max(p.end for p in left)
    return with_lane(PLAN, 0, [*left, Primitive(Kind.CHANGE_TOOL, end, end + 5000, "", "gripper")])


def broken_duration() -> Plan:
    arm = where(PLAN, "u1")
    return with_lane(PLAN, arm, [p._replace(end=p.end - 200) if p.unit == "u1" and p.kind is Kind.RELEASE else p
                                 for p in prims(PLAN, arm)])


def broken_interleave() -> Plan:
    arm = where(PLAN, "u1")
    ps = prims(PLAN, arm)
    ps[1], ps[2] = ps[2]._replace(start=ps[1].start, end=ps[1].start + ps[2].end - ps[2].start), \
        ps[1]._replace(start=ps[1].start + ps[2].end - ps[2].start, end=ps[2].end)
    return with_lane(PLAN, arm, ps)


def broken_makespan() -> Plan:
    return dataclasses.replace(PLAN, metrics=dataclasses.replace(PLAN.metrics, makespan=1))


def broken_cell() -> Plan:
    return dataclasses.replace(PLAN, cell="single-arm")


def broken_arm() -> Plan:
    return dataclasses.replace(PLAN, lanes=(dataclasses.replace(PLAN.lanes[0], arm="middle"), PLAN.lanes[1]))


def broken_start_tool() -> Plan:
    return dataclasses.replace(PLAN, lanes=(dataclasses.replace(PLAN.lanes[0], start_tool="wrench"), PLAN.lanes[1]))


CASES: dict[str, tuple[Callable[[], Plan], str]] = {
    "precedence": (broken_precedence, "unit u2 starts at 2 s, before unit u1, which builds its input, ends at 7 s"),
    "one task per arm": (broken_overlap, "arm left: pick of u2 at 2 s starts before move of u1 ends (3.5 s)"),
    "right tool": (broken_tool, "uses 'gripper', but the arm carries 'wrench': a tool change is missing"),
    "part used once": (broken_part_twice, "part instance 1 is picked twice: by u1 (b) and u3 (d)"),
    "every unit once": (broken_missing_unit, "unit u3 (place d onto c) is never carried out"),
    "tool changes accounted": (broken_change_count, "arm right: the plan reports 1 tool changes, its timeline has 0"),
    "tool change time": (broken_change_time,
                         "arm left: the tool change before u2 at 14 s takes 1 s; the cell's tool change takes 5 s"),
    "phantom tool change": (broken_phantom_change, "changes to 'gripper', the tool the arm already carries"),
    "cell durations": (broken_duration, "unit u1: its release takes 0.3 s; the cell says 0.5 s"),
    "pick move motion release": (broken_interleave, "comes between pick and move of u1"),
    "makespan": (broken_makespan, "the plan reports a makespan of 0.001 s, its timelines end at"),
    "cell": (broken_cell, "the plan is for cell 'single-arm', not 'dual-arm'"),
    "arm": (broken_arm, "arm 'left' has 0 timelines; it needs exactly one"),
    "start tool": (broken_start_tool, "arm left: the plan starts it with 'wrench', the cell with 'gripper'"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_each_broken_plan_names_its_first_violation(case: str) -> None:
    make, message = CASES[case]
    broken = make()
    found = violation(PROB, broken)
    assert found is not None and message in found, found
    with pytest.raises(PlanViolationError) as err:
        validate(PROB, broken)
    assert "\n" not in str(err.value)


def test_a_hand_edited_plan_json_breaks_precedence() -> None:
    data: dict[str, Any] = plan_json.dump(PLAN, PROB)
    right = next(a for a in data["arms"] if a["arm"] == "right")
    for p in right["timeline"]:
        p["start"] -= 5
        p["end"] -= 5
    data["metrics"]["makespan"] -= 0  # the reported figures are checked last
    found = violation(PROB, plan_json.load(data))
    assert found is not None and found.startswith("unit u2 starts at 2 s, before unit u1")


def test_holding_constraints() -> None:
    prob = problem(GRAPH, cell(holding="arm"))
    plan = checked(prob, "list")
    hold = next((a, p) for a, lane in enumerate(plan.lanes) for p in lane.primitives if p.kind is Kind.HOLD)
    arm, h = hold
    without = with_lane(plan, arm, [p for p in prims(plan, arm) if p != h])
    assert "held by 0 arms" in (violation(prob, without) or "")
    short = with_lane(plan, arm, [p._replace(end=p.end - 1000) if p == h else p for p in prims(plan, arm)])
    assert "does not hold the a from pick to release" in (violation(prob, short) or "")
    wrong = with_lane(plan, arm, [p._replace(tool="wrench") if p == h else p for p in prims(plan, arm)])
    assert violation(prob, wrong) == ("arm right: hold of u1 at 5 s uses 'wrench', but the arm carries 'gripper': a "
                                      "tool change is missing")
    # the same hold in a fixture cell is a violation too
    fixture = dataclasses.replace(plan, holding=PROB.holding)
    assert "held by arm" in (violation(PROB, fixture) or "")


def test_plan_for_another_product() -> None:
    other = problem(built("office-chair"), cell())
    assert violation(other, PLAN) == "the plan is for product 'tiny', the ATSG is 'office-chair'"
