"""atsg sim: UR3e kinematics, the collision checker, a tiny product run in physics, the verifier, bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st

pytest.importorskip("mujoco")
pytest.importorskip("ompl")

from atsg import build
from atsg.catalog import parse_catalog
from atsg.errors import CellError
from atsg.plan import Options, problem, schedule
from atsg.plan.cell import parse_cell
from atsg.sim.cellmodel import prepare
from atsg.sim.execute import Runner, UnreachableError
from atsg.sim.geometry import GeometryError, parse_geometry
from atsg.sim.motion import direct
from atsg.sim.physics import simulate
from atsg.sim.robot import UR3E, fk, ik, rotation_error
from atsg.sim.scene import parse_scene
from atsg.sim.sim_json import record
from atsg.sim.verify import verify
from atsg.sim.world import State, World

from .handmade import manual

ROOT = Path(__file__).resolve().parents[1]

# --- kinematics ------------------------------------------------------------------------------------

joint = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.tuples(joint, joint, st.floats(-3.0, 3.0), joint, joint, joint))
def test_ik_round_trip(q: tuple[float, ...]) -> None:
    """FK(IK(p)) = p for every solution, and IK finds the configuration the pose came from (poses away
    from the singularities: the arm stretched (elbow at 0 or 180 degrees) or the wrist axes aligned)."""
    assume(abs(math.sin(q[2])) > 0.02 and abs(math.sin(q[4])) > 0.02)
    pose = fk(UR3E, np.array(q))
    sols = ik(UR3E, pose)
    assert sols, "a reachable pose has a solution"
    for s in sols:
        got = fk(UR3E, s)
        assert np.linalg.norm(got[:3, 3] - pose[:3, 3]) < 1e-6
        assert rotation_error(got, pose) < 1e-6
    assert any(np.allclose(np.mod(s - np.array(q) + math.pi, 2 * math.pi) - math.pi, 0.0, atol=1e-5) for s in sols)


def test_the_straight_segment_is_checked_at_the_resolution_and_refused_through_an_obstacle() -> None:
    start, goal = np.zeros(6), np.array([1.0, 0, 0, 0, 0, 0])
    seen: list[float] = []

    def free(q: np.ndarray) -> bool:
        seen.append(float(q[0]))
        return True

    assert direct(free, start, goal, 0.04)
    assert len(seen) == 26 and seen[0] == 0.0 and seen[-1] == 1.0 and max(np.diff(seen)) <= 0.04 + 1e-12
    # an obstacle thinner than the resolution but on a checked state, and one between the checks
    assert not direct(lambda q: not 0.39 < q[0] < 0.41, start, goal, 0.04)
    assert direct(lambda q: not 0.41 < q[0] < 0.43, start, goal, 0.04)


def test_ik_finds_the_eight_branches_and_respects_limits() -> None:
    pose = fk(UR3E, np.array([0.5, -1.0, 1.5, -1.0, 1.0, 0.5]))
    sols = ik(UR3E, pose)
    assert len(sols) == 8
    assert all(-math.pi <= s[2] <= math.pi for s in sols)  # the elbow's limit
    far = np.eye(4)
    far[:3, 3] = (0.9, 0.0, 0.2)  # beyond the reach
    assert ik(UR3E, far) == []


# --- a tiny product on the single-arm cell ---------------------------------------------------------

CATALOG: dict[str, Any] = {
    "product": "tiny",
    "parts": {"plate": {"role": "body", "rank": 2, "count": 1, "hand": "gripper"},
              "block": {"role": "body", "rank": 1, "count": 1, "hand": "gripper"},
              "screw": {"role": "fastener", "rank": 1, "count": 1, "hand": "wrench"}},
    "actions": [{"main": "*", "part": "*", "motion": "place"}, {"main": "*", "part": "screw", "motion": "screw"}],
}


def geometry_data(**changes: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "schema": "atsg-geometry/1", "product": "tiny", "scale": 1.0,
        "parts": {"plate": [{"box": [0.03, 0.03, 0.005], "pos": [0, 0, 0.005]}],
                  "block": [{"box": [0.012, 0.012, 0.012], "pos": [0, 0, 0.012]}],
                  "screw": [{"cylinder": [0.003, 0.006], "pos": [0, 0, -0.006]},
                            {"cylinder": [0.005, 0.002], "pos": [0, 0, 0.002]}]},
        "slots": [{"id": "plate.0", "type": "plate", "pos": [0, 0, 0], "parent": None, "build": [1, 0, 0, 0]},
                  {"id": "block.0", "type": "block", "pos": [-0.01, -0.01, 0.01], "axis": [0, 0, 1],
                   "parent": "plate.0"},
                  {"id": "screw.0", "type": "screw", "pos": [0.018, 0.018, 0.01], "axis": [0, 0, 1],
                   "parent": "plate.0"}],
        "mates": [["plate.0", "screw.0"]],
    }
    data.update(changes)
    return data


def cell_data() -> Any:
    return yaml.safe_load((ROOT / "cells" / "single-arm.yaml").read_text())


def tiny_inputs(geometry: dict[str, Any] | None = None, cell: Any = None) -> tuple[Any, ...]:
    catalog = parse_catalog(CATALOG)
    graph = build(catalog, manual("plate block screw"))
    raw = cell_data() if cell is None else cell
    the_cell = parse_cell(raw)
    plan = schedule(problem(graph, the_cell), "sequential", Options())
    geo = parse_geometry(geometry or geometry_data(), lambda name: ())
    scene = parse_scene(the_cell, raw["scene"])
    return graph, the_cell, scene, geo, plan


@pytest.fixture(scope="module")
def tiny_run() -> tuple[Any, Any, dict[str, Any]]:
    graph, cell, scene, geo, plan = tiny_inputs()
    prep = prepare(graph, cell, scene, geo, plan)
    traj = Runner(graph, plan, prep).run()
    executed = simulate(prep, traj)
    value = json.loads(json.dumps(record(prep, plan, traj, executed, "rrtconnect")))
    return prep, plan, value


def test_tiny_product_runs_and_verifies(tiny_run: tuple[Any, Any, dict[str, Any]]) -> None:
    prep, plan, value = tiny_run
    verdict = verify(prep, plan, value)
    assert verdict.ok, verdict.violations
    assert verdict.max_position_error_mm < 1.0 and verdict.max_angle_error_deg < 1.0
    kinds = [e["kind"] for e in value["executed"]["arm"]]
    assert kinds == [p.kind.value for p in plan.lanes[0].primitives]
    # a primitive starts at its scheduled start or later, never ahead of the plan
    assert all(e["start"] >= e["scheduled"][0] - 1e-9 for e in value["executed"]["arm"])
    assert value["metrics"]["motions"] >= 3


def test_a_primitive_waits_only_for_what_the_schedule_ends_before_it() -> None:
    from types import SimpleNamespace

    from atsg.plan.timeline import Kind, Primitive

    def ready(reclaim: bool, start_s: float) -> float:
        # the other arm's primitives: scheduled to end at 10 s (done at 14 s) and at 20 s (done at 21 s);
        # this arm's own (done at 30 s) never holds it back: its arm being free does
        runner = SimpleNamespace(reclaim=reclaim, delay=4.0,
                                 finished=[(10.0, 14.0, "right"), (20.0, 21.0, "right"), (12.0, 30.0, "left")])
        p = Primitive(Kind.PICK, int(start_s * 1000), int(start_s * 1000) + 1500, "u1", "gripper")
        return float(Runner._ready(runner, "left", p))  # type: ignore[arg-type]

    assert ready(True, 5.0) == 5.0  # nothing ends before it: its scheduled start
    assert ready(True, 12.0) == 14.0  # after the 10 s primitive, done late
    assert ready(True, 20.0) == 21.0  # and after the 20 s one
    assert ready(True, 25.0) == 25.0  # the overruns are taken up by then: never before its scheduled start
    assert ready(False, 25.0) == 29.0  # the global shift: the scheduled start plus every overrun so far


def test_verifier_catches_a_misplaced_part(tiny_run: tuple[Any, Any, dict[str, Any]]) -> None:
    prep, plan, value = tiny_run
    moved = json.loads(json.dumps(value))
    block = next(p for p in moved["parts"] if p["slot"] == "block.0")
    block["final"][0] += 0.002  # 2 mm off its slot
    verdict = verify(prep, plan, moved)
    assert not verdict.ok
    assert any("block.0" in v and "from its slot" in v for v in verdict.violations)


def test_verifier_catches_a_colliding_trajectory(tiny_run: tuple[Any, Any, dict[str, Any]]) -> None:
    prep, plan, value = tiny_run
    bad = json.loads(json.dumps(value))
    q = bad["arms"][0]["q"]
    mid = len(q) // 2
    for k in range(mid, mid + 5):
        q[k] = [0.0, 0.6, 0.0, 0.0, 0.0, 0.0]  # the upper arm swung down through the table
    verdict = verify(prep, plan, bad)
    assert not verdict.ok
    assert any("collides" in v and "table" in v for v in verdict.violations)


def test_a_free_motion_goes_on_to_another_ik_branch_where_the_first_is_shut_in() -> None:
    """A goal branch can be collision-free and yet reached by no search (the steel rack's pick of its
    7th unit on the single-arm cell: the nearest branch at the bolt's approach had the upper arm down among
    the trays, shut in by them). Here a planner that never reaches the first branch stands for that: the
    free motion alone to it gives up (as before), the motion to the pose's branches goes on to the next
    and reaches it, one retry reported."""
    from atsg.sim.motion import Planned

    graph, cell, scene, geo, plan = tiny_inputs()
    prep = prepare(graph, cell, scene, geo, plan)
    runner = Runner(graph, plan, prep, line_first=False)
    pose = np.eye(4)
    pose[:3, :3] = np.diag([1.0, -1.0, -1.0])  # pointing down, over the table
    pose[:3, 3] = (0.22, 0.0, 0.25)
    home = runner.arms["arm"].q
    check = runner._checker("arm", 0.0, set())
    branches = list(runner._iks("arm", pose, home, 0.0, set()))
    shut = branches[0]
    reachable = next(q for q in branches[1:] if direct(lambda x: not check(x), home, q, 0.02))

    def planner(valid: Any, start: np.ndarray, goal: np.ndarray, *rest: Any) -> Planned | None:
        return None if np.allclose(goal, shut) else Planned((start, goal), 0.0)

    runner.planner = planner
    with pytest.raises(UnreachableError, match="no collision-free path"):
        runner._free("arm", 0.0, shut, "the shut-in branch alone", set())
    end, k = runner._free_to("arm", 0.0, iter([shut, reachable]), "to any branch", set())
    assert k == 1 and np.allclose(runner.arms["arm"].q, reachable) and end > 0.0
    assert runner.motions[-1]["what"] == "to any branch" and runner.motions[-1]["retries"] == 1


def _dual_tiny_runner(at: tuple[float, float, float]) -> tuple[Runner, np.ndarray]:
    """Return a runner of the tiny product on the dual-arm cell, both arms home, and a tool pose pointing
    down at ``at``."""
    raw = yaml.safe_load((ROOT / "cells" / "dual-arm.yaml").read_text())
    graph, cell, scene, geo, plan = tiny_inputs(cell=raw)
    pose = np.eye(4)
    pose[:3, :3] = np.diag([1.0, -1.0, -1.0])
    pose[:3, 3] = at
    return Runner(graph, plan, prepare(graph, cell, scene, geo, plan)), pose


def test_an_idle_arm_at_home_still_in_the_way_parks_where_it_leaves_the_other_free() -> None:
    """The tall rack's dual-arm run stopped at the pick of its 51st unit: the left arm's wrist, reaching
    into the tray beside the right arm, met the right upper arm, and the right arm, idle at home, was
    never sent anywhere (before, an arm in the way was only sent home). Here the left arm reaches over
    the table past the right arm's base: at home the right arm is in its way; it parks, leant away, where
    the left arm's pose is free."""
    runner, pose = _dual_tiny_runner((0.44, 0.0, 0.25))
    reach = next(q for q in runner._iks("left", pose, runner.arms["left"].q, 0.0, set())
                 if "arm/right/" in runner._why("left", 0.0, q, set()))
    home = runner.arms["right"].q.copy()
    runner._park_idle("left", 0.0)  # as before: nothing to keep clear, and it is home already
    assert runner.parks == 0 and np.allclose(runner.arms["right"].q, home)
    runner._park_idle("left", 0.0, [reach])
    assert runner.parks == 1 and not np.allclose(runner.arms["right"].q, home)
    end = runner.arms["right"].t
    assert runner._why("left", end, reach, set()) == "clear"
    assert runner.motions[-1]["arm"] == "right" and runner.motions[-1]["what"].startswith("park")


