"""Every file of a run folder has one reader and one writer, and they round-trip (io/run_folder.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from atsg.errors import FileFormatError, SchemaVersionError
from atsg.io import run_folder as rf
from atsg.io.detections import dump_detections
from atsg.model import ImageKind, Manual
from atsg.pipeline import RunOptions, run_manual
from tests.corpus import EXAMPLES
from tests.strategies import catalogs, manuals

MANUAL = EXAMPLES / "office-chair-manual"
names = st.text(st.characters(codec="utf-8"), min_size=1, max_size=12)  # no lone surrogate
scalars = st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.floats(allow_nan=False, allow_infinity=False) \
    | names


@st.composite
def image_indexes(draw: st.DrawFn) -> rf.ImageIndex:
    rows = []
    for name in draw(st.lists(names, unique=True, max_size=6)):
        x, y = draw(st.integers(0, 5000)), draw(st.integers(0, 5000))
        region = (x, y, x + draw(st.integers(1, 3000)), y + draw(st.integers(1, 3000)))
        rows.append((name, draw(st.integers(1, 400)), draw(names), region, draw(st.sampled_from(tuple(ImageKind)))))
    return rf.image_index(rows, draw(names), draw(st.floats(36, 600)))


@st.composite
def run_records(draw: st.DrawFn) -> rf.RunRecord:
    options = tuple(draw(st.dictionaries(names, scalars, max_size=5)).items())
    stages = tuple(rf.StageRecord(s, tuple(draw(st.lists(names, max_size=4))))
                   for s in draw(st.lists(st.sampled_from(("detect", "build", "plan")), max_size=3)))
    stopped = draw(st.none() | st.sampled_from(("build", "plan")))
    decoding = tuple(draw(st.dictionaries(names, scalars, max_size=4)).items())
    return rf.RunRecord(draw(names), draw(names), options, stages, stopped, None if stopped is None else draw(names),
                        decoding)


@given(image_indexes())
def test_images_json_round_trips(index: rf.ImageIndex) -> None:
    assert rf.parse_images(json.loads(rf.dump_images(index))) == index


def test_image_steps_are_numbered_among_the_step_images() -> None:
    index = rf.image_index([("p", 1, "page-1", (0, 0, 9, 9), ImageKind.PARTS),
                            ("a", 2, "page-2", (0, 0, 9, 9), ImageKind.STEP),
                            ("b", 2, "page-2", (0, 9, 9, 18), ImageKind.STEP)], "m.pdf", 150.0)
    assert [(e.image, e.file, e.step) for e in index.images] == [("p", "images/p.png", None),
                                                                  ("a", "images/a.png", 1), ("b", "images/b.png", 2)]


@given(run_records())
def test_run_json_round_trips(record: rf.RunRecord) -> None:
    assert rf.parse_run(json.loads(rf.dump_run(record))) == record


@given(manual=catalogs().flatmap(lambda c: manuals(c)))
def test_a_run_folders_detections_read_back_without_a_catalog(tmp_path_factory: pytest.TempPathFactory,
                                                              manual: Manual) -> None:
    folder = tmp_path_factory.mktemp("run")
    (folder / rf.DETECTIONS).write_text(json.dumps(dump_detections(manual)))
    back = rf.read_run_detections(folder)
    assert back.images == manual.images


@pytest.mark.parametrize("text, fault", [
    ('{"images": []}', "not an images.json: no 'schema' field"),
    ('{"schema": "atsg-images/2"}', "schema 'atsg-images/2' is not 'atsg-images/1', the version this atsg reads"),
    ('{"schema": "atsg-images/1", "source": "m", "dpi": 150}',
     "not an images.json: missing field 'images'"),
    ('{"schema": "atsg-images/1", "source": "m", "dpi": 150, "images": [{"image": "a", "file": "images/a.png", '
     '"page": 1, "page_name": "p", "region": [0, 0, 1], "kind": "step", "step": 1}]}',
     "not an images.json: images.0.region must be 4 integers"),
    ('{"schema": "atsg-images/1", "source": "m", "dpi": 150, "images": [{"image": "a", "file": "images/a.png", '
     '"page": true, "page_name": "p", "region": [0, 0, 1, 1], "kind": "step", "step": 1}]}',
     "not an images.json: images.0.page must be an integer, not True"),
    ('{"schema": "atsg-images/1", "source": "m", "dpi": 150, "images": [{"image": "a", "file": "images/a.png", '
     '"page": 1, "page_name": "p", "region": [0, 0, 1, 1], "kind": "cover", "step": 1}]}',
     "not an images.json: 'cover' is not a valid ImageKind"),
])
def test_a_broken_images_json_is_one_line_naming_the_file(tmp_path: Path, text: str, fault: str) -> None:
    (tmp_path / rf.IMAGES).write_text(text)
    with pytest.raises((FileFormatError, SchemaVersionError)) as caught:
        rf.read_images(tmp_path)
    assert str(caught.value) == f"{tmp_path / rf.IMAGES}: {fault}"


def test_a_broken_run_json_is_one_line_naming_the_file(tmp_path: Path) -> None:
    (tmp_path / rf.RUN).write_text('{"schema": "atsg-run/1", "manual": "m", "catalog": "c", "options": {"a": []}, '
                                   '"stages": []}')
    with pytest.raises(FileFormatError, match=r"run\.json: not a run\.json: options\.a must be a number, a string, "
                                              r"a boolean or null, not \[\]"):
        rf.read_run_record(tmp_path)


def test_a_run_folder_reads_back_what_the_run_made(tmp_path: Path) -> None:
    out = tmp_path / "o"
    result = run_manual(MANUAL / "manual.pdf", MANUAL / "catalog.yaml", out,
                        RunOptions(detector="labels", labels=MANUAL / "truth-detections.json", render=False,
                                   scheduler="list"))
    index = rf.read_images(out)
    assert [e.image for e in index.images] == [im.name for im in result.manual.images]
    assert [e.kind for e in index.images] == [im.kind for im in result.manual.images]
    assert (index.source, index.dpi) == (str(MANUAL / "manual.pdf"), 150.0)
    assert rf.read_run_detections(out).images == result.manual.images
    assert rf.read_plan(out) == result.plan  # the list scheduler takes no time worth a millisecond
    pictures = rf.find_images(out / rf.IMAGES_DIR, [e.image for e in index.images])
    assert list(pictures) == [e.image for e in index.images]
    assert all((out / e.file).read_bytes() == pictures[e.image] for e in index.images)
    assert all((out / rf.overlay_file(e.image)).is_file() for e in index.images)
