"""``atsg run``: a manual's pages in, the ATSG out: ingest, detect, build, and draw what was found.

Writes into ``--out`` (atomically, all or nothing): ``images/`` (the instruction images, so a person can
check the split), ``images.json`` (where each came from), ``detections.json`` (the format ``atsg build``
reads), ``overlays/`` (each image with its detections and the ATSG's corrections), and everything
``atsg build`` writes (atsg.json, report.md, drawings).
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import EmptyManualError, InputError, MissingActionError
from ..io.catalog import read_catalog
from ..io.detections import dump_detections
from ..io.files import AtomicDir, write_files
from ..method import build as build_atsg
from ..model import Atsg, Image, Manual
from ..outputs import RENDER_LIMIT, RENDERED, not_rendered, should_render
from .build_cmd import write_outputs
from .common import EXIT_INCONSISTENT, handled

if TYPE_CHECKING:  # detection and ingest load numpy, OpenCV, pdfium: the functions below import them
    from rich.console import Console
    from rich.progress import Progress

    from ..ingest import InstructionImage

IMAGES_SCHEMA = "atsg-images/1"
# typer builds every command's help at start-up: the names of atsg.detect.DETECTORS, written out so that
# no other command imports the detectors (an unknown --detector is answered from the registry itself).
DETECTOR_NAMES = "template, onnx, labels"


def parse_parts_pages(value: str) -> tuple[bool, set[int]]:
    """Return (detect automatically?, page numbers) for ``--parts-pages`` = auto | none | 1,2,..."""
    v = value.strip().lower()
    if v == "auto":
        return True, set()
    if v == "none":
        return False, set()
    try:
        pages = {int(x) for x in v.split(",") if x.strip()}
    except ValueError:
        raise InputError(f"--parts-pages: {value!r} is not 'auto', 'none' or page numbers like 1,2") from None
    if not pages or min(pages) < 1:
        raise InputError(f"--parts-pages: {value!r} needs page numbers from 1")
    return False, pages


def png(pixels: Any) -> bytes:
    """Return the PNG bytes of an RGB array."""
    from PIL import Image as PILImage

    buf = io.BytesIO()
    PILImage.fromarray(pixels).save(buf, format="PNG")
    return buf.getvalue()


def images_json(images: list[InstructionImage], kinds: list[str], source: Path, dpi: float) -> str:
    """Return ``images.json``: where each instruction image came from, for a person and for ``atsg eval``."""
    from ..ingest import PARTS

    steps = 0
    rows = []
    for im, kind in zip(images, kinds, strict=True):
        steps += kind != PARTS
        rows.append({"image": im.name, "file": f"images/{im.name}.png", "page": im.page, "page_name": im.page_name,
                     "region": list(im.region), "kind": kind, "step": steps if kind != PARTS else None})
    return json.dumps({"schema": IMAGES_SCHEMA, "source": str(source), "dpi": dpi, "images": rows}, indent=1) + "\n"


def run_files(graph: Atsg, manual: Manual, images: list[InstructionImage], source: Path,
              dpi: float) -> dict[str, bytes | str]:
    """Return the files ``atsg run`` writes besides ``atsg build``'s: images, overlays, detections."""
    from ..ingest import PARTS
    from ..render.overlay import marks_for, overlay

    files: dict[str, bytes | str] = {
        "detections.json": json.dumps(dump_detections(manual), indent=1) + "\n",
        "images.json": images_json(images, [im.kind for im in manual.images], source, dpi),
    }
    step = 0
    for im, page in zip(manual.images, images, strict=True):
        files[f"images/{im.name}.png"] = png(page.pixels)
        if im.kind == PARTS:
            files[f"overlays/{im.name}.png"] = overlay(page.pixels, im.detections)
        else:
            step += 1
            marks, lines = marks_for(graph, step, im.detections)
            if im.step is not None:
                lines.insert(0, f"printed step {im.step}, page {im.page}")
            files[f"overlays/{im.name}.png"] = overlay(page.pixels, im.detections, marks, lines)
    return files


def unit_origins(graph: Atsg) -> str:
    """Return how many units came from detections and how many from the corrections, for the summary:
    "consistent" says nothing of how much the count check had to add."""
    from collections import Counter

    from ..model import UnitOrigin

    by = Counter(u.origin for u in graph.units)
    detected = by[UnitOrigin.DETECTED] + by[UnitOrigin.REGROUPED] + by[UnitOrigin.REPEATED]
    return f"{detected} from detections, {by[UnitOrigin.COUNT_ADDED]} added by the count check"