def test_a_goal_in_an_idle_arms_way_gives_way_to_a_branch_that_is_free() -> None:
    """A pose one IK branch of which the right arm at home is in the way of, the right arm idle with
    nowhere to park that frees it (no park pose here): the left arm waits once (the right arm's chance to
    move), then takes a branch the right arm leaves free (before, it waited for the right arm, which did
    not move, until it gave up)."""
    runner, pose = _dual_tiny_runner((0.36, 0.0, 0.10))  # the wrist low beside the right arm's base
    runner._park_poses = lambda name: []  # type: ignore[method-assign]
    branches = list(runner._iks("left", pose, runner.arms["left"].q, 0.0, set()))
    blocked = [q for q in branches if "arm/right/" in runner._why("left", 0.0, q, set())]
    free = [q for q in branches if runner._why("left", 0.0, q, set()) == "clear"]
    assert blocked and free
    end, k = runner._free_to("left", 0.0, iter([blocked[0], *free]), "to the pose", set())
    assert k >= 1 and runner.parks == 0 and runner.motions[-1]["waited"] == pytest.approx(0.2)
    assert runner._why("left", end, runner.arms["left"].q, set()) == "clear"


def side_screw_data() -> dict[str, Any]:
    """The tiny product with its screw driven sideways into the block (along +y), made a post (7 cm tall)."""
    data = geometry_data()
    data["parts"]["block"] = [{"box": [0.012, 0.012, 0.035], "pos": [0, 0, 0.035]}]
    data["slots"][2].update({"pos": [-0.01, -0.022, 0.06], "quat": [0.7071068, 0.7071068, 0, 0],
                             "axis": [0, -1, 0]})
    data["mates"] = [["block.0", "screw.0"]]
    return data


