"""Reading manuals as pixels: PDFs, folders, manifests, the gutter split, and every bad manual as a
one-line error (exit code 2, nothing written)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from atsg.cli import app
from atsg.errors import ManualError
from atsg.ingest import (
    FolderPages,
    ManifestPages,
    PdfPages,
    SplitOptions,
    cut_pages,
    instruction_images,
    open_manual,
    split_regions,
    unique_names,
)
from atsg.ingest.folder import natural_key
from atsg.ingest.model import InstructionImage, Pixels
from tests.test_detect import draw, paste, posed, write_catalog

OPTIONS = SplitOptions.for_dpi(150)
A4 = (1240, 1754)


def step_page(steps: int = 2, page_number: bool = True) -> tuple[Pixels, list[tuple[int, int, int, int]]]:
    """Return a page with ``steps`` steps stacked between wide gutters, each with its number at the top
    left, parts joined by arrows, and a side drawing of screws; and each step's true extent."""
    c = np.full((A4[1], A4[0]), 255, np.uint8)
    truth = []
    cell = (A4[1] - 200) // steps
    for k in range(steps):
        y0 = 100 + k * cell
        cv2.putText(c, str(k + 1), (90, y0 + 40), cv2.FONT_HERSHEY_SIMPLEX, 1.6, 0, 4, cv2.LINE_AA)
        boxes = [(90, y0 + 5, 125, y0 + 42)]
        boxes.append(paste(c, posed(draw("star"), 1.2), 380, y0 + 110))
        boxes.append(paste(c, posed(draw("wheel"), 1.0), 220, y0 + 150))
        cv2.arrowedLine(c, (300, y0 + 200), (400, y0 + 220), 0, 2, cv2.LINE_AA)
        for j in range(2):  # screws far to the right, behind a wide white gap
            boxes.append(paste(c, draw("screw"), 1000 + 40 * j, y0 + 200))
        truth.append((min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes),
                      max(b[3] for b in boxes)))
    if page_number:
        cv2.putText(c, "7", (A4[0] // 2, A4[1] - 40), cv2.FONT_HERSHEY_SIMPLEX, 0.6, 0, 1, cv2.LINE_AA)
    return np.repeat(c[:, :, None], 3, axis=2), truth


def contains(outer: tuple[int, int, int, int], inner: tuple[int, int, int, int]) -> bool:
    return outer[0] <= inner[0] and outer[1] <= inner[1] and outer[2] >= inner[2] and outer[3] >= inner[3]


def test_split_finds_each_step_with_its_number_and_side_parts_but_not_the_page_number() -> None:
    pixels, truth = step_page(3)
    regions = split_regions(pixels, OPTIONS)
    assert len(regions) == 3
    for region, want in zip(regions, truth, strict=True):
        assert contains(region, want)
        assert region[3] - want[3] <= 2 * OPTIONS.margin  # the page number stays out
    assert regions == tuple(sorted(regions, key=lambda r: r[1]))


def cut_step_page(numbers: bool) -> tuple[Pixels, list[tuple[int, int, int, int]]]:
    """Return a page of two steps whose first draws a part a gutter and a half above the assembly it goes
    into (white rows all across between them), with or without the steps' numbers; and the drawings."""
    c = np.full((A4[1], A4[0]), 255, np.uint8)
    above = paste(c, posed(draw("star"), 1.0), 400, 100)
    below = paste(c, posed(draw("plate"), 1.2), 300, above[3] + int(1.5 * OPTIONS.gutter))
    second = paste(c, posed(draw("wheel"), 1.2), 400, 1100)
    if numbers:
        for k, y in ((1, 140), (2, 1140)):
            cv2.putText(c, str(k), (90, y), cv2.FONT_HERSHEY_SIMPLEX, 1.6, 0, 4, cv2.LINE_AA)
    return np.repeat(c[:, :, None], 3, axis=2), [above, below, second]


def test_a_step_cut_by_a_gutter_wide_gap_is_joined_to_its_numbered_half() -> None:
    pixels, (above, below, second) = cut_step_page(numbers=True)
    first, other = split_regions(pixels, OPTIONS)
    assert contains(first, above) and contains(first, below) and contains(other, second)
    # A page that prints no step numbers keeps its pieces as the gutters cut them.
    pixels, drawn = cut_step_page(numbers=False)
    regions = split_regions(pixels, OPTIONS)
    assert len(regions) == 3 and all(contains(r, d) for r, d in zip(regions, drawn, strict=True))


def test_split_reads_a_grid_row_by_row() -> None:
    c = np.full((1000, 1000), 255, np.uint8)
    for row in range(2):
        for col in range(2):
            paste(c, posed(draw("plate"), 2.0), 100 + 450 * col, 100 + 450 * row)
    regions = split_regions(np.repeat(c[:, :, None], 3, axis=2), OPTIONS)
    assert [(r[0] < 500, r[1] < 500) for r in regions] == [(True, True), (False, True), (True, False), (False, False)]


def test_a_blank_page_is_an_error() -> None:
    with pytest.raises(ManualError, match="no content"):
        split_regions(np.full((300, 200, 3), 255, np.uint8), OPTIONS)


def write_pdf(path: Path, pages: list[Pixels], dpi: int = 150) -> Path:
    ims = [Image.fromarray(p).convert("RGB") for p in pages]
    ims[0].save(path, save_all=True, append_images=ims[1:], resolution=dpi)
    return path


def test_a_pdf_renders_at_the_asked_resolution(tmp_path: Path) -> None:
    page, _ = step_page(1)
    pdf = write_pdf(tmp_path / "m.pdf", [page, page])
    pages = PdfPages(pdf, 75)
    assert len(pages) == 2
    first = next(iter(pages))
    assert first.name == "page-001" and first.pixels.dtype == np.uint8
    assert abs(first.pixels.shape[0] - 877) <= 1 and abs(first.pixels.shape[1] - 620) <= 1
    assert [p.number for p in PdfPages(pdf, 150)] == [1, 2]


def encrypted_pdf(path: Path) -> Path:
    """Write a PDF protected by the standard security handler with a password nobody knows."""
    objs = [b"<< /Type /Catalog /Pages 2 0 R >>", b"<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
            b"<< /Type /Page /Parent 2 0 R /MediaBox [0 0 200 200] >>",
            b"<< /Filter /Standard /V 1 /R 2 /O <" + b"11" * 32 + b"> /U <" + b"22" * 32 + b"> /P -4 >>"]
    out = bytearray(b"%PDF-1.4\n")
    offsets = []
    for i, o in enumerate(objs, 1):
        offsets.append(len(out))
        out += b"%d 0 obj\n" % i + o + b"\nendobj\n"
    xref = len(out)
    out += b"xref\n0 %d\n0000000000 65535 f \n" % (len(objs) + 1)
    for offset in offsets:
        out += b"%010d 00000 n \n" % offset
    out += (b"trailer\n<< /Size %d /Root 1 0 R /Encrypt 4 0 R /ID [<0123456789abcdef0123456789abcdef> "
            b"<0123456789abcdef0123456789abcdef>] >>\nstartxref\n%d\n%%%%EOF\n" % (len(objs) + 1, xref))
    path.write_bytes(bytes(out))
    return path


def test_unreadable_and_encrypted_pdfs_are_one_line_errors(tmp_path: Path) -> None:
    with pytest.raises(ManualError, match="encrypted") as err:
        PdfPages(encrypted_pdf(tmp_path / "e.pdf"))
    assert str(tmp_path / "e.pdf") in str(err.value)
    (tmp_path / "j.pdf").write_bytes(b"%PDF-1.4 then nothing useful")
    with pytest.raises(ManualError, match="not a readable PDF"):
        PdfPages(tmp_path / "j.pdf")
    with pytest.raises(ManualError, match="no such file"):
        open_manual(tmp_path / "nope.pdf")


def test_a_folder_is_read_in_natural_order_and_skips_other_files(tmp_path: Path) -> None:
    page, _ = step_page(1)
    for name in ("page-10.png", "page-2.jpg", "page-1.PNG"):
        Image.fromarray(page).save(tmp_path / name)
    (tmp_path / "notes.txt").write_text("not a page")
    pages = FolderPages(tmp_path)
    assert [p.name for p in pages] == ["page-1", "page-2", "page-10"]
    assert sorted(["a10", "a2", "b1", "a1"], key=natural_key) == ["a1", "a2", "a10", "b1"]


def test_an_empty_folder_and_a_broken_image_are_errors(tmp_path: Path) -> None:
    with pytest.raises(ManualError, match="no PNG or JPEG"):
        FolderPages(tmp_path)
    (tmp_path / "p.png").write_bytes(b"\x89PNG broken")
    with pytest.raises(ManualError, match="not a readable PNG or JPEG") as err:
        list(FolderPages(tmp_path))
    assert str(tmp_path / "p.png") in str(err.value)


def test_a_manifest_names_pages_regions_and_kinds(tmp_path: Path) -> None:
    page, _ = step_page(2)
    write_pdf(tmp_path / "m.pdf", [page, page])
    Image.fromarray(page).save(tmp_path / "scan.png")
    (tmp_path / "manual.yaml").write_text(
        "source: m.pdf\n"
        "pages:\n"
        "  - {page: 1, kind: parts, split: false}\n"
        "  - page: 2\n"
        "    regions: [[0, 0, 1240, 877], {box: [0, 877, 1240, 1754], name: second}]\n"
        "  - {file: scan.png}\n")
    pages = ManifestPages(tmp_path / "manual.yaml")
    images = list(cut_pages(pages, OPTIONS))
    assert [(im.name, im.page, im.kind) for im in images] == [
        ("page-001", 1, "parts"), ("page-002-1", 2, None), ("second", 2, None), ("scan-1", 3, None),
        ("scan-2", 3, None)]
    assert images[2].region == (0, 877, 1240, 1754) and images[2].pixels.shape == (877, 1240, 3)


@pytest.mark.parametrize(("text", "message"), [
    ("pages: []\n", "pages: List should have at least 1 item"),
    ("pages: [{page: 1}]\n", "needs a 'source' PDF"),
    ("source: m.pdf\npages: [{page: 5}]\n", "page 5 is not in m.pdf"),
    ("source: m.pdf\npages: [{page: 1, file: x.png}]\n", "exactly one of 'page'"),
    ("source: m.pdf\npages: [{page: 1, regions: [[10, 10, 5, 5]]}]\n", "regions.0: a region must be"),
    ("pages: [{file: missing.png}]\n", "no such file"),
])
def test_a_bad_manifest_is_a_one_line_error(tmp_path: Path, text: str, message: str) -> None:
    page, _ = step_page(1)
    write_pdf(tmp_path / "m.pdf", [page])
    (tmp_path / "manual.yaml").write_text(text)
    with pytest.raises(ManualError) as err:
        list(ManifestPages(tmp_path / "manual.yaml"))
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_region_outside_its_page_is_an_error(tmp_path: Path) -> None:
    page, _ = step_page(1)
    write_pdf(tmp_path / "m.pdf", [page])
    (tmp_path / "manual.yaml").write_text("source: m.pdf\npages: [{page: 1, regions: [[0, 0, 5000, 10]]}]\n")
    with pytest.raises(ManualError, match="lies outside the page"):
        list(ManifestPages(tmp_path / "manual.yaml"))


def test_instruction_images_of_a_pdf_and_unique_names(tmp_path: Path) -> None:
    page, _ = step_page(2)
    counted: list[None] = []
    images = instruction_images(write_pdf(tmp_path / "m.pdf", [page]), page_done=lambda: counted.append(None))
    assert [im.name for im in images] == ["page-001-1", "page-001-2"] and len(counted) == 1
    assert all(im.page_name == "page-001" and abs(im.page_size[0] - 1240) <= 1 for im in images)
    px = np.zeros((2, 2, 3), np.uint8)
    same = [InstructionImage.of("a", 1, (0, 0, 2, 2), px), InstructionImage.of("a", 2, (0, 0, 2, 2), px)]
    assert [im.name for im in unique_names(same)] == ["a", "a~2"]


runner = CliRunner()


def run_cli(*args: str | Path) -> tuple[int, str]:
    result = runner.invoke(app, [str(a) for a in args])
    return result.exit_code, result.stderr


@pytest.mark.slow  # atsg run makes the template detector (calibrating it) before it opens the manual
@pytest.mark.parametrize(("case", "message"), [
    ("encrypted", "m.pdf: the PDF is encrypted (it needs a password); save an unprotected copy"),
    ("unreadable", "m.pdf: not a readable PDF (PDFium cannot load it)"),
    ("empty-folder", "pages: the folder holds no PNG or JPEG page image"),
    ("blank-page", "m.pdf: page 2 has no content (it is blank)"),
])
def test_bad_manuals_exit_2_with_one_line_and_write_nothing(tmp_path: Path, case: str, message: str) -> None:
    catalog = write_catalog(tmp_path / "cat")
    if case == "encrypted":
        manual = encrypted_pdf(tmp_path / "m.pdf")
    elif case == "unreadable":
        manual = tmp_path / "m.pdf"
        manual.write_bytes(b"garbage")
    elif case == "empty-folder":
        manual = tmp_path / "pages"
        manual.mkdir()
    else:
        page, _ = step_page(1)
        manual = write_pdf(tmp_path / "m.pdf", [page, np.full_like(page, 255)])
    code, err = run_cli("run", manual, "--catalog", catalog, "--out", tmp_path / "out")
    assert (code, err) == (2, f"atsg: error: {tmp_path}/{message}\n")
    assert not (tmp_path / "out").exists()
