"""Fuzzing every reader: a valid file with one or two of its values replaced by something hostile (a
table of the values that broke readers before: NaN, huge numbers, deep nesting, lone surrogates, paths,
wrong types), or raw bytes, must be read or refused with an :class:`AtsgError`; never another exception.

Each example is a small file read in this process (the CLI under a memory limit is tests/test_hostile.py).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from atsg.errors import AtsgError
from atsg.io import atsg_json
from atsg.io.catalog import read_catalog
from atsg.io.detections import read_detections
from atsg.io.files import read_json, read_yaml
from atsg.method import build
from atsg.plan import plan_json, problem, schedule
from atsg.plan.cell import parse_cell
from tests.corpus import CORPUS, load

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))

HOSTILE: list[Any] = [
    None, True, 0, -1, 2**63, 10**30, 1e300, -1e300, math.nan, math.inf, -math.inf, 1.5, "", " ", "../../x",
    "/etc/passwd", "a\x00b", "\ud800", "<!--<script>", "x" * 5000, "CON", [], {}, [[[[[]]]]], [0] * 50,
    {"a": 1}, [1, 2, 3, 4], ["x"], "1e300", ".inf", "*", [-1, -1, -1, -1], [0, 0, 1e12, 1e12],
]
DEEP = "[" * 1200 + "]" * 1200


def _paths(value: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [path]
    if isinstance(value, dict):
        for k, v in value.items():
            out.extend(_paths(v, (*path, k)))
    elif isinstance(value, list):
        for i, v in enumerate(value[:6]):  # the first few items of long lists are enough
            out.extend(_paths(v, (*path, i)))
    return out


def _replaced(value: Any, path: tuple[Any, ...], new: Any) -> Any:
    if not path:
        return new
    head, rest = path[0], path[1:]
    if isinstance(value, dict):
        return {k: _replaced(v, rest, new) if k == head else v for k, v in value.items()}
    return [_replaced(v, rest, new) if i == head else v for i, v in enumerate(value)]


@st.composite
def mutated(draw: st.DrawFn, original: Any) -> Any:
    value = original
    for _ in range(draw(st.integers(1, 2))):
        path = draw(st.sampled_from(_paths(value)))
        if path and isinstance(path[-1], str) and draw(st.booleans()):  # rename a key instead
            parent = _get(value, path[:-1])
            new_key = draw(st.sampled_from([h for h in HOSTILE if isinstance(h, str)]))
            renamed = {(new_key if k == path[-1] else k): v for k, v in parent.items()}
            value = _replaced(value, path[:-1], renamed)
        else:
            value = _replaced(value, path, draw(st.sampled_from(HOSTILE)))
    return value


def _get(value: Any, path: tuple[Any, ...]) -> Any:
    for k in path:
        value = value[k]
    return value


def _write(path: Path, value: Any) -> Path:
    if path.suffix == ".json":
        path.write_text(json.dumps(value), encoding="utf-8")
    else:
        try:
            text = yaml.safe_dump(value, allow_unicode=False, sort_keys=False)
        except yaml.YAMLError:
            assume(False)
        path.write_text(text, encoding="utf-8")
    return path


def _refused_or_read(read: Callable[[], object]) -> None:
    try:
        read()
    except AtsgError as exc:
        assert "\n" not in str(exc) and str(exc)


CHAIR_CATALOG, CHAIR_MANUAL = load("office-chair")
GRAPH = build(CHAIR_CATALOG, CHAIR_MANUAL)
CELL_YAML = yaml.safe_load((ROOT / "cells" / "dual-arm.yaml").read_text())


def _cell_then_problem(path: Path) -> None:
    problem(GRAPH, parse_cell(read_yaml(path)))


def _plan_then_validate(path: Path) -> None:
    from atsg.plan.validate import validate

    prob = problem(GRAPH, parse_cell(CELL_YAML))
    validate(prob, plan_json.load(read_json(path)))


def _plan_doc() -> Any:
    prob = problem(GRAPH, parse_cell(CELL_YAML))
    return json.loads(plan_json.dumps(schedule(prob, "list"), prob))


# name -> (the valid document, its file name, what reads it)
READERS: dict[str, tuple[Callable[[], Any], str, Callable[[Path], object]]] = {
    "catalog": (lambda: yaml.safe_load(CORPUS["office-chair"].catalog.read_text()), "catalog.yaml", read_catalog),
    "detections": (lambda: json.loads(CORPUS["office-chair"].detections.read_text()), "detections.json",
                   lambda p: build(CHAIR_CATALOG, read_detections(p, CHAIR_CATALOG))),
    "atsg.json": (lambda: atsg_json.dump(GRAPH), "atsg.json", atsg_json.read),
    "cell": (lambda: CELL_YAML, "cell.yaml", _cell_then_problem),
    "plan.json": (_plan_doc, "plan.json", _plan_then_validate),
    "truth": (lambda: json.loads((CORPUS["office-chair-synth"].catalog.parent / "truth.json").read_text()),
              "truth.json", lambda p: __import__("atsg.eval", fromlist=["read_truth"]).read_truth(p)),
    "product": (lambda: yaml.safe_load((ROOT / "src/atsg/synth/products/stool.yaml").read_text()), "p.yaml",
                lambda p: __import__("atsg.synth.writer", fromlist=["read_product"]).read_product(p)),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", READERS)
def test_a_hostile_value_in_a_valid_file_is_read_or_refused(name: str, tmp_path_factory: pytest.TempPathFactory) \
        -> None:
    make, file_name, read = READERS[name]
    original = make()
    folder = tmp_path_factory.mktemp(name.replace(".", "-"))

    @SETTINGS
    @given(mutated(original))
    def check(value: Any) -> None:
        path = _write(folder / file_name, value)
        _refused_or_read(lambda: read(path))

    check()


@pytest.mark.parametrize("name", READERS)
@pytest.mark.parametrize("text", [DEEP, "{" * 600 + "}" * 600, "a: &a [*a]\n", "\ufeff{}", "\x00\x01",
                                  "- - - -\n" * 300, '{"a": 1, "a": 2}', "[" + "1," * 100000 + "1]",
                                  "!!python/object:os.system x\n"])
def test_odd_text_is_read_or_refused(name: str, text: str, tmp_path: Path) -> None:
    _, file_name, read = READERS[name]
    path = tmp_path / file_name
    path.write_text(text, encoding="utf-8")
    _refused_or_read(lambda: read(path))


@SETTINGS
@given(st.binary(max_size=300))
def test_raw_bytes_are_read_or_refused(data: bytes) -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        for _, file_name, read in READERS.values():
            path = Path(d) / file_name
            path.write_bytes(data)
            _refused_or_read(lambda: read(path))  # noqa: B023 - called at once


def test_an_overlay_draws_any_box_and_label() -> None:
    import numpy as np

    from atsg.model import Detection
    from atsg.render.overlay import overlay

    pixels = np.full((50, 80, 3), 255, np.uint8)
    boxes = [(math.nan, -1e300, 1e300, math.inf), (-5.0, -5.0, 1e9, 1e9), (1.0, 1.0, 5.0, 5.0)]
    labels = ["a\x00b\udcff\u202e", "x" * 3000, "<!--"]
    png = overlay(pixels, tuple(Detection(t, 0.5, b) for t, b in zip(labels, boxes, strict=True)))
    assert png.startswith(b"\x89PNG")
