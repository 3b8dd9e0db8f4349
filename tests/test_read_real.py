"""The readers on the three real manuals in ../shared/real-manuals/ against their truth files, and
``atsg catalog`` / ``atsg run`` without a catalog on them and on bad input. Slow: each manual is read
whole (8 pages of OCR)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from atsg.cli import app
from atsg.read.model import ManualText

from .drawn import label, page, paste

REAL = Path(__file__).resolve().parents[1].parent / "shared" / "real-manuals"
MANUALS = ["Table-lack", "Bench-hemnes", "Chair-agam"]
pytest.importorskip("atsg.read.ocr").model_path()
pytestmark = [pytest.mark.slow, pytest.mark.skipif(not REAL.is_dir(), reason="shared/real-manuals is not here")]
runner = CliRunner()


@pytest.fixture(scope="module")
def readings() -> dict[str, tuple[ManualText, dict[str, Any]]]:
    from atsg.cli.catalog_cmd import read_file

    return {m: (read_file(REAL / f"{m}.pdf", 150.0)[1], json.loads((REAL / f"{m}.json").read_text()))
            for m in MANUALS}


@pytest.mark.parametrize("manual", MANUALS)
def test_printed_steps_are_read_in_order_with_their_pages(readings: Any, manual: str) -> None:
    read, truth = readings[manual]
    assert [(s.number, s.page) for s in read.steps] == [(s["number"], s["page"]) for s in truth["steps"]]


@pytest.mark.parametrize("manual", MANUALS)
def test_inventory_articles_and_counts(readings: Any, manual: str) -> None:
    read, truth = readings[manual]
    assert sorted((it.article, it.count) for it in read.items) == sorted(
        (t["article"], t["count"]) for t in truth["inventory"])


@pytest.mark.parametrize("manual", MANUALS)
def test_page_kinds(readings: Any, manual: str) -> None:
    read, truth = readings[manual]
    same = {"tools": "info"}
    for k, got in zip(truth["page_kinds"], read.kinds, strict=True):
        assert same.get(got.kind, got.kind) in {same.get(x, x) for x in [k["kind"], *k.get("also", [])]}, k


def test_most_callouts_have_their_count_and_article(readings: Any) -> None:
    right = total = 0
    for read, truth in readings.values():
        left = [(c.step, c.count, c.article) for c in read.callouts]
        for s in truth["steps"]:
            for c in s["callouts"]:
                total += 1
                key = (s["number"], c["count"], c["article"])
                if key in left:
                    left.remove(key)
                    right += 1
    assert right >= 0.9 * total


def test_atsg_catalog_writes_a_catalog_that_reads_back(tmp_path: Path) -> None:
    from atsg.io.catalog import read_catalog

    result = runner.invoke(app, ["catalog", str(REAL / "Chair-agam.pdf"), "--out", str(tmp_path / "c")])
    assert result.exit_code == 0, result.stderr
    cat = read_catalog(tmp_path / "c" / "catalog.yaml")
    assert cat["a106553"].count == 16 and cat["a106553"].article == "106553"
    assert {t.article for t in cat.tools} == {"100092", "121030"}
    assert all((tmp_path / "c" / t).is_file() for p in cat.parts for t in p.templates)
    reading = json.loads((tmp_path / "c" / "reading.json").read_text())
    assert [p["kind"] for p in reading["pages"]][:3] == ["cover", "inventory", "steps"]
    assert "review" in result.stdout
    raw = yaml.safe_load((tmp_path / "c" / "catalog.yaml").read_text())
    assert all(g.split(".")[1] in raw["parts"] for g in raw["guessed"])


def _pdf(tmp_path: Path, pages: list[Any]) -> Path:
    path = tmp_path / "m.pdf"
    pages[0].convert("RGB").save(path, save_all=True, append_images=[p.convert("RGB") for p in pages[1:]],
                                 resolution=150.0)
    return path


def test_a_manual_without_an_inventory_is_exit_2_naming_catalog(tmp_path: Path) -> None:
    steps = []
    for n in (1, 2):
        p = page()
        paste(p, label(str(n), 48, stroke=3), (80, 80))
        steps.append(p)
    result = runner.invoke(app, ["catalog", str(_pdf(tmp_path, steps)), "--out", str(tmp_path / "c")])
    assert result.exit_code == 2
    assert "no inventory" in result.stderr and "--catalog" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "c").exists()


def test_unreadable_counts_are_guessed_marked_and_exit_1(tmp_path: Path) -> None:
    from PIL import ImageDraw

    inventory = page()
    ImageDraw.Draw(inventory).rectangle((100, 300, 140, 600), outline=0, width=3)
    paste(inventory, label("115980", 20, 90), (150, 350))  # an article, but no count printed
    ImageDraw.Draw(inventory).rectangle((400, 300, 440, 600), outline=0, width=3)
    paste(inventory, label("4x", 28), (395, 620))
    step = page()
    paste(step, label("1", 48, stroke=3), (80, 80))
    result = runner.invoke(app, ["catalog", str(_pdf(tmp_path, [inventory, step])), "--out", str(tmp_path / "c")])
    assert result.exit_code == 1, result.stderr
    assert "could not be read" in result.stderr
    raw = yaml.safe_load((tmp_path / "c" / "catalog.yaml").read_text())
    assert "parts.a115980.count" in raw["guessed"]


@pytest.mark.parametrize("content", [b"%PDF-1.4 broken", b"not a pdf at all"])
def test_broken_pdfs_are_exit_2(tmp_path: Path, content: bytes) -> None:
    bad = tmp_path / "bad.pdf"
    bad.write_bytes(content)
    result = runner.invoke(app, ["catalog", str(bad), "--out", str(tmp_path / "c")])
    assert result.exit_code == 2 and "bad.pdf" in result.stderr
    assert not (tmp_path / "c").exists()


def test_atsg_run_without_a_catalog_reads_one_first(tmp_path: Path) -> None:
    from PIL import ImageDraw

    inventory = page()
    d = ImageDraw.Draw(inventory)
    d.rectangle((100, 300, 130, 500), outline=0, width=3)
    paste(inventory, label("115980", 20, 90), (140, 350))
    paste(inventory, label("4x", 28), (90, 520))
    d.rectangle((400, 300, 440, 400), outline=0, width=3)
    paste(inventory, label("120298", 20, 90), (450, 320))
    paste(inventory, label("2x", 28), (395, 420))
    steps = []
    for n in (1, 2):
        p = page()
        paste(p, label(str(n), 48, stroke=3), (80, 80))
        ImageDraw.Draw(p).rectangle((300, 400, 900, 700), outline=0, width=4)  # a board
        ImageDraw.Draw(p).line((300, 400, 400, 300, 1000, 300, 900, 400), fill=0, width=4)
        steps.append(p)
    result = runner.invoke(app, ["run", str(_pdf(tmp_path, [inventory, *steps])), "--out", str(tmp_path / "o"),
                                 "--cell", "none"])
    assert result.exit_code in (0, 1), result.stderr
    assert (tmp_path / "o" / "catalog" / "catalog.yaml").is_file()
    assert "review" in result.stdout and "from detections" in result.stdout
    dets = json.loads((tmp_path / "o" / "detections.json").read_text())
    steps_read = [(im.get("step"), im.get("page")) for im in dets["images"] if im["kind"] == "step"]
    assert steps_read == [(1, 2), (2, 3)]


def test_apply_edits_naming_an_unknown_type_is_exit_2(tmp_path: Path) -> None:
    out = tmp_path / "c"
    assert runner.invoke(app, ["catalog", str(REAL / "Table-lack.pdf"), "--out", str(out)]).exit_code == 0
    assert (out / "catalog.html").is_file()
    before = (out / "catalog.yaml").read_text()
    edits = tmp_path / "edits.yaml"
    edits.write_text('{"delete": ["a999999"]}')
    result = runner.invoke(app, ["catalog", str(REAL / "Table-lack.pdf"), "--out", str(out), "--apply", str(edits)])
    assert result.exit_code == 2 and "a999999" in result.stderr and "edits.yaml" in result.stderr
    assert (out / "catalog.yaml").read_text() == before
    edits.write_text('{"counts": {"a115980": 4}, "add": [{"name": "leg", "page": 4, "box": [900, 300, 1000, 700]}]}')
    result = runner.invoke(app, ["catalog", str(REAL / "Table-lack.pdf"), "--out", str(out), "--apply", str(edits)])
    assert result.exit_code == 0, result.stderr
    assert (out / "templates" / "leg.png").is_file() and (out / "templates" / "a115980.png").is_file()


def test_a_page_turned_a_quarter_is_read_turned_back(tmp_path: Path) -> None:
    from PIL import ImageDraw

    inventory = page()
    d = ImageDraw.Draw(inventory)
    for x, text in ((100, "4x"), (400, "8x")):
        d.rectangle((x, 300, x + 40, 600), outline=0, width=3)
        paste(inventory, label(text, 28), (x - 5, 620))
    paste(inventory, label("115980", 20, 90), (150, 350))
    steps = []
    for n in (1, 2):
        p = page()
        paste(p, label(str(n), 48, stroke=3), (80, 80))
        steps.append(p)
    steps[1] = steps[1].rotate(90, expand=True)  # exported sideways
    result = runner.invoke(app, ["catalog", str(_pdf(tmp_path, [inventory, *steps])), "--out", str(tmp_path / "c")])
    assert result.exit_code == 0, result.stderr
    assert "page 3 is turned" in result.stderr
    reading = json.loads((tmp_path / "c" / "reading.json").read_text())
    assert [(s["step"], s["page"]) for s in reading["steps"]] == [(1, 2), (2, 3)]


def _long_manual(path: Path, pages: int) -> None:
    """Write Table-lack with its step pages repeated until it has ``pages`` pages."""
    import pypdfium2 as pdfium

    src = pdfium.PdfDocument(str(REAL / "Table-lack.pdf"))
    doc = pdfium.PdfDocument.new()
    doc.import_pages(src)
    while len(doc) < pages:
        doc.import_pages(src, [3 + (len(doc) - 3) % 4])  # pages 4-7: steps
    doc.save(str(path))


def test_a_long_manual_is_read_in_bounded_memory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The pages are kept compressed: reading 48 more pages adds a few MB, not their 48 x 2.9 MB of pixels
    # (at 100 dpi). The child's own peak (VmHWM), as the hostile tests measure it.
    from . import hostile
    from .hostile import atsg

    monkeypatch.setattr(hostile, "TIMEOUT_S", 600.0)  # a minute of OCR, more on a loaded machine

    peaks = {}
    for n in (16, 64):
        pdf = tmp_path / f"long-{n}.pdf"
        _long_manual(pdf, n)
        r = atsg("catalog", pdf, "--out", tmp_path / f"out-{n}", "--dpi", "100", preexec=None)
        assert r.code in (0, 1), r.err
        assert f"{n} pages:" in r.out
        peaks[n] = r.max_rss_kb
    raw = 48 * 827 * 1169 * 3 / 1024  # kB of the 48 pages' pixels
    assert peaks[64] - peaks[16] < 0.3 * raw, peaks