def _side_screw_run() -> tuple[Any, Any, dict[str, Any]]:
    graph, cell, scene, geo, plan = tiny_inputs(side_screw_data())
    prep = prepare(graph, cell, scene, geo, plan)
    traj = Runner(graph, plan, prep).run()
    value = json.loads(json.dumps(record(prep, plan, traj, simulate(prep, traj), "rrtconnect")))
    return prep, plan, value


def test_a_screw_waits_standing_and_is_driven_about_its_own_axis() -> None:
    prep, plan, value = _side_screw_run()
    # on the tray the screw stands on its axis, head up (its slot's axis, -y once joined, points up)
    start = prep.layout.starts["screw.0"]
    axis_part = prep.targets["screw.0"][:3, :3].T @ np.array([0.0, -1.0, 0.0])
    assert float((start[:3, :3] @ axis_part)[2]) > 0.999
    verdict = verify(prep, plan, value)
    assert verdict.ok, verdict.violations
    # the verifier held the screw's motion to its axis (check 5): there was one to hold
    screwed = {p.unit for lane in plan.lanes for p in lane.primitives
               if p.kind.value == "motion" and p.motion == "screw"}
    assert screwed and screwed <= {e["unit"] for e in value["executed"]["arm"] if e["kind"] == "motion"}


