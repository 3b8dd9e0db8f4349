"""The command line: outputs, exit codes, and one-line errors that leave nothing written."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from atsg.cli import app
from atsg.io import atsg_json
from atsg.io.guard import MARKER
from tests.corpus import CORPUS, EXAMPLES

runner = CliRunner()
CHAIR = CORPUS["office-chair"]


def run(*args: str | Path) -> tuple[int, str, str]:
    result = runner.invoke(app, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def build_args(catalog: Path, detections: Path, out: Path, *more: str) -> list[str | Path]:
    return ["build", "--catalog", catalog, "--detections", detections, "--out", out, *more]


def test_build_writes_every_output_and_exits_0(tmp_path: Path) -> None:
    code, out, err = run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o"))
    assert code == 0, err
    written = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert written == [MARKER, "atsg.json", "atsg.png", "atsg.svg", "report.html", "report.md"]
    graph = atsg_json.read(tmp_path / "o/atsg.json")
    assert graph.consistent and len(graph.units) == 17
    assert "17 units" in out and "consistent" in out


def test_no_render_skips_the_drawings_and_the_html_report(tmp_path: Path) -> None:
    code, _, _ = run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o", "--no-render"))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [MARKER, "atsg.json", "report.md"]


def test_over_the_render_limit_renderings_are_skipped_unless_forced(tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    from atsg import outputs

    monkeypatch.setattr(outputs, "RENDER_LIMIT", 10)
    code, out, _ = run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o"))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [MARKER, "atsg.json", "report.md"]
    assert "71 nodes: over 10, not writing atsg.svg/png and report.html (--render forces them" in out
    code, out, _ = run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "f", "--render"))
    assert code == 0 and "not writing" not in out
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == [
        MARKER, "atsg.json", "atsg.png", "atsg.svg", "report.html", "report.md"]


def test_tables_prints_both_tables(tmp_path: Path) -> None:
    run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o", "--no-render"))
    code, out, _ = run("tables", tmp_path / "o/atsg.json")
    assert code == 0
    assert "Entire" in out and "35" in out and "22" in out


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def chair_catalog() -> dict[str, object]:
    data: dict[str, object] = yaml.safe_load(CHAIR.catalog.read_text())
    return data


def bad_catalog(tmp: Path, edit: str) -> Path:
    data = chair_catalog()
    parts = data["parts"]
    assert isinstance(parts, dict)
    if edit == "no-count":
        del parts["screw"]["count"]
    elif edit == "negative-count":
        parts["screw"]["count"] = -1
    elif edit == "unknown-type-in-rule":
        data["actions"] = [*data["actions"], {"main": "seat", "part": "armrest", "motion": "place"}]  # type: ignore[misc]
    elif edit == "no-rule-for-pair":
        data["actions"] = [a for a in data["actions"] if a["part"] != "caster"]  # type: ignore[attr-defined]
    elif edit == "wrong-type":
        parts["seat"]["rank"] = "high"
    return write(tmp / "catalog.yaml", yaml.safe_dump(data))


PathOf = Callable[[Path], Path]
CASES: dict[str, tuple[PathOf, PathOf, str]] = {
    "missing catalog": (lambda t: t / "nope.yaml", lambda t: CHAIR.detections, "nope.yaml: no such file"),
    "missing detections": (lambda t: CHAIR.catalog, lambda t: t / "nope.json", "nope.json: no such file"),
    "catalog not YAML": (lambda t: write(t / "c.yaml", "parts: [unclosed"), lambda t: CHAIR.detections,
                         "c.yaml: not valid YAML"),
    "detections not JSON": (lambda t: CHAIR.catalog, lambda t: write(t / "d.json", "{'images': }"),
                            "d.json: not valid JSON"),
    "detections wrong types": (lambda t: CHAIR.catalog,
                               lambda t: write(t / "d.json", '{"images": [{"detections": [{"label": "seat", '
                                                             '"score": "high"}]}]}'),
                               "d.json: images.0.detections.0.score"),
    "unknown label": (lambda t: CHAIR.catalog,
                      lambda t: write(t / "d.json", '{"images": [{"detections": ["seat", "armrest"]}]}'),
                      "d.json: images.0.detections.1: unknown label 'armrest'"),
    "catalog without a count": (lambda t: bad_catalog(t, "no-count"), lambda t: CHAIR.detections,
                                "catalog.yaml: parts.screw.count: missing"),
    "negative count": (lambda t: bad_catalog(t, "negative-count"), lambda t: CHAIR.detections,
                       "catalog.yaml: parts.screw.count: Input should be greater than or equal to 1"),
    "rule with unknown type": (lambda t: bad_catalog(t, "unknown-type-in-rule"), lambda t: CHAIR.detections,
                               "catalog.yaml: actions.6.part: unknown part type 'armrest'"),
    "catalog wrong type": (lambda t: bad_catalog(t, "wrong-type"), lambda t: CHAIR.detections,
                           "catalog.yaml: parts.seat.rank"),
    "pair without rule": (lambda t: bad_catalog(t, "no-rule-for-pair"), lambda t: CHAIR.detections,
                          "catalog.yaml: no action rule joins 'caster' onto 'base'"),
    "empty manual": (lambda t: CHAIR.catalog, lambda t: write(t / "d.json", '{"images": []}'),
                     "d.json: the manual has no instruction image"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path: Path, case: str) -> None:
    catalog, detections, message = CASES[case]
    out = tmp_path / "out"
    code, stdout, stderr = run(*build_args(catalog(tmp_path), detections(tmp_path), out))
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert message in lines[0]
    assert "Traceback" not in stderr + stdout
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]  # no staging left behind


def test_a_manual_that_does_not_converge_exits_1_with_the_graph_written(tmp_path: Path) -> None:
    data = json.loads(CHAIR.detections.read_text())
    data["images"] = data["images"][:5]  # never joins the seat onto the base
    code, _, err = run(*build_args(CHAIR.catalog, write(tmp_path / "d.json", json.dumps(data)), tmp_path / "o"))
    assert code == 1
    graph = atsg_json.read(tmp_path / "o/atsg.json")
    assert not graph.consistent
    assert any("does not converge" in w for w in graph.warnings)
    assert "does not converge" in err


def test_tables_of_another_schema_version_is_exit_2(tmp_path: Path) -> None:
    run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o", "--no-render"))
    data = json.loads((tmp_path / "o/atsg.json").read_text())
    data["schema"] = "atsg/0"
    bad = write(tmp_path / "old.json", json.dumps(data))
    code, _, err = run("tables", bad)
    assert code == 2 and "old.json: schema 'atsg/0' is not 'atsg/1'" in err


def test_a_failed_run_keeps_the_previous_outputs(tmp_path: Path) -> None:
    out = tmp_path / "o"
    run(*build_args(CHAIR.catalog, CHAIR.detections, out, "--no-render"))
    before = (out / "atsg.json").read_bytes()
    code, _, _ = run(*build_args(CHAIR.catalog, write(tmp_path / "d.json", "[]"), out))
    assert code == 2 and (out / "atsg.json").read_bytes() == before


def test_min_score_option(tmp_path: Path) -> None:
    src = EXAMPLES / "office-chair"
    shutil.copytree(src, tmp_path / "chair")
    data = json.loads((tmp_path / "chair/detections-yolo.json").read_text())
    data["images"][4]["detections"][7] = {"label": "cylinder", "score": 0.3}  # the inset cylinder
    write(tmp_path / "chair/d.json", json.dumps(data))
    code, _, _ = run(*build_args(tmp_path / "chair/catalog.yaml", tmp_path / "chair/d.json", tmp_path / "o",
                                 "--no-render", "--min-score", "0.5"))
    assert code == 0
    graph = atsg_json.read(tmp_path / "o/atsg.json")
    assert graph.images[4].below_min_score == 1
    assert [c.type for c in graph.corrections if c.kind == "removed"] == ["screw"]


def test_tables_output_is_exact(tmp_path: Path) -> None:
    from tests.test_render import CHAIR_TABLES

    run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o", "--no-render"))
    code, out, _ = run("tables", tmp_path / "o/atsg.json")
    assert code == 0
    assert out == CHAIR_TABLES


def test_the_console_script_exits_with_the_command_s_code_and_all_its_output(tmp_path: Path) -> None:
    """``atsg.cli.main`` ends the process with ``os._exit``: the exit codes, the printed lines and the
    files must be just what the command made (nothing lost in an unflushed buffer)."""
    def script(*args: str | Path) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-c", "from atsg.cli import main; main()", *map(str, args)],
                              capture_output=True, text=True, check=False, timeout=120)

    ok = script(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o", "--no-render"))
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout == ("office-chair: 17 units, 71 nodes, consistent; "
                         f"wrote atsg.json, report.md to {tmp_path / 'o'}\n")
    assert atsg_json.read(tmp_path / "o/atsg.json").consistent
    bad = script(*build_args(CHAIR.catalog, write(tmp_path / "d.json", "{"), tmp_path / "x"))
    assert (bad.returncode, bad.stdout) == (2, "")
    assert bad.stderr.startswith("atsg: error: ") and bad.stderr.count("\n") == 1 and not (tmp_path / "x").exists()
    data = json.loads(CHAIR.detections.read_text())
    data["images"] = data["images"][:5]
    partial = script(*build_args(CHAIR.catalog, write(tmp_path / "p.json", json.dumps(data)), tmp_path / "p"))
    assert partial.returncode == 1 and "does not converge" in partial.stderr
    assert (tmp_path / "p/atsg.json").exists()
    assert script("--help").returncode == 0
