"""ATSG units -> tasks: precedence from the graph, durations from the cell, the bounds, cell faults."""

from __future__ import annotations

import pytest

from atsg.errors import CellError
from atsg.plan import problem
from tests.corpus import built
from tests.plan.helpers import cell, tiny


def test_chair_tasks_precedence_and_durations() -> None:
    prob = problem(built("office-chair"), cell())
    by = prob.by_unit()
    tasks = prob.tasks
    assert len(tasks) == 17
    # each unit of a chain starts after the unit before it; the seat is inserted after both chains
    assert [tasks[p].unit for p in tasks[by["u2"]].preds] == ["u1"]
    assert sorted(tasks[p].unit for p in tasks[by["u17"]].preds) == ["u10", "u16"]
    assert tasks[by["u1"]].preds == () and tasks[by["u11"]].preds == ()
    screw = tasks[by["u2"]]
    assert (screw.tool, screw.motion, screw.duration) == ("wrench", "screw", 1500 + 2000 + 6000 + 500)
    assert tasks[by["u11"]].motion_time == 2500  # the caster's override of insert
    assert tasks[by["u17"]].holding_tool == "gripper" and tasks[by["u17"]].part == "seat"


def test_chair_bounds() -> None:
    prob = problem(built("office-chair"), cell())
    # seat chain (2 places, 8 screws) then the seat's insert: the longest chain of work
    assert prob.critical_path == 2 * 7000 + 8 * 10000 + 10000
    assert [prob.tasks[i].unit for i in prob.critical] == [f"u{k}" for k in range(1, 11)] + ["u17"]
    assert prob.total_work == 144500
    assert prob.lower_bound == max(104000, 144500 / 2)
    assert problem(built("office-chair"), cell("single-arm")).lower_bound == 144500
    assert problem(built("office-chair"), cell(holding="arm")).total_work == 2 * 144500


def test_a_tool_no_arm_carries_names_the_unit_and_the_tool() -> None:
    with pytest.raises(CellError, match=r"unit u2 needs tool 'hammer' .*no arm of cell 'dual-arm' carries"):
        problem(tiny(("a", "b", "gripper"), ("a", "n1", "hammer", "nail"), ("a", "c", "drill", "place")),
                cell(arms=[{"name": "left", "tools": ["gripper"]}]))


def test_a_motion_without_duration_names_the_unit_and_the_motion() -> None:
    with pytest.raises(CellError, match=r"unit u1 needs motion 'weld'"):
        problem(tiny(("a", "b", "gripper", "weld")), cell())


def test_holding_by_arm_needs_a_second_arm_with_the_holding_tool() -> None:
    graph = tiny(("a", "b", "wrench"), holding={"a": "suction"})
    with pytest.raises(CellError, match=r"unit u1 needs tool 'suction' \(to hold the a\)"):
        problem(graph, cell(holding="arm"))
    only_one = cell(holding="arm", arms=[{"name": "l", "tools": ["wrench", "suction"]},
                                         {"name": "r", "tools": ["gripper"]}])
    with pytest.raises(CellError, match=r"unit u1 needs two arms, one with 'wrench' and one with 'suction'"):
        problem(graph, only_one)


def test_an_assembly_moved_whole_waits_for_both_its_chains() -> None:
    graph = tiny(("a", "b", "gripper"), ("c", "d", "gripper"), ("a", "c", "gripper"))
    prob = problem(graph, cell())
    assert prob.tasks[2].preds == (0, 1)
    assert prob.heads == (0, 0, 7000) and prob.tails == (14000, 14000, 7000)


def test_empty_atsg() -> None:
    prob = problem(tiny(), cell())
    assert prob.tasks == () and prob.lower_bound == 0 and prob.critical == ()
