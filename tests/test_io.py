"""Readers and writers round-trip; atsg.json follows its JSON Schema."""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import jsonschema
import orjson
import pytest

from atsg.catalog import Catalog
from atsg.errors import FileFormatError
from atsg.io import atsg_json
from atsg.io import detections as detections_io
from atsg.io.catalog import read_catalog
from atsg.io.detections import dump_detections, parse_detections, read_detections
from atsg.io.files import AtomicDir, read_json, write_as_made
from atsg.method import build
from atsg.model import Manual
from tests import handmade
from tests.corpus import CORPUS, built, load


@pytest.mark.parametrize("name", list(CORPUS))
def test_atsg_json_round_trips_and_follows_its_schema(name: str, tmp_path: Path) -> None:
    graph = built(name)
    text = atsg_json.dumps(graph)
    jsonschema.Draft202012Validator(atsg_json.schema()).validate(json.loads(text))
    (tmp_path / "atsg.json").write_text(text)
    assert atsg_json.read(tmp_path / "atsg.json") == graph


def test_atsg_json_holds_the_spec_contract() -> None:
    data = atsg_json.dump(built("office-chair"))
    assert data["schema"] == "atsg/1" and data["product"] == "office-chair"
    assert set(data["units"][0]) >= {"id", "image", "motion", "main", "part", "hand", "origin"}
    keys = {"image", "object_nodes", "motion_nodes", "hand_nodes", "part_info_added", "part_info_removed",
            "count_added", "count_removed", "count_added_parts", "count_removed_parts"}
    assert set(data["stats"]["images"][0]) >= keys
    assert set(data["stats"]["entire"]) == keys - {"image", "count_added_parts", "count_removed_parts"}
    assert {"nodes", "edges", "warnings", "final"} <= set(data)


def test_the_schema_rejects_a_broken_document() -> None:
    data = atsg_json.dump(built("office-chair"))
    data["units"][0]["origin"] = "guessed"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.Draft202012Validator(atsg_json.schema()).validate(data)


@pytest.mark.parametrize("name", list(CORPUS))
def test_detections_round_trip(name: str, tmp_path: Path) -> None:
    catalog, manual = load(name)
    path = tmp_path / "d.json"
    path.write_text(json.dumps(dump_detections(manual)))
    assert read_detections(path, catalog) == manual
    assert parse_detections(dump_detections(manual), catalog) == manual


def test_not_an_atsg_json(tmp_path: Path) -> None:
    (tmp_path / "x.json").write_text('{"schema": "atsg/1", "product": "p"}')
    with pytest.raises(FileFormatError, match=r"x\.json: not an atsg\.json: missing field"):
        atsg_json.read(tmp_path / "x.json")


def test_atomic_dir_writes_all_or_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with AtomicDir(out) as stage:
        (stage / "a.txt").write_text("1")
    assert (out / "a.txt").read_text() == "1"
    with pytest.raises(RuntimeError), AtomicDir(out) as stage:
        (stage / "a.txt").write_text("2")
        (stage / "b.txt").write_text("2")
        raise RuntimeError("half-way")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert sorted(p.name for p in out.iterdir()) == ["a.txt"] and (out / "a.txt").read_text() == "1"


def test_write_as_made_writes_every_batch_or_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    batches: list[dict[str, str | bytes]] = [{"a.txt": "1"}, {"b.bin": b"2", "sub/c.txt": "3"}]
    assert write_as_made(out, iter(batches)) == ["a.txt", "b.bin", "sub/c.txt"]
    assert (out / "sub/c.txt").read_text() == "3" and (out / "b.bin").read_bytes() == b"2"

    def failing() -> Iterator[dict[str, str | bytes]]:
        yield {"a.txt": "new"}
        raise RuntimeError("the second output failed")

    with pytest.raises(RuntimeError):
        write_as_made(out, failing())
    assert (out / "a.txt").read_text() == "1"
    with pytest.raises(OSError):  # a write that fails in the writer thread is raised here too
        write_as_made(out, [{"a.txt": "new"}, {"a.txt/inside": "x"}])
    assert (out / "a.txt").read_text() == "1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_read_json_takes_what_the_json_module_takes(tmp_path: Path) -> None:
    # orjson refuses these; the json module's reading of them is kept.
    (tmp_path / "x.json").write_text('{"n": NaN, "big": 123456789012345678901234567890, "s": "\\ud800"}')
    data = read_json(tmp_path / "x.json")
    assert data["n"] != data["n"] and data["big"] == 123456789012345678901234567890 and data["s"] == "\ud800"
    (tmp_path / "bad.json").write_text('{"a": 1,}')
    with pytest.raises(FileFormatError, match=r"not valid JSON: .* at line 1, column 9"):
        read_json(tmp_path / "bad.json")
    (tmp_path / "latin.json").write_bytes(b'{"a": "caf\xe9"}')  # read as bytes by orjson, which refuses them
    with pytest.raises(FileFormatError, match=r"latin.json: not a UTF-8 text file"):
        read_json(tmp_path / "latin.json")
    (tmp_path / "crlf.json").write_bytes(b'{"a":\r\n [1,\r\n 2]}')
    assert read_json(tmp_path / "crlf.json") == {"a": [1, 2]}
    with pytest.raises(FileFormatError, match=r"no such file"):
        read_json(tmp_path / "missing.json")


