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

from atsg.cli import COMMANDS, app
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
    assert out == ("office-chair: 17 units, 71 nodes, consistent; wrote atsg.json, report.md, report.html, "
                   f"atsg.svg, atsg.png to {tmp_path / 'o'}\n")
    assert err == ""


def test_no_render_skips_the_drawings_and_the_html_report(tmp_path: Path) -> None:
    code, out, _ = run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o", "--no-render"))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [MARKER, "atsg.json", "report.md"]
    assert out == f"office-chair: 17 units, 71 nodes, consistent; wrote atsg.json, report.md to {tmp_path / 'o'}\n"


def test_over_the_render_limit_renderings_are_skipped_unless_forced(tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    from atsg import outputs

    monkeypatch.setattr(outputs, "RENDER_LIMIT", 10)
    code, out, _ = run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o"))
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [MARKER, "atsg.json", "report.md"]
    assert out == ("71 nodes: over 10, not writing atsg.svg/png and report.html (--render forces them; "
                   "'atsg report DIR' writes report.html alone)\n"
                   f"office-chair: 17 units, 71 nodes, consistent; wrote atsg.json, report.md to {tmp_path / 'o'}\n")
    code, out, _ = run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "f", "--render"))
    assert code == 0
    assert out == ("office-chair: 17 units, 71 nodes, consistent; wrote atsg.json, report.md, report.html, "
                   f"atsg.svg, atsg.png to {tmp_path / 'f'}\n")
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == [
        MARKER, "atsg.json", "atsg.png", "atsg.svg", "report.html", "report.md"]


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
                         "c.yaml: not valid YAML: expected ',' or ']', but got '<stream end>' at line 1, column 17"),
    "detections not JSON": (lambda t: CHAIR.catalog, lambda t: write(t / "d.json", "{'images': }"),
                            "d.json: not valid JSON: Expecting property name enclosed in double quotes at line 1, "
                            "column 2"),
    "detections wrong types": (lambda t: CHAIR.catalog,
                               lambda t: write(t / "d.json", '{"images": [{"detections": [{"label": "seat", '
                                                             '"score": "high"}]}]}'),
                               "d.json: images.0.detections.0.score: Input should be a valid number"),
    "unknown label": (lambda t: CHAIR.catalog,
                      lambda t: write(t / "d.json", '{"images": [{"detections": ["seat", "armrest"]}]}'),
                      "d.json: images.0.detections.1: unknown label 'armrest'; the catalog knows 'base', 'seat', "
                      "'back_rest', 'seat_plate', 'cylinder', 'caster', 'screw'"),
    "catalog without a count": (lambda t: bad_catalog(t, "no-count"), lambda t: CHAIR.detections,
                                "catalog.yaml: parts.screw.count: missing"),
    "negative count": (lambda t: bad_catalog(t, "negative-count"), lambda t: CHAIR.detections,
                       "catalog.yaml: parts.screw.count: Input should be greater than or equal to 1"),
    "rule with unknown type": (lambda t: bad_catalog(t, "unknown-type-in-rule"), lambda t: CHAIR.detections,
                               "catalog.yaml: actions.6.part: unknown part type 'armrest' (known: back_rest, base, "
                               "caster, cylinder, screw, seat, seat_plate)"),
    "catalog wrong type": (lambda t: bad_catalog(t, "wrong-type"), lambda t: CHAIR.detections,
                           "catalog.yaml: parts.seat.rank: Input should be a valid integer"),
    "pair without rule": (lambda t: bad_catalog(t, "no-rule-for-pair"), lambda t: CHAIR.detections,
                          "catalog.yaml: no action rule joins 'caster' onto 'base'; add one under 'actions' "
                          "(main: base, part: caster, or a '*' rule)"),
    "empty manual": (lambda t: CHAIR.catalog, lambda t: write(t / "d.json", '{"images": []}'),
                     "d.json: the manual has no instruction image (every image is empty or a parts page)"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path: Path, case: str) -> None:
    catalog, detections, message = CASES[case]
    out = tmp_path / "out"
    code, stdout, stderr = run(*build_args(catalog(tmp_path), detections(tmp_path), out))
    assert code == 2
    # The one faulty file, always the one made in tmp_path, named in full, then the fault.
    assert (stdout, stderr) == ("", f"atsg: error: {tmp_path}/{message}\n")
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]  # no staging left behind


