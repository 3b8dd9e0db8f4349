"""``atsg run`` goes on to plan the ATSG for a robot cell, and refuses a bad cell before any work."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from atsg.cli import app
from tests.corpus import EXAMPLES

MANUAL = EXAMPLES / "office-chair-manual"
runner = CliRunner()


def run(out: Path, *more: str) -> tuple[int, str, str]:
    args = ["run", str(MANUAL / "manual.pdf"), "--catalog", str(MANUAL / "catalog.yaml"), "--out", str(out),
            "--detector", "labels", "--labels", str(LABELS), "--no-render", *more]
    result = runner.invoke(app, args)
    return result.exit_code, result.stdout, result.stderr


LABELS = MANUAL / "truth-detections.json"
# The truth's images are named image-1, ...; the run's page-001, ...: matched in order, with this warning.
IN_ORDER = (f"warning: {LABELS}: no label names an image of this manual; matched its 7 label images to the "
            "instruction images in order\n")


def built_line(out: Path, written: str) -> str:
    # The labels detector hands over the truth's 34 boxes of the step images; decoding takes them all.
    return (f"office-chair: 7 images (1 parts list), 41 detections, 17 units (16 from detections, 1 added by the "
            "count check), consistent; wrote images/, overlays/, "
            f"detections.json, decode.json, {written} to {out}\n"
            "decoding: took 34 of 34 candidates, refused 0 above their threshold, took 0 below it\n")


@pytest.mark.slow  # cpsat on the chair
def test_run_plans_for_the_dual_arm_cell_by_default(tmp_path: Path) -> None:
    code, out, err = run(tmp_path / "o")
    assert code == 0, err
    plan = json.loads((tmp_path / "o/plan.json").read_text())
    assert plan["cell"] == "dual-arm" and plan["scheduler"] == "cpsat"
    # cpsat's threads may settle on another optimal plan: the idle times are the plan's own
    idle = plan["metrics"]["idle"]
    assert out == built_line(tmp_path / "o", "atsg.json, report.md") + (
        "office-chair on dual-arm (fixture), cpsat: makespan 104 s, lower bound 104 s (ratio 1.000, optimal); "
        f"tool changes: left 0, right 0; idle: left {idle['left']:g} s, right {idle['right']:g} s; wrote plan.json, "
        "gantt.png, domain.pddl, problem.pddl, plan.pddl, plan.bt.xml, plan.csv\n")
    assert idle["left"] + idle["right"] == 2 * 104 - 144.5  # two arms for 104 s, 144.5 s of work
    assert err == IN_ORDER


def test_run_with_cell_none_does_not_plan(tmp_path: Path) -> None:
    code, out, err = run(tmp_path / "o", "--cell", "none")
    assert (code, out, err) == (0, built_line(tmp_path / "o", "atsg.json, report.md"), IN_ORDER)
    assert (tmp_path / "o/atsg.json").exists() and not (tmp_path / "o/plan.json").exists()


def test_a_bad_cell_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    (tmp_path / "cell.yaml").write_text("arms: []\n")
    code, out, err = run(tmp_path / "o", "--cell", str(tmp_path / "cell.yaml"))
    assert (code, out) == (2, "")
    assert err == f"atsg: error: {tmp_path / 'cell.yaml'}: cell: missing\n"
    assert not (tmp_path / "o").exists()
