"""``atsg plan`` through typer's CliRunner: outputs, exit codes, one-line errors, nothing written on bad input."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from atsg.cli import app
from atsg.io import atsg_json
from atsg.io.guard import MARKER
from atsg.plan import plan_json
from tests.corpus import built
from tests.plan.helpers import CELLS, cell_dict

runner = CliRunner()
OUTPUTS = [MARKER, "domain.pddl", "gantt.png", "plan.bt.xml", "plan.csv", "plan.json", "plan.pddl", "problem.pddl"]


LIST_DUAL = ("office-chair on dual-arm (fixture), list: makespan 104 s, lower bound 104 s (ratio 1.000, heuristic); "
             "tool changes: left 0, right 0; idle: left 39.5 s, right 24 s")


def wrote(out: Path) -> str:
    return f"wrote plan.json, gantt.png, domain.pddl, problem.pddl, plan.pddl, plan.bt.xml, plan.csv to {out}\n"


def run(*args: str | Path) -> tuple[int, str, str]:
    result = runner.invoke(app, ["plan", *(str(a) for a in args)])
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture(scope="module")
def chair(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("chair") / "atsg.json"
    path.write_text(atsg_json.dumps(built("office-chair")))
    return path


def write_cell(tmp: Path, data: dict[str, Any]) -> Path:
    path = tmp / "cell.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def one_line_error(code: int, err: str, expected_code: int, message: str) -> None:
    assert (code, err) == (expected_code, f"atsg: error: {message}\n")


def test_plan_writes_every_output_and_validates(chair: Path, tmp_path: Path) -> None:
    code, out, err = run(chair, "--cell", CELLS / "dual-arm.yaml", "--out", tmp_path / "p", "--scheduler", "list")
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == OUTPUTS
    assert out == f"{LIST_DUAL}\n{wrote(tmp_path / 'p')}"
    plan = json.loads((tmp_path / "p/plan.json").read_text())
    assert plan["schema"] == "atsg-plan/1" and plan["metrics"]["lower_bound"] == 104.0
    assert {a["arm"] for a in plan["arms"]} == {"left", "right"} and len(plan["tasks"]) == 17
    code, out, err = run(chair, "--cell", CELLS / "dual-arm.yaml", "--validate", tmp_path / "p/plan.json")
    assert (code, out, err) == (0, f"{tmp_path / 'p/plan.json'}: valid. {LIST_DUAL}\n", "")


def test_default_cell_and_cpsat(chair: Path, tmp_path: Path) -> None:
    code, out, err = run(chair, "--out", tmp_path / "p", "--time-limit", "5", "--workers", "1")
    assert code == 0, err
    solved = re.sub(r"\(\d+\.\d\d s\)", "(T s)", out)  # the solver's own time
    assert solved == ("office-chair on dual-arm (fixture), cpsat: makespan 104 s, lower bound 104 s (ratio 1.000, "
                      "optimal); tool changes: left 0, right 0; idle: left 39.5 s, right 24 s\n"
                      f"cpsat: makespan optimal; tool changes optimal (T s)\n{wrote(tmp_path / 'p')}")
    assert json.loads((tmp_path / "p/plan.json").read_text())["metrics"]["optimal"] is True


def test_single_arm_by_name(chair: Path, tmp_path: Path) -> None:
    code, out, err = run(chair, "--cell", "single-arm", "--out", tmp_path / "p", "-s", "sequential")
    assert (code, err) == (0, "")
    assert out == ("office-chair on single-arm (fixture), sequential: makespan 164.5 s, lower bound 144.5 s (ratio "
                   f"1.138, heuristic); tool changes: arm 4; idle: arm 0 s\n{wrote(tmp_path / 'p')}")


@pytest.mark.parametrize(("edit", "message"), [
    ({"arms": [{"name": "left", "tools": ["gripper"]}]},
     "unit u2 needs tool 'wrench' (to screw the screw), which no arm of cell 'dual-arm' carries (left: gripper)"),
    ({"durations": {"pick": -1, "move": 1, "release": 1}}, "durations.pick: a duration must be >= 0 (got -1)"),
    ({"arms": []}, "arms: the cell needs at least one arm"),
])
def test_bad_cells_exit_2_and_write_nothing(chair: Path, tmp_path: Path, edit: dict[str, Any], message: str) -> None:
    path = write_cell(tmp_path, cell_dict(**edit))
    code, _, err = run(chair, "--cell", path, "--out", tmp_path / "p")
    one_line_error(code, err, 2, f"{path}: {message}")
    assert not (tmp_path / "p").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["cell.yaml"]  # no staging folder left behind


def test_atsg_of_another_schema_version(chair: Path, tmp_path: Path) -> None:
    data = json.loads(chair.read_text())
    data["schema"] = "atsg/99"
    other = tmp_path / "atsg.json"
    other.write_text(json.dumps(data))
    code, _, err = run(other, "--out", tmp_path / "p")
    one_line_error(code, err, 2, f"{other}: schema 'atsg/99' is not 'atsg/1', the version this atsg reads")
    assert not (tmp_path / "p").exists()


def test_a_hand_edited_plan_that_breaks_a_constraint_exits_1(chair: Path, tmp_path: Path) -> None:
    assert run(chair, "--out", tmp_path / "p", "-s", "list")[0] == 0
    data = json.loads((tmp_path / "p/plan.json").read_text())
    lane = next(a for a in data["arms"] if any(p["unit"] == "u2" for p in a["timeline"]))
    for p in lane["timeline"]:
        if p["unit"] == "u2":
            p["tool"] = "gripper"
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(data))
    code, out, err = run(chair, "--validate", edited, "--out", tmp_path / "q")
    assert out == ""
    one_line_error(code, err, 1, f"{edited}: arm right: pick of u2 at 7 s uses 'gripper', but the arm carries "
                                 "'wrench': a tool change is missing")
    assert not (tmp_path / "q").exists()


def test_a_plan_file_that_is_not_one_exits_2(chair: Path, tmp_path: Path) -> None:
    bad = tmp_path / "plan.json"
    bad.write_text('{"schema": "atsg-plan/1", "arms": []}')
    code, _, err = run(chair, "--validate", bad)
    one_line_error(code, err, 2, f"{bad}: not a plan.json: missing field 'metrics'")
    bad.write_text("{nope")
    one_line_error(*run(chair, "--validate", bad)[::2], 2,
                   f"{bad}: not valid JSON: Expecting property name enclosed in double quotes at line 1, column 2")


def test_validate_then_write_the_exports(chair: Path, tmp_path: Path) -> None:
    assert run(chair, "--out", tmp_path / "p", "-s", "sequential")[0] == 0
    code, out, err = run(chair, "--validate", tmp_path / "p/plan.json", "--out", tmp_path / "q")
    assert (code, err) == (0, "")
    assert out == (f"{tmp_path / 'p/plan.json'}: valid. office-chair on dual-arm (fixture), sequential: makespan "
                   "164.5 s, lower bound 104 s (ratio 1.582, heuristic); tool changes: left 4, right 0; idle: left "
                   f"0 s, right 164.5 s\n{wrote(tmp_path / 'q')}")
    assert sorted(p.name for p in (tmp_path / "q").iterdir()) == OUTPUTS
    a = plan_json.load(json.loads((tmp_path / "p/plan.json").read_text()))
    b = plan_json.load(json.loads((tmp_path / "q/plan.json").read_text()))
    assert a.lanes == b.lanes


@pytest.mark.parametrize(("args", "message"), [
    (("--scheduler", "magic"), "--scheduler: unknown scheduler 'magic'; choose from sequential, list, cpsat"),
    ((), "--out: the folder to write the plan into is required (unless --validate)"),
    (("--cell", "no-such-cell.yaml"), "no-such-cell.yaml: no such file"),
])
def test_bad_options_exit_2(chair: Path, tmp_path: Path, args: tuple[str, ...], message: str) -> None:
    extra = () if "--out" in message else ("--out", str(tmp_path / "p"))
    code, _, err = run(chair, *args, *extra)
    one_line_error(code, err, 2, message)
    assert not (tmp_path / "p").exists()


def test_missing_atsg_json(tmp_path: Path) -> None:
    code, _, err = run(tmp_path / "nope.json", "--out", tmp_path / "p")
    one_line_error(code, err, 2, f"{tmp_path / 'nope.json'}: no such file")