def test_a_manual_that_does_not_converge_exits_1_with_the_graph_written(tmp_path: Path) -> None:
    data = json.loads(CHAIR.detections.read_text())
    data["images"] = data["images"][:5]  # never joins the seat onto the base
    code, out, err = run(*build_args(CHAIR.catalog, write(tmp_path / "d.json", json.dumps(data)), tmp_path / "o"))
    assert code == 1
    graph = atsg_json.read(tmp_path / "o/atsg.json")
    assert not graph.consistent
    assert out == ("office-chair: 16 units, 68 nodes, NOT consistent; wrote atsg.json, report.md, report.html, "
                   f"atsg.svg, atsg.png to {tmp_path / 'o'}\n")
    assert err == NOT_CONVERGING
    assert err == "".join(f"warning: {w}\n" for w in graph.warnings)


# The warnings of the chair's first five images: the seat is never joined onto the base.
NOT_CONVERGING = ("warning: the manual does not converge: 2 assemblies remain: seat (from image 1), base (from "
                  "image 4)\nwarning: the final base does not hold the catalog's parts: back_rest 0/1, screw 0/8, "
                  "seat 0/1, seat_plate 0/1\n")


def test_tables_of_another_schema_version_is_exit_2(tmp_path: Path) -> None:
    run(*build_args(CHAIR.catalog, CHAIR.detections, tmp_path / "o", "--no-render"))
    data = json.loads((tmp_path / "o/atsg.json").read_text())
    data["schema"] = "atsg/0"
    bad = write(tmp_path / "old.json", json.dumps(data))
    assert run("tables", bad) == (2, "", f"atsg: error: {bad}: schema 'atsg/0' is not 'atsg/1', the version this "
                                       "atsg reads\n")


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
    assert run("tables", tmp_path / "o/atsg.json") == (0, CHAIR_TABLES, "")


@pytest.mark.slow  # four fresh interpreters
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
    assert (bad.returncode, bad.stdout, bad.stderr) == (2, "", f"atsg: error: {tmp_path / 'd.json'}: not valid JSON: "
                                                        "Expecting property name enclosed in double quotes at line 1, "
                                                        "column 2\n")
    assert not (tmp_path / "x").exists()
    data = json.loads(CHAIR.detections.read_text())
    data["images"] = data["images"][:5]
    partial = script(*build_args(CHAIR.catalog, write(tmp_path / "p.json", json.dumps(data)), tmp_path / "p",
                                 "--no-render"))
    assert (partial.returncode, partial.stdout, partial.stderr) == (
        1, f"office-chair: 16 units, 68 nodes, NOT consistent; wrote atsg.json, report.md to {tmp_path / 'p'}\n",
        NOT_CONVERGING)
    assert not atsg_json.read(tmp_path / "p/atsg.json").consistent
    helped = script("--help")
    assert helped.returncode == 0 and helped.stderr == ""
    assert [c for c in COMMANDS if f" {c} " in helped.stdout] == list(COMMANDS)  # every command is listed


@pytest.mark.slow  # a fresh interpreter
def test_the_console_script_does_not_cut_off_a_thread_a_command_left_running() -> None:
    """``os._exit`` would end a thread mid-way: with one still running, ``main`` ends the process as usual."""
    code = ("import threading, time\n"
            "from atsg.cli import app, main\n"
            "def late() -> None:\n"
            "    time.sleep(0.3)\n"
            "    print('the thread finished', flush=True)\n"
            "@app.command('leave-a-thread')\n"
            "def leave() -> None:\n"
            "    threading.Thread(target=late).start()\n"
            "    print('the command returned', flush=True)\n"
            "main()\n")
    done = subprocess.run([sys.executable, "-c", code, "leave-a-thread"], capture_output=True, text=True,
                          check=False, timeout=120)
    assert (done.returncode, done.stdout, done.stderr) == (0, "the command returned\nthe thread finished\n", "")
