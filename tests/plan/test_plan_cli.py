"""``atsg plan`` through typer's CliRunner: outputs, exit codes, one-line errors, nothing written on bad input."""

from __future__ import annotations

import json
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


def one_line_error(code: int, err: str, expected_code: int, *fragments: str) -> None:
    assert code == expected_code, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("atsg: error: "), err
    for f in fragments:
        assert f in lines[0], lines[0]


def test_plan_writes_every_output_and_validates(chair: Path, tmp_path: Path) -> None:
    code, out, err = run(chair, "--cell", CELLS / "dual-arm.yaml", "--out", tmp_path / "p", "--scheduler", "list")
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == OUTPUTS
    assert "office-chair on dual-arm (fixture), list: makespan" in out and "lower bound 104 s" in out
    plan = json.loads((tmp_path / "p/plan.json").read_text())
    assert plan["schema"] == "atsg-plan/1" and plan["metrics"]["lower_bound"] == 104.0
    assert {a["arm"] for a in plan["arms"]} == {"left", "right"} and len(plan["tasks"]) == 17
    code, out, err = run(chair, "--cell", CELLS / "dual-arm.yaml", "--validate", tmp_path / "p/plan.json")
    assert code == 0, err
    assert "valid" in out


def test_default_cell_and_cpsat(chair: Path, tmp_path: Path) -> None:
    code, out, err = run(chair, "--out", tmp_path / "p", "--time-limit", "5", "--workers", "1")
    assert code == 0, err
    assert "cpsat: makespan 104 s" in out and "optimal" in out
    assert json.loads((tmp_path / "p/plan.json").read_text())["metrics"]["optimal"] is True


def test_single_arm_by_name(chair: Path, tmp_path: Path) -> None:
    code, out, err = run(chair, "--cell", "single-arm", "--out", tmp_path / "p", "-s", "sequential")
    assert code == 0, err
    assert "makespan 164.5 s" in out


@pytest.mark.parametrize(("edit", "fragments"), [
    ({"arms": [{"name": "left", "tools": ["gripper"]}]}, ("cell.yaml: unit u2 needs tool 'wrench'",)),
    ({"durations": {"pick": -1, "move": 1, "release": 1}}, ("cell.yaml: durations.pick: a duration must be >= 0",)),
    ({"arms": []}, ("cell.yaml: arms: the cell needs at least one arm",)),
])
def test_bad_cells_exit_2_and_write_nothing(chair: Path, tmp_path: Path, edit: dict[str, Any],
                                            fragments: tuple[str, ...]) -> None:
    path = write_cell(tmp_path, cell_dict(**edit))
    code, _, err = run(chair, "--cell", path, "--out", tmp_path / "p")
    one_line_error(code, err, 2, *fragments)
    assert not (tmp_path / "p").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["cell.yaml"]  # no staging folder left behind


def test_atsg_of_another_schema_version(chair: Path, tmp_path: Path) -> None:
    data = json.loads(chair.read_text())
    data["schema"] = "atsg/99"
    other = tmp_path / "atsg.json"
    other.write_text(json.dumps(data))
    code, _, err = run(other, "--out", tmp_path / "p")
    one_line_error(code, err, 2, "atsg.json: schema 'atsg/99' is not 'atsg/1'")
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
    code, _out, err = run(chair, "--validate", edited, "--out", tmp_path / "q")
    one_line_error(code, err, 1, "edited.json: arm ", "u2", "uses 'gripper'")
    assert not (tmp_path / "q").exists()


def test_a_plan_file_that_is_not_one_exits_2(chair: Path, tmp_path: Path) -> None:
    bad = tmp_path / "plan.json"
    bad.write_text('{"schema": "atsg-plan/1", "arms": []}')
    code, _, err = run(chair, "--validate", bad)
    one_line_error(code, err, 2, "plan.json: not a plan.json: missing field")
    bad.write_text("{nope")
    one_line_error(*run(chair, "--validate", bad)[::2], 2, "not valid JSON")


def test_validate_then_write_the_exports(chair: Path, tmp_path: Path) -> None:
    assert run(chair, "--out", tmp_path / "p", "-s", "sequential")[0] == 0
    code, _, err = run(chair, "--validate", tmp_path / "p/plan.json", "--out", tmp_path / "q")
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "q").iterdir()) == OUTPUTS
    a = plan_json.load(json.loads((tmp_path / "p/plan.json").read_text()))
    b = plan_json.load(json.loads((tmp_path / "q/plan.json").read_text()))
    assert a.lanes == b.lanes


@pytest.mark.parametrize(("args", "fragment"), [
    (("--scheduler", "magic"), "--scheduler: unknown scheduler 'magic'; choose from sequential, list, cpsat"),
    ((), "--out: the folder to write the plan into is required"),
    (("--cell", "no-such-cell.yaml"), "no-such-cell.yaml: no such file"),
])
def test_bad_options_exit_2(chair: Path, tmp_path: Path, args: tuple[str, ...], fragment: str) -> None:
    extra = () if "--out" in fragment else ("--out", str(tmp_path / "p"))
    code, _, err = run(chair, *args, *extra)
    one_line_error(code, err, 2, fragment)
    assert not (tmp_path / "p").exists()


def test_missing_atsg_json(tmp_path: Path) -> None:
    code, _, err = run(tmp_path / "nope.json", "--out", tmp_path / "p")
    one_line_error(code, err, 2, "nope.json: no such file")
