"""Round trips of every export: plan.json loads back, the PDDL parses back (and our plan reaches its goal),
the BehaviorTree.CPP XML is well formed and matches its expected tree, the CSV reads back, the PNG is one."""

from __future__ import annotations

import csv
import io
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pddl  # type: ignore[import-untyped]
import pytest

from atsg.plan import Plan, Problem, plan_json, problem
from atsg.plan.cell import seconds
from atsg.plan.export import EXPORTERS
from atsg.plan.timeline import Kind
from atsg.plan.validate import violation
from atsg.render.gantt import gantt
from tests.corpus import built
from tests.plan.helpers import FAST, cell, checked, tiny

TINY = tiny(("a", "b", "gripper"), ("a", "s1", "wrench"))  # u1 on the gripper arm, then u2 on the wrench arm


def files(prob: Problem, plan: Plan) -> dict[str, str]:
    out: dict[str, str] = {}
    for export in EXPORTERS.values():
        out.update(export(prob, plan))
    return out


@pytest.fixture(scope="module", params=["fixture", "arm"])
def chair(request: pytest.FixtureRequest) -> tuple[Problem, Plan]:
    prob = problem(built("office-chair"), cell(holding=request.param))
    # cpsat proves the fixture plan optimal at once; the held one would search the whole time limit
    return prob, checked(prob, "cpsat" if request.param == "fixture" else "list", FAST)


def test_exporters_write_the_expected_files(chair: tuple[Problem, Plan]) -> None:
    assert sorted(files(*chair)) == ["domain.pddl", "plan.bt.xml", "plan.csv", "plan.pddl", "problem.pddl"]


def test_plan_json_round_trip(chair: tuple[Problem, Plan]) -> None:
    prob, plan = chair
    back = plan_json.load(plan_json.dump(plan, prob))
    assert back.lanes == plan.lanes and back.critical == plan.critical and back.holding is plan.holding
    assert back.metrics.makespan == plan.metrics.makespan and back.metrics.tool_changes == plan.metrics.tool_changes
    assert violation(prob, back) is None


def simulate(domain: Any, prob: Any, actions: list[tuple[Any, list[Any]]]) -> tuple[set[tuple[str, ...]], int]:
    """Apply a parsed PDDL plan to a parsed problem, checking each precondition; return the state and cost."""
    state = {(p.name, *(t.name for t in p.terms)) for p in prob.init if type(p).__name__ == "Predicate"}
    by_name = {a.name: a for a in domain.actions}
    cost = 0
    for name, args in actions:
        act = by_name[str(name)]
        bind = {v.name: c.name for v, c in zip(act.parameters, args, strict=True)}

        def atom(p: Any, bind: dict[str, str] = bind) -> tuple[str, ...]:
            return (p.name, *(bind.get(t.name, t.name) for t in p.terms))

        for pre in act.precondition.operands:
            assert atom(pre) in state, f"{name} {[a.name for a in args]}: {atom(pre)} does not hold"
        for eff in act.effect.operands:
            kind = type(eff).__name__
            if kind == "Not":
                state.discard(atom(eff.argument))
            elif kind == "Predicate":
                state.add(atom(eff))
            else:
                cost += int(re.findall(r"\d+", str(eff))[-1])
    return state, cost


def test_pddl_parses_back_and_our_plan_reaches_the_goal(tmp_path: Path, chair: tuple[Problem, Plan]) -> None:
    prob, plan = chair
    for name, text in files(prob, plan).items():
        (tmp_path / name).write_text(text)
    domain = pddl.parse_domain(tmp_path / "domain.pddl")
    parsed = pddl.parse_problem(tmp_path / "problem.pddl")
    actions = pddl.parse_plan(tmp_path / "plan.pddl").actions
    assert domain.name == "atsg-assembly" and parsed.name == "office-chair"
    assert {str(r) for r in domain.requirements} == {":strips", ":typing", ":action-costs"}
    assert {o.name for o in parsed.objects if "unit" in o.type_tags} == {t.unit for t in prob.tasks}
    assert {o.name for o in parsed.objects if "arm" in o.type_tags} == {"arm-left", "arm-right"}
    changes = sum(plan.metrics.tool_changes)
    assert len(actions) == len(prob.tasks) + changes
    state, cost = simulate(domain, parsed, actions)
    final = {t.output_node for t in prob.tasks} - {n for t in prob.tasks for n in (t.target_node, t.part_node)}
    assert final == {"o35"} and ("available", "o35") in state
    assert all(("done", t.unit) in state for t in prob.tasks)
    assert cost == sum(t.duration for t in prob.tasks) + changes * prob.cell.tool_change
    assert f"; cost = {cost}" in (tmp_path / "plan.pddl").read_text()


