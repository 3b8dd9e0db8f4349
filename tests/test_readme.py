"""The README's commands work as written: each ``atsg`` line of its ``sh`` blocks, run in a folder that
holds the repository's examples, in the README's order, and ``atsg plan --validate PLAN.json``."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest
from typer.testing import CliRunner

from atsg.cli import app
from tests.corpus import ROOT

runner = CliRunner()


def readme_commands() -> list[list[str]]:
    """Return the arguments of every ``atsg`` command in the README's ``sh`` blocks, in order."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        joined = re.sub(r"\\\n\s*", " ", block)
        for line in joined.splitlines():
            words = shlex.split(line, comments=True)
            if words[:1] == ["atsg"]:
                commands.append(words[1:])
    return commands


# Commands that take minutes or inputs not in the repository (a real manual, a trained model, a folder of
# manuals, a simulation): this test checks they are written, and their own tests run them
# (tests/test_read_real.py, tests/test_train.py, tests/batch/, tests/sim/).
ELSEWHERE = {"catalog", "train", "batch", "sim"}


def runnable(args: list[str]) -> bool:
    """Whether this test runs the README command ``args``: not one of :data:`ELSEWHERE`, and not a run
    of what they would make (a real manual's catalog, a trained model)."""
    return args[0] not in ELSEWHERE and "--model" not in args and not any("real-manuals" in a for a in args)


def test_the_readme_has_the_commands_this_test_expects() -> None:
    assert [c[0] for c in readme_commands()] == ["build", "tables", "synth", "run", "eval", "catalog", "run",
                                                 "train", "run", "plan", "batch", "batch", "sim", "sim"]
    assert [c[0] for c in readme_commands() if runnable(c)] == ["build", "tables", "synth", "run", "eval", "plan"]
    assert "`atsg plan --validate PLAN.json`" in (ROOT / "README.md").read_text(encoding="utf-8")


def invoke(args: list[str]) -> tuple[int, str]:
    result = runner.invoke(app, args)
    return result.exit_code, result.stdout


@pytest.mark.slow
def test_the_readme_commands_run_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    (tmp_path / "cells").symlink_to(ROOT / "cells")
    monkeypatch.chdir(tmp_path)
    outputs = {}
    for args in filter(runnable, readme_commands()):
        code, out = invoke(args)
        outputs[args[0]] = out
        assert code == 0, (args, out)
    assert outputs["build"] == ("office-chair: 17 units, 71 nodes, consistent; wrote atsg.json, report.md, "
                                "report.html, atsg.svg, atsg.png to out/office-chair\n")
    assert outputs["tables"].startswith("Table II: node configuration per image\n")
    assert outputs["synth"] == "office-chair: 4 pages, 6 steps, 17 units; wrote 48 files to out/chair-manual\n"
    plan = re.sub(r"\(\d+\.\d\d s\)", "(T s)", outputs["plan"])
    assert plan == ("office-chair on dual-arm (fixture), cpsat: makespan 104 s, lower bound 104 s (ratio 1.000, "
                    "optimal); tool changes: left 0, right 0; idle: left 39.5 s, right 24 s\n"
                    "cpsat: makespan optimal; tool changes optimal (T s)\n"
                    "wrote plan.json, gantt.png, domain.pddl, problem.pddl, plan.pddl, plan.bt.xml, plan.csv to "
                    "out/office-chair\n"
                    "updated out/office-chair/report.html\n")
    # The README's validation, PLAN.json being the plan just written: its ATSG lies beside it, and it
    # names its cell.
    code, out = invoke(["plan", "--validate", "out/office-chair/plan.json"])
    assert code == 0
    assert out == ("out/office-chair/plan.json: valid. office-chair on dual-arm (fixture), cpsat: makespan 104 s, "
                   "lower bound 104 s (ratio 1.000, optimal); tool changes: left 0, right 0; idle: left 39.5 s, "
                   "right 24 s\n")


def test_validate_alone_names_what_it_cannot_find(tmp_path: Path) -> None:
    plan = tmp_path / "plan.json"
    plan.write_text('{"schema": "atsg-plan/1"}')
    result = runner.invoke(app, ["plan", "--validate", str(plan)])
    assert result.exit_code == 2
    assert result.stderr == f"atsg: error: {plan}: not a plan.json: missing field 'metrics'\n"
    result = runner.invoke(app, ["plan"])
    assert result.exit_code == 2
    assert result.stderr == "atsg: error: --out: the folder to write the plan into is required (unless --validate)\n"


def test_validate_alone_asks_for_a_cell_the_plan_names_but_atsg_does_not_ship(tmp_path: Path) -> None:
    from atsg.io import atsg_json
    from atsg.plan import make_plan, plan_json
    from atsg.plan.cell import read_cell
    from tests.corpus import built

    graph = built("office-chair")
    cell, _ = read_cell("dual-arm")
    plan = plan_json.dump(make_plan(graph, cell, "list"))
    plan["cell"] = "my-cell"
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    (tmp_path / "atsg.json").write_text(atsg_json.dumps(graph))
    result = runner.invoke(app, ["plan", "--validate", str(tmp_path / "plan.json")])
    assert result.exit_code == 2
    assert result.stderr == (f"atsg: error: {tmp_path / 'plan.json'}: the plan names cell 'my-cell', which is no "
                             "bundled cell (dual-arm, single-arm): give its file with --cell\n")
