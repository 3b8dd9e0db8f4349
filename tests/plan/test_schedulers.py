"""Each scheduler on the chair and on tiny hand-made ATSGs; every plan goes through the validator."""

from __future__ import annotations

import itertools
import random

import pytest

from atsg.errors import InputError
from atsg.plan import SCHEDULERS, Options, Plan, make_plan, problem, schedule
from atsg.plan.schedulers import cpsat, list_scheduling
from atsg.plan.timeline import Kind
from tests.corpus import CORPUS, built
from tests.plan.helpers import FAST, cell, checked, random_atsg, tiny

CELLS = {"dual": cell(), "single": cell("single-arm"), "held": cell(holding="arm")}


def busy(plan: Plan) -> list[list[tuple[int, int, str]]]:
    return [[(p.start, p.end, p.unit) for p in lane.primitives] for lane in plan.lanes]


# cpsat searches for up to the 3 s it is given (the held cell's whole limit): slow.
@pytest.mark.parametrize("scheduler", [pytest.param(s, marks=pytest.mark.slow) if s == "cpsat" else s
                                       for s in SCHEDULERS])
@pytest.mark.parametrize("which", list(CELLS))
def test_every_scheduler_gives_a_valid_chair_plan(scheduler: str, which: str) -> None:
    prob = problem(built("office-chair"), CELLS[which])
    plan = checked(prob, scheduler, Options(time_limit=3.0, workers=1))
    m = plan.metrics
    assert m.makespan >= prob.lower_bound
    assert m.ratio == pytest.approx(m.makespan / prob.lower_bound)
    assert sum(1 for lane in plan.lanes for p in lane.primitives if p.kind is Kind.MOTION) == 17
    assert all(t >= 0 for t in m.idle)


def test_chair_figures_dual_arm() -> None:
    prob = problem(built("office-chair"), CELLS["dual"])
    seq, lst = checked(prob, "sequential"), checked(prob, "list")
    opt = checked(prob, "cpsat", Options(time_limit=10.0, workers=1))
    assert seq.metrics.makespan == 164500  # 144.5 s of work + 4 tool changes, one arm
    assert seq.metrics.tool_changes == (4, 0) and seq.metrics.idle[1] == 164500
    assert lst.metrics.makespan <= 1.1 * prob.lower_bound
    assert opt.metrics.optimal is True and opt.metrics.makespan == 104000 == prob.lower_bound
    assert opt.metrics.gap == 0 and opt.metrics.tool_changes == (0, 0)
    single = checked(problem(built("office-chair"), CELLS["single"]), "cpsat", FAST)
    assert single.metrics.makespan == 164500 and single.metrics.optimal


def test_sequential_runs_one_task_at_a_time_in_atsg_order() -> None:
    prob = problem(built("office-chair"), CELLS["dual"])
    plan = checked(prob, "sequential")
    picks = sorted((p.start, p.unit) for lane in plan.lanes for p in lane.primitives if p.kind is Kind.PICK)
    assert [u for _, u in picks] == [t.unit for t in prob.tasks]
    spans = sorted((p.start, p.end) for lane in plan.lanes for p in lane.primitives if p.kind is not Kind.CHANGE_TOOL)
    assert all(a[1] <= b[0] for a, b in itertools.pairwise(spans))
    assert plan.lanes[1].primitives == ()


def test_list_prefers_the_arm_with_the_right_tool() -> None:
    # a gripper task and a wrench task, independent: each goes to the arm already carrying its tool
    prob = problem(tiny(("a", "b", "gripper"), ("c", "s1", "wrench")), CELLS["dual"])
    plan = checked(prob, "list")
    assert [p.unit for p in plan.lanes[0].primitives] == ["u1"] * 4
    assert [p.unit for p in plan.lanes[1].primitives] == ["u2"] * 4
    assert plan.metrics.tool_changes == (0, 0) and plan.metrics.makespan == 10000


def test_list_follows_the_critical_path_first() -> None:
    # one long chain (three units) and one short; the long chain's head goes first, on its own arm
    graph = tiny(("a", "b", "gripper"), ("a", "c", "gripper"), ("a", "d", "gripper"), ("e", "f", "gripper"))
    plan = checked(problem(graph, cell(arms=[{"name": "x", "tools": ["gripper"]}])), "list")
    assert [p.unit for p in plan.lanes[0].primitives if p.kind is Kind.PICK] == ["u1", "u2", "u3", "u4"]


