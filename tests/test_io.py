"""Readers and writers round-trip; atsg.json follows its JSON Schema."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import jsonschema
import orjson
import pytest

from atsg.catalog import Catalog
from atsg.errors import FileFormatError
from atsg.io import atsg_json, files, guard
from atsg.io import detections as detections_io
from atsg.io.catalog import read_catalog
from atsg.io.detections import dump_detections, parse_detections, read_detections
from atsg.io.files import AtomicDir, read_json, write_as_made
from atsg.io.guard import MARKER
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


def _inode(p: Path) -> int:
    return p.stat().st_ino


@pytest.mark.parametrize("exchange", [True, False])
def test_atomic_dir_swaps_the_whole_folder_in(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              exchange: bool) -> None:
    if not exchange:  # a system that cannot swap two folders in one step: two renames
        monkeypatch.setattr(files, "_exchange", lambda a, b: False)
    out = tmp_path / "out"
    with AtomicDir(out) as stage:
        (stage / "keep.txt").write_text("old")
        (stage / "new.txt").write_text("old")
        (stage / "images").mkdir()
        (stage / "images/a.png").write_bytes(b"a")
        (stage / "images/b.png").write_bytes(b"b")
    kept, before = _inode(out / "keep.txt"), _inode(out)
    with AtomicDir(out) as stage:
        (stage / "new.txt").write_text("new")
        (stage / "images").mkdir()
        (stage / "images/a.png").write_bytes(b"A")
    assert _inode(out) != before  # a new folder took the old one's place...
    assert _inode(out / "keep.txt") == kept  # ...holding the files it did not write as they were (linked)
    assert (out / "keep.txt").read_text() == "old" and (out / "new.txt").read_text() == "new"
    assert sorted(p.name for p in (out / "images").iterdir()) == ["a.png"]  # a folder written replaces the old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_reader_sees_the_old_folder_or_the_new_one_never_a_mix(tmp_path: Path) -> None:
    out = tmp_path / "out"
    seen: list[dict[str, str]] = []

    def look(a: Path, b: Path) -> bool:  # stands in for the swap, looking at the target just before it
        seen.append({p.name: p.read_text() for p in out.iterdir()})
        return real(a, b)

    real = files._exchange
    with AtomicDir(out) as stage:
        (stage / "atsg.json").write_text("1")
        (stage / "plan.json").write_text("1")
    files._exchange = look
    try:
        with AtomicDir(out) as stage:
            (stage / "atsg.json").write_text("2")
            (stage / "plan.json").write_text("2")
    finally:
        files._exchange = real
    mine = {"atsg.json", "plan.json"}  # (and the marker that makes the folder ours)
    assert [{k: v for k, v in s.items() if k in mine} for s in seen] == [{"atsg.json": "1", "plan.json": "1"}]
    assert {p.name: p.read_text() for p in out.iterdir() if p.name in mine} == {"atsg.json": "2", "plan.json": "2"}


def test_staging_folders_of_dead_processes_are_cleared(tmp_path: Path) -> None:
    import subprocess
    import sys

    child = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True,
                           check=True)
    dead, alive = int(child.stdout), os.getppid()
    stale = [tmp_path / f".out.atsg-{dead}-0123abcd", tmp_path / f".out.atsg-{dead}-0123abcd-old"]
    live = tmp_path / f".out.atsg-{alive}-4567cdef"
    other = tmp_path / f".other.atsg-{dead}-89abcdef"
    for p in (*stale, live, other):
        p.mkdir()
        (p / "atsg.json").write_text("{}")
    with AtomicDir(tmp_path / "out") as stage:
        (stage / "a.txt").write_text("1")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["out", live.name, other.name])
    assert files.clean_stale(tmp_path, "other") == [other]


def test_the_working_folder_is_written_in_place_not_swapped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("ours")  # a folder atsg wrote before (else it refuses to write there)
    (out / "mine.txt").write_text("user")
    monkeypatch.chdir(out)
    before = _inode(out)
    with AtomicDir(".") as stage:
        (stage / "atsg.json").write_text("{}")
    assert _inode(out) == before and sorted(p.name for p in out.iterdir()) == [MARKER, "atsg.json", "mine.txt"]
    guard.write_file(Path("eval.json"), "{}\n")
    assert _inode(out) == before and (out / "eval.json").read_text() == "{}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_folder_left_between_the_two_renames_is_put_back(tmp_path: Path) -> None:
    import subprocess
    import sys

    child = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True,
                           check=True)
    old = tmp_path / f".out.atsg-{int(child.stdout)}-0123abcd-old"
    old.mkdir()
    (old / "atsg.json").write_text("old")
    assert files.clean_stale(tmp_path, "out") == []
    assert (tmp_path / "out/atsg.json").read_text() == "old" and not old.exists()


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