def test_a_large_atsg_json_in_pieces_is_the_same_document(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    graph = built("office-chair")
    whole = orjson.dumps(atsg_json.dump(graph)) + b"\n"  # compact, as a large graph is written
    monkeypatch.setattr(atsg_json, "_SMALL", 0)  # write the chair as if it were large, 3 items a slice
    monkeypatch.setattr(atsg_json, "_SLICE", 3)
    pieces = list(atsg_json.encode_chunks(graph))
    assert len(pieces) > 20 and b"".join(pieces) == whole == atsg_json.encode(graph)
    write_as_made(tmp_path / "o", [{"atsg.json": iter(pieces)}])
    assert atsg_json.read(tmp_path / "o/atsg.json") == graph


# --- an image's repeat, printed step and page -------------------------------------------------------


def _repeated_cabinet() -> tuple[Catalog, Manual]:
    c = handmade.catalog()
    m = handmade.manual("side top side", "shelf screw screw")
    steps = (replace(m.images[0], step=1, page=3), replace(m.images[1], repeat=2, step=2, page=3))
    return c, Manual(steps)


def test_an_image_keeps_its_repeat_step_and_page_through_the_detections_file(tmp_path: Path) -> None:
    catalog, manual = _repeated_cabinet()
    value = dump_detections(manual)
    assert [{k: im.get(k) for k in ("repeat", "step", "page")} for im in value["images"]] == [
        {"repeat": None, "step": 1, "page": 3}, {"repeat": 2, "step": 2, "page": 3}]
    path = tmp_path / "d.json"
    path.write_text(json.dumps(value))
    assert read_detections(path, catalog).images == manual.images
    assert detections_io._by_models(value, catalog) == manual  # the slow reader too, not only the fast one


@pytest.mark.parametrize("image", [{"repeat": 0}, {"repeat": 2.0}, {"repeat": True}, {"step": -1},
                                   {"step": "4"}, {"page": 0}, {"page": None, "repeat": None}])
def test_a_bad_repeat_step_or_page_is_a_format_error(image: dict[str, Any]) -> None:
    doc = {"images": [{"detections": ["side"], **image}]}
    assert detections_io._well_formed(doc, handmade.catalog()) is None
    with pytest.raises(FileFormatError, match=r"images\.0\.(repeat|step|page)"):
        parse_detections(doc, handmade.catalog())


def test_a_detections_file_without_them_is_written_as_before() -> None:
    # The bundled truth was written before images had a repeat, step or page: reading and writing it
    # again gives the same bytes.
    path = Path(__file__).parents[1] / "examples/office-chair-manual/truth-detections.json"
    catalog = read_catalog(path.with_name("catalog.yaml"))
    again = json.dumps(dump_detections(read_detections(path, catalog)) | {"source": json.loads(
        path.read_text())["source"]}, indent=1) + "\n"
    assert again == path.read_text()


def test_atsg_json_carries_repeat_and_step_only_when_given(tmp_path: Path) -> None:
    catalog, manual = _repeated_cabinet()
    graph = build(catalog, manual)
    data = atsg_json.dump(graph)
    jsonschema.Draft202012Validator(atsg_json.schema()).validate(data)
    assert [(im.get("repeat"), im.get("step")) for im in data["images"]] == [(None, 1), (2, 2)]
    (tmp_path / "atsg.json").write_bytes(atsg_json.encode(graph))
    assert atsg_json.read(tmp_path / "atsg.json") == graph
    plain = atsg_json.dump(built("office-chair"))
    assert [list(im) for im in plain["images"]] == [["image", "name", "detections", "below_min_score"]] * 6


def test_the_schema_knows_the_repeated_origin_and_no_repeat_of_one() -> None:
    data = atsg_json.dump(built("office-chair"))
    data["units"][0]["origin"] = "repeated"
    validator = jsonschema.Draft202012Validator(atsg_json.schema())
    validator.validate(data)
    data["images"][0]["repeat"] = 1  # written only when 2 or more
    with pytest.raises(jsonschema.ValidationError):
        validator.validate(data)
