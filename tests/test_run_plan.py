"""``atsg run`` goes on to plan the ATSG for a robot cell, and refuses a bad cell before any work."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from atsg.cli import app
from tests.corpus import EXAMPLES

MANUAL = EXAMPLES / "office-chair-manual"
runner = CliRunner()


def run(out: Path, *more: str) -> tuple[int, str]:
    args = ["run", str(MANUAL / "manual.pdf"), "--catalog", str(MANUAL / "catalog.yaml"), "--out", str(out),
            "--detector", "labels", "--labels", str(MANUAL / "truth-detections.json"), "--no-render", *more]
    result = runner.invoke(app, args)
    return result.exit_code, result.stdout + result.stderr


def test_run_plans_for_the_dual_arm_cell_by_default(tmp_path: Path) -> None:
    code, out = run(tmp_path / "o")
    assert code == 0, out
    plan = json.loads((tmp_path / "o/plan.json").read_text())
    assert plan["cell"] == "dual-arm" and "makespan 104 s" in out


def test_run_with_cell_none_does_not_plan(tmp_path: Path) -> None:
    code, out = run(tmp_path / "o", "--cell", "none")
    assert code == 0, out
    assert (tmp_path / "o/atsg.json").exists() and not (tmp_path / "o/plan.json").exists()


def test_a_bad_cell_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    (tmp_path / "cell.yaml").write_text("arms: []\n")
    code, out = run(tmp_path / "o", "--cell", str(tmp_path / "cell.yaml"))
    assert code == 2 and "cell.yaml" in out and len(out.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