def test_the_verifier_refuses_a_screw_turned_about_another_axis(monkeypatch: pytest.MonkeyPatch) -> None:
    # The old behaviour: no tool drives about its axis, so the screw waits lying on its side as it is
    # joined and is held from above, and the "screw" turns the tool about the tool's own axis, across the
    # screw's: the verifier names it.
    monkeypatch.setattr("atsg.sim.cellmodel.DRIVERS", frozenset())
    prep, plan, value = _side_screw_run()
    verdict = verify(prep, plan, value)
    assert any("screw of" in v and "off the screw's axis" in v for v in verdict.violations), verdict.violations


def test_collision_checker_sees_the_table_and_allows_what_it_is_told() -> None:
    graph, cell, scene, geo, plan = tiny_inputs()
    prep = prepare(graph, cell, scene, geo, plan)
    world = World(prep.xml, prep.geometry, cell.arm_names)
    home = np.array(scene.arms[0].home)
    tools = {"arm": "gripper"}
    assert world.collisions(State({"arm": home}, tools, prep.starts)) == []
    down = np.array([0.0, 0.6, 0.0, 0.0, 0.0, 0.0])
    hits = world.collisions(State({"arm": down}, tools, prep.starts))
    assert any("table" in (c.a, c.b) for c in hits)
    # A part moved into another collides, unless the pair is allowed.
    parts = dict(prep.starts)
    parts["block.0"] = prep.starts["plate.0"]
    hits = world.collisions(State({"arm": home}, tools, parts))
    assert any({c.a, c.b} == {"part/block.0", "part/plate.0"} for c in hits)
    allowed = [(world.mask(["part/block.0"]), world.mask(["part/plate.0"]))]
    assert not [c for c in world.collisions(State({"arm": home}, tools, parts), allowed=allowed)
                if {c.a, c.b} == {"part/block.0", "part/plate.0"}]


