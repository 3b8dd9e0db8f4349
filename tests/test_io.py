"""Readers and writers round-trip; atsg.json follows its JSON Schema."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import jsonschema
import orjson
import pytest

from atsg.errors import FileFormatError
from atsg.io import atsg_json
from atsg.io.detections import dump_detections, parse_detections, read_detections
from atsg.io.files import AtomicDir, read_json, write_as_made
from atsg.io.guard import MARKER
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
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "a.txt"] and (out / "a.txt").read_text() == "1"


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
    # orjson refuses these; the json module reads them, held to the same rules (atsg.io.strict).
    (tmp_path / "x.json").write_text('{"a": 1.5, "s": "caf\\u00e9", "t": [true, null]}')
    assert read_json(tmp_path / "x.json") == {"a": 1.5, "s": "caf\u00e9", "t": [True, None]}
    for text, fault in (('{"n": NaN}', "NaN is not a number"), ('[Infinity]', "Infinity is not a number"),
                        ('[1e400]', "inf is not a finite number"), ('[1' + '0' * 399 + ']', "400 digits"),
                        ('["\\ud800"]', "lone surrogate"), ('[' * 1100 + ']' * 1100, "nested more than 1024")):
        (tmp_path / "x.json").write_text(text)
        with pytest.raises(FileFormatError, match=fault):
            read_json(tmp_path / "x.json")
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