def _progress(console: Console) -> Progress:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(TextColumn("{task.description:<10}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                    console=console, transient=True, disable=not console.is_terminal)


@handled
def run(
    manual: Annotated[Path, typer.Argument(help="The manual: a PDF, a folder of page images, or a YAML manifest.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write images, detections, overlays, ATSG.")],
    catalog: Annotated[Path | None, typer.Option(
        "--catalog", "-c", help="The product's catalog (YAML); without it, atsg catalog reads one from the "
                                "manual first and writes it into OUT/catalog/ for review.")] = None,
    detector: Annotated[str, typer.Option(help=f"One of: {DETECTOR_NAMES}.")] = "template",
    model: Annotated[Path | None, typer.Option(help="The ONNX model (--detector onnx).")] = None,
    labels: Annotated[Path | None, typer.Option(help="The label file or folder (--detector labels).")] = None,
    classes: Annotated[Path | None, typer.Option(help="The class list of YOLO txt labels.")] = None,
    dpi: Annotated[float, typer.Option(min=36, max=600, help="Resolution PDF pages are rendered at.")] = 150.0,
    jobs: Annotated[int, typer.Option(min=1, max=64, help="Detect in this many processes.")] = 1,
    min_score: Annotated[float, typer.Option(min=0.0, max=1.0, help="Drop detections scoring below this.")] = 0.0,
    threshold: Annotated[float | None, typer.Option(
        min=0.0, max=1.0, help="The detector's own score threshold (default: the detector's).")] = None,
    gutter: Annotated[float, typer.Option(
        min=0.01, max=5.0, help="Narrowest white gap between two steps on a page, in inches.")] = 0.3,
    parts_pages: Annotated[str, typer.Option(
        help="Pages that are parts lists: 'auto' (leading pages showing most part types), 'none', or 1,2.")] = "auto",
    render: Annotated[bool | None, typer.Option(
        "--render/--no-render", help=f"Write {RENDERED} (default: only up to {RENDER_LIMIT} nodes).")] = None,
    cell: Annotated[str, typer.Option(
        "--cell", help="Plan the built ATSG for this robot cell (as 'atsg plan --cell'), or 'none'.")] = "dual-arm",
) -> None:
    """Read a manual's pages, detect the parts in each instruction image, build the ATSG and plan it."""
    from rich.console import Console

    from .plan_cmd import read_cell

    # Read the cell first: a bad cell is bad input, found before any work is done or written.
    the_cell = None if cell == "none" else read_cell(cell)

    from ..detect import DETECTORS, DetectorInput, detect_all
    from ..ingest import PARTS, instruction_images
    from ..ingest.pagekinds import classify

    auto, listed = parse_parts_pages(parts_pages)
    reading = None
    if catalog is None:
        from .catalog_cmd import read_catalog_first

        reading = read_catalog_first(manual, dpi)
        catalog = reading.catalog_path
    cat = read_catalog(catalog)
    if detector not in DETECTORS:
        raise InputError(f"--detector: unknown detector {detector!r}; choose from {', '.join(DETECTORS)}")
    det = DETECTORS[detector](DetectorInput(cat, catalog, model, labels, classes, threshold))
    console = Console(stderr=True)
    for part in cat.parts:
        if detector == "template" and not part.templates:
            typer.echo(f"warning: {part.name} has no template image: the template detector cannot see it", err=True)
    with _progress(console) as progress:
        task = progress.add_task("pages")
        if reading is None:
            images = instruction_images(manual, dpi, gutter, lambda: progress.advance(task))
        else:
            images = reading.images()
        check = getattr(det, "check", None)
        warnings: list[str] = check(images) if callable(check) else []
        task = progress.add_task("images", total=len(images))
        found = detect_all(det, images, jobs, lambda _: progress.advance(task))
    images, found, kinds = classify(images, found, cat, auto=auto, parts_pages=frozenset(listed))
    if reading is not None:  # the print's step numbers and callouts (see atsg.read.evidence)
        found = reading.with_callouts(images, found, frozenset(cat.names))
    the_manual = Manual(tuple(Image(im.name, dets, kind, 1, *(reading.step_page(im) if reading else (None, None)))
                              for im, dets, kind in zip(images, found, kinds, strict=True)), str(manual))
    try:
        graph = build_atsg(cat, the_manual, min_score=min_score)
    except MissingActionError as exc:
        # Detected, not typed: a missed or false detection may ask for a pair the product never joins.
        raise MissingActionError(exc.main, exc.part, catalog) if detector == "labels" else InputError(
            f"{exc.message}; the {detector} detector's findings asked for this pair: if the product never "
            "joins them, a part was missed or falsely detected (try --threshold, or --detector labels with "
            "corrected detections)", catalog) from None
    except EmptyManualError as exc:
        raise EmptyManualError(f"{exc.message}; {len(images)} image(s) were all taken as parts lists "
                               "(see --parts-pages)", manual) from None
    prob = None
    if the_cell is not None and graph.consistent:
        from ..plan import problem

        try:
            prob = problem(graph, the_cell[0])
        except InputError as exc:
            raise exc.with_path(the_cell[1]) from None
    if render is None and not should_render(graph, None):
        typer.echo(not_rendered(graph))
    files = run_files(graph, the_manual, images, manual, dpi)
    if reading is not None:
        files.update({f"catalog/{name}": data for name, data in reading.files.items()})
    with AtomicDir(out) as stage:
        write_files(stage, files)
        written = write_outputs(graph, stage, render)
    n_det = sum(len(d) for d in found)
    parts = sum(k == PARTS for k in kinds)
    verdict = "consistent" if graph.consistent else "NOT consistent"
    typer.echo(f"{graph.product}: {len(images)} images ({parts} parts list), {n_det} detections, "
               f"{len(graph.units)} units ({unit_origins(graph)}), {verdict}; wrote images/, overlays/, "
               f"detections.json, {', '.join(written)} to {out}")
    if reading is not None:
        typer.echo(f"catalog read from the manual: review {out / 'catalog' / 'catalog.yaml'} (what was read is "
                   f"drawn on {out / 'catalog' / 'pages'}/), then rerun with --catalog")
        reading.close()
    for w in (*warnings, *graph.warnings):
        typer.echo(f"warning: {w}", err=True)
    if not graph.consistent:
        raise typer.Exit(EXIT_INCONSISTENT)
    if prob is not None:
        from ..plan import Options, schedule
        from .plan_cmd import summary, write_plan
        from .report_cmd import write_report

        planned = schedule(prob, "cpsat", Options())
        typer.echo(f"{summary(planned)}; wrote {', '.join(write_plan(prob, planned, out))}")
        if (out / "report.html").exists():
            typer.echo(f"updated {write_report(out)}")