def test_holding_by_arm_ties_up_a_second_arm() -> None:
    prob = problem(tiny(("a", "b", "gripper"), ("a", "s1", "wrench")), CELLS["held"])
    for scheduler in SCHEDULERS:
        plan = checked(prob, scheduler)
        holds = [(lane.arm, p.unit, p.tool) for lane in plan.lanes for p in lane.primitives if p.kind is Kind.HOLD]
        assert sorted(u for _, u, _ in holds) == ["u1", "u2"]
        assert all(tool == "gripper" for _, _, tool in holds)
        # both tasks need both arms: nothing runs in parallel
        assert plan.metrics.makespan >= 17000


def test_parallel_chains_use_both_arms() -> None:
    graph = tiny(("a", "b", "gripper"), ("a", "c", "gripper"), ("d", "e", "gripper"), ("d", "f", "gripper"))
    two = cell(arms=[{"name": "x", "tools": ["gripper"]}, {"name": "y", "tools": ["gripper"]}])
    dual = checked(problem(graph, two), "cpsat")
    assert dual.metrics.makespan == 14000 and dual.metrics.optimal


def test_cpsat_is_never_worse_than_list_and_proves_small_optima() -> None:
    graph = tiny(("a", "b", "gripper"), ("a", "s1", "wrench"), ("c", "d", "gripper"), ("c", "s2", "wrench"),
                 ("a", "c", "gripper"), ("a", "s3", "wrench"))
    prob = problem(graph, CELLS["dual"])
    lst, opt = checked(prob, "list"), checked(prob, "cpsat")
    assert opt.metrics.makespan <= lst.metrics.makespan
    assert opt.metrics.optimal is True and opt.metrics.bound == opt.metrics.makespan
    assert "makespan optimal" in opt.metrics.status


def test_cpsat_over_its_size_returns_the_list_schedule(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cpsat, "MAX_TASKS", 3)
    prob = problem(built("office-chair"), CELLS["dual"])
    plan = checked(prob, "cpsat")
    assert plan.metrics.optimal is None and "over cpsat's 3" in plan.metrics.status
    assert busy(plan) == busy(checked(prob, "list"))


def test_empty_atsg_every_scheduler() -> None:
    prob = problem(tiny(), CELLS["dual"])
    for scheduler in SCHEDULERS:
        plan = checked(prob, scheduler)
        assert plan.metrics.makespan == 0 and plan.metrics.ratio == 1.0


def test_unknown_scheduler() -> None:
    with pytest.raises(InputError, match="unknown scheduler 'magic'; choose from sequential, list, cpsat"):
        schedule(problem(tiny(), CELLS["dual"]), "magic")


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_every_example_plans_validly(name: str) -> None:
    graph = built(name)
    plan = make_plan(graph, cell(), "list")  # make_plan runs the validator too
    assert plan.metrics.ratio >= 1.0
    assert sum(1 for lane in plan.lanes for p in lane.primitives if p.kind is Kind.PICK) == len(graph.units)


@pytest.mark.parametrize("which", list(CELLS))
@pytest.mark.parametrize("graph", ["office-chair", "random"])
def test_multi_rule_list_is_never_worse_than_the_single_rule(which: str, graph: str) -> None:
    atsg = built("office-chair") if graph == "office-chair" else random_atsg(24, ("gripper", "wrench"),
                                                                             random.Random(7))
    prob = problem(atsg, CELLS[which])
    multi = checked(prob, "list")
    single = list_scheduling.greedy(prob, prob.tails, 1)
    assert list_scheduling._figures(prob, single) >= (multi.metrics.makespan, sum(multi.metrics.tool_changes))
    assert checked(prob, "list") == multi  # deterministic


@pytest.mark.slow
def test_cpsat_gives_the_same_plan_when_its_budget_cuts_the_search() -> None:
    # The colour box is never proven optimal in a second: the budget ends the search, and being work done,
    # not time elapsed, it ends it at the same point however loaded the machine is.
    prob = problem(built("color-box"), cell("single-arm"))
    first, again = (schedule(prob, "cpsat", Options(time_limit=1.0, workers=2)) for _ in range(2))
    assert "makespan not proven optimal" in first.metrics.status
    assert busy(first) == busy(again)