def test_a_part_in_an_opening_is_inside_until_it_is_out_of_it() -> None:
    from atsg.sim.grasp import EMBED_STEP, embedded

    # The plate gets two walls: the block sits between them (0.6 mm of play a side) and slides out along y;
    # untouched in its slot, it is still inside until its face has passed the plate's edge (0.042 m out).
    walls = [{"box": [0.003, 0.03, 0.02], "pos": [x, 0, 0.03]} for x in (-0.0156, 0.0156)]
    data = geometry_data()
    data["parts"]["plate"] = [{"box": [0.03, 0.03, 0.005], "pos": [0, 0, 0.005]}, *walls]
    data["slots"][1].update({"pos": [0, 0, 0.01], "axis": [0, 1, 0]})
    data["slots"][2].update({"pos": [0, 0.024, 0.01]})
    graph, cell, scene, geo, plan = tiny_inputs(data)
    prep = prepare(graph, cell, scene, geo, plan)
    world = World(prep.xml, prep.geometry, cell.arm_names)
    world.tolerance = 0.0003
    state = State({"arm": np.array(scene.arms[0].home)}, {"arm": "gripper"}, prep.finals)
    block = {"block.0": prep.finals["block.0"]}
    out = embedded(world, state, block, {"plate.0"}, np.array([0.0, 1.0, 0.0]))
    assert 0.042 - 1e-9 <= out <= 0.042 + 2 * EMBED_STEP
    # Lifted out of the top instead, it is out once its bottom has passed the walls' top (0.04 m up); with
    # nothing to join it is clear at once.
    up = embedded(world, state, block, {"plate.0"}, np.array([0.0, 0.0, 1.0]))
    assert 0.04 - 1e-9 <= up <= 0.04 + 2 * EMBED_STEP
    assert embedded(world, state, block, set(), np.array([0.0, 1.0, 0.0])) == 0.0


def test_no_part_waits_within_an_arms_inner_limit() -> None:
    from atsg.sim.scene import INNER

    # a tray region that runs up to the arm's base: the parts go beyond the UR3e's inner limit (d4, plus
    # room for a grasp), where a wrist pointing down can reach them, not at the region's start
    raw = cell_data()
    raw["scene"]["trays"]["regions"] = [[[0.0, 0.0], [0.3, 0.4]]]
    graph, cell, scene, geo, plan = tiny_inputs(cell=raw)
    prep = prepare(graph, cell, scene, geo, plan)
    assert INNER > 0.02
    for tray in prep.layout.trays:
        nearest = np.hypot(max(tray.low[0], 0.0), max(tray.low[1], 0.0))
        # a tray's pad is a third of the gap (8 mm) larger than its part
        assert nearest >= scene.robot.d[3] + 0.02, tray
    assert min(t.low[1] for t in prep.layout.trays) < 0.2  # and the rows do use the region beside the base


def test_a_part_standing_upright_keeps_its_neighbours_off_by_half_its_height() -> None:
    # the block made a post (8 cm tall, 2.4 cm wide): the screw's pad beside it leaves room for a wrist
    data = geometry_data()
    data["parts"]["block"] = [{"box": [0.012, 0.012, 0.04], "pos": [0, 0, 0.04]}]
    graph, cell, scene, geo, plan = tiny_inputs(data)
    trays = {t.type: t for t in prepare(graph, cell, scene, geo, plan).layout.trays}
    post, screw = trays["block"], trays["screw"]
    apart = max(max(screw.low[k] - post.high[k], post.low[k] - screw.high[k]) for k in (0, 1))
    assert apart > 0.02  # 1.5 cm of room, the gap, less the pads' rims (0.8 mm without the room)