def shape(e: ET.Element) -> tuple[Any, ...]:
    keep = {k: v for k, v in e.attrib.items() if k in ("unit", "key", "arm", "name", "tool", "success_count")}
    return (e.tag, keep, [shape(c) for c in e])


def work(arm: str, unit: str, tool: str) -> list[tuple[Any, ...]]:
    return [(tag, {"arm": arm, "unit": unit, "tool": tool}, []) for tag in ("Pick", "Move", "Motion", "Release")]


def test_behavior_tree_matches_its_expected_tree() -> None:
    prob = problem(TINY, cell())
    root = ET.fromstring(files(prob, checked(prob, "list"))["plan.bt.xml"])
    assert root.tag == "root" and root.attrib == {"BTCPP_format": "4", "main_tree_to_execute": "AssemblyPlan"}
    tree = root.find("BehaviorTree")
    assert tree is not None and tree.attrib == {"ID": "AssemblyPlan"}
    expected: tuple[Any, ...] = ("BehaviorTree", {}, [("Parallel", {"success_count": "2"}, [
        ("Sequence", {"name": "left"}, [*work("left", "u1", "gripper"), ("Signal", {"key": "done_u1"}, [])]),
        ("Sequence", {"name": "right"}, [("WaitFor", {"key": "done_u1"}, []), *work("right", "u2", "wrench")]),
    ])])
    assert shape(tree) == expected
    model = root.find("TreeNodesModel")
    assert model is not None
    declared = {a.attrib["ID"] for a in model.iter("Action")}
    used = {e.tag for e in tree.iter()} - {"BehaviorTree", "Parallel", "Sequence"}
    assert used <= declared


def test_behavior_tree_of_a_held_plan_waits_for_the_hold() -> None:
    prob = problem(TINY, cell(holding="arm"))
    root = ET.fromstring(files(prob, checked(prob, "list"))["plan.bt.xml"])
    tags = [(e.tag, e.attrib.get("key", e.attrib.get("unit", ""))) for e in root.iter()]
    assert ("Hold", "u1") in tags and ("Hold", "u2") in tags
    assert tags.index(("WaitFor", "held_u1")) < tags.index(("Pick", "u1"))
    assert ("Signal", "done_u1") in tags and ("Signal", "done_u2") in tags


def test_behavior_tree_of_the_chair_is_well_formed(chair: tuple[Problem, Plan]) -> None:
    root = ET.fromstring(files(*chair)["plan.bt.xml"])
    actions = [e for e in root.iter() if e.tag in ("Pick", "Move", "Motion", "Release", "ChangeTool", "Hold")]
    assert len(actions) == sum(len(lane.primitives) for lane in chair[1].lanes)
    waits = {e.attrib["key"] for e in root.iter("WaitFor")}
    signals = {e.attrib["key"] for e in root.iter("Signal")}
    assert {k for k in waits if k.startswith("done_")} <= signals  # nothing waits for a signal never sent


def test_csv_reads_back(chair: tuple[Problem, Plan]) -> None:
    prob, plan = chair
    rows = list(csv.DictReader(io.StringIO(files(prob, plan)["plan.csv"])))
    prims = [(lane.arm, p) for lane in plan.lanes for p in lane.primitives]
    assert len(rows) == len(prims)
    for row, (arm, p) in zip(rows, prims, strict=True):
        assert row["arm"] == arm and row["kind"] == p.kind.value and row["unit"] == p.unit and row["tool"] == p.tool
        assert float(row["start"]) == seconds(p.start) and float(row["end"]) == seconds(p.end)
        if p.kind is Kind.PICK:
            assert int(row["part_instance"]) == p.part_instance and row["target"] == p.target


def test_gantt_is_a_png(chair: tuple[Problem, Plan]) -> None:
    png = gantt(chair[1])
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_gantt_of_an_empty_plan() -> None:
    prob = problem(tiny(), cell())
    assert gantt(checked(prob, "list"))[:4] == b"\x89PNG"