# --- bad input --------------------------------------------------------------------------------------

def test_geometry_missing_a_type_is_refused() -> None:
    data = geometry_data()
    data["parts"] = {k: v for k, v in data["parts"].items() if k != "screw"}
    data["slots"] = [s for s in data["slots"] if s["type"] != "screw"]
    data["mates"] = []
    graph, cell, scene, _, plan = tiny_inputs()
    geo = parse_geometry(data, lambda name: ())
    with pytest.raises(GeometryError, match="no shape for type 'screw'"):
        prepare(graph, cell, scene, geo, plan)


def test_geometry_with_too_few_slots_is_refused() -> None:
    data = geometry_data()
    data["slots"] = [s for s in data["slots"] if s["type"] != "block"]
    graph, cell, scene, _, plan = tiny_inputs()
    with pytest.raises(GeometryError, match="0 slots of type 'block'"):
        prepare(graph, cell, scene, parse_geometry(data, lambda name: ()), plan)


def test_parts_colliding_in_their_slots_are_refused() -> None:
    data = geometry_data()
    data["slots"][1] = {**data["slots"][1], "pos": [0, 0, 0.0]}  # the block sunk into the plate
    graph, cell, scene, _, plan = tiny_inputs()
    with pytest.raises(GeometryError, match="collide in their own slots"):
        prepare(graph, cell, scene, parse_geometry(data, lambda name: ()), plan)


def test_scene_without_an_arm_place_is_refused() -> None:
    raw = cell_data()
    raw["scene"]["arms"] = {"other": raw["scene"]["arms"]["arm"]}
    with pytest.raises(CellError, match="arm 'arm' of the cell has no place"):
        parse_scene(parse_cell(raw), raw["scene"])


def test_an_unreachable_tray_names_the_arm_and_the_part() -> None:
    raw = cell_data()
    raw["scene"]["trays"]["regions"] = [[[0.9, 0.5], [1.2, 0.8]]]  # beyond the UR3e's reach
    graph, cell, scene, geo, plan = tiny_inputs(cell=raw)
    prep = prepare(graph, cell, scene, geo, plan)
    with pytest.raises(UnreachableError, match=r"arm arm cannot reach part block\.0"):
        Runner(graph, plan, prep).run()


# --- the command ------------------------------------------------------------------------------------

def _plan_dir(tmp: Path, cell: str = "single-arm") -> Path:
    tmp.mkdir(parents=True)
    from atsg.io import atsg_json
    from atsg.plan import plan_json

    graph, the_cell, _, _, _ = tiny_inputs(cell=yaml.safe_load((ROOT / "cells" / f"{cell}.yaml").read_text()))
    prob = problem(graph, the_cell)
    plan = schedule(prob, "sequential", Options())
    (tmp / "atsg.json").write_text(atsg_json.dumps(graph))
    (tmp / "plan.json").write_text(plan_json.dumps(plan, prob))
    (tmp / "geometry.yaml").write_text(yaml.safe_dump(geometry_data()))
    return tmp


def test_cli_refuses_a_plan_for_another_cell(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from atsg.cli import app

    plan_dir = _plan_dir(tmp_path / "in")
    result = CliRunner().invoke(app, ["sim", str(plan_dir), "--cell", "dual-arm", "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert "not a plan of this ATSG on cell 'dual-arm'" in result.output
    assert not (tmp_path / "out").exists()


def test_cli_refuses_a_geometry_of_too_few_slots(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from atsg.cli import app

    plan_dir = _plan_dir(tmp_path / "in")
    data = geometry_data()
    data["slots"] = [s for s in data["slots"] if s["type"] != "block"]
    (plan_dir / "geometry.yaml").write_text(yaml.safe_dump(data))
    result = CliRunner().invoke(app, ["sim", str(plan_dir), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert "geometry.yaml: slots: 0 slots of type 'block'" in result.output
    assert not (tmp_path / "out").exists()


# --- geometry from a product, and its file round trip ------------------------------------------------

def test_product_geometry_round_trips_and_matches_the_example() -> None:
    from atsg.sim.from_product import geometry_files, product_geometry
    from atsg.synth import read_product

    product = read_product("office-chair")
    geometry, _ = product_geometry(product)
    files = geometry_files(product)

    def mesh(name: str) -> tuple[tuple[float, float, float], ...]:
        rows = [line.split() for line in files[name].splitlines()]
        return tuple((float(r[1]), float(r[2]), float(r[3])) for r in rows if r and r[0] == "v")

    back = parse_geometry(yaml.safe_load(files["geometry.yaml"]), mesh)
    assert [s.id for s in back.slots] == [s.id for s in geometry.slots]
    for a, b in zip(back.slots, geometry.slots, strict=True):
        assert np.allclose(a.pos, b.pos, atol=1e-6) and np.allclose(a.quat, b.quat, atol=1e-6)
        assert a.parent == b.parent
    assert back.mates == geometry.mates and back.scale == geometry.scale
    for kind, shapes in geometry.parts.items():
        assert len(back.parts[kind]) == len(shapes)
        assert np.allclose(back.parts[kind][0].vertices, shapes[0].vertices, atol=1e-6)
    # the bundled example is what atsg synth writes for the office-chair product
    assert (ROOT / "examples" / "office-chair" / "geometry.yaml").read_text() == files["geometry.yaml"]
    # a screw joined onto the seat sits in the seat's assembly, coming from above its head
    screws = [s for s in geometry.slots if s.type == "screw"]
    assert len(screws) == 8 and all(s.parent == "seat.0" for s in screws)
    assert len([s for s in geometry.slots if s.type == "caster"]) == 5


def test_cli_runs_verifies_and_reverifies_a_run(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from atsg.cli import app

    plan_dir = _plan_dir(tmp_path / "in")
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["sim", str(plan_dir), "--out", str(out), "--no-video"])
    assert result.exit_code == 0, result.output
    assert "verified: True" in result.output
    value = json.loads((out / "sim.json").read_text())
    assert value["metrics"]["verified"] is True
    assert {"plan.json", "atsg.json", "geometry.yaml", "cell.yaml"} <= {p.name for p in out.iterdir()}
    again = CliRunner().invoke(app, ["sim", "--verify", str(out)])
    assert again.exit_code == 0 and "verified" in again.output
    block = next(p for p in value["parts"] if p["slot"] == "block.0")
    block["final"][2] += 0.003
    (out / "sim.json").write_text(json.dumps(value))
    bad = CliRunner().invoke(app, ["sim", "--verify", str(out)])
    assert bad.exit_code == 1
    assert "part block.0 ends" in bad.output and "from its slot" in bad.output


def test_cli_unreachable_exits_1_with_what_was_done(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from atsg.cli import app

    plan_dir = _plan_dir(tmp_path / "in")
    raw = cell_data()
    raw["scene"]["trays"]["regions"] = [[[0.9, 0.5], [1.2, 0.8]]]  # beyond the UR3e's reach
    (tmp_path / "far.yaml").write_text(yaml.safe_dump(raw))
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["sim", str(plan_dir), "--cell", str(tmp_path / "far.yaml"), "--out", str(out)])
    assert result.exit_code == 1
    assert "arm arm cannot reach part block.0" in result.output
    value = json.loads((out / "sim.json").read_text())
    assert value["metrics"]["verified"] is False and "cannot reach" in value["error"]
    # the stopped run is said to be one, not verified (it crashed on the missing joint trajectory once)
    again = CliRunner().invoke(app, ["sim", "--verify", str(out)])
    assert again.exit_code == 1
    assert again.output.startswith(f"atsg: error: {out / 'sim.json'}: the run stopped before its end (arm arm ")
    del value["error"]
    (out / "sim.json").write_text(json.dumps(value))
    bad = CliRunner().invoke(app, ["sim", "--verify", str(out)])
    assert (bad.exit_code, bad.output) == (2, f"atsg: error: {out / 'sim.json'}: not a run written by atsg sim: "
                                              "no times, arms, parts, tools, assignment\n")
