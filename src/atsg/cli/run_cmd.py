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

    from ..decode import Decoded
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
              dpi: float, decoded: Decoded | None = None) -> dict[str, bytes | str]:
    """Return the files ``atsg run`` writes besides ``atsg build``'s: images, overlays, detections, and
    with decoding ``decode.json`` (every candidate's verdict) and the refused candidates on the overlays."""
    from ..ingest import PARTS
    from ..render.overlay import REFUSED, Mark, marks_for, overlay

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
            dets = im.detections
            if decoded is not None:
                from ..decode.records import refused_in

                refused, why = refused_in(decoded, im.name)
                dets = (*dets, *refused)
                marks = [*marks, *(Mark(REFUSED, f"refused: {w}") for w in why)]
            files[f"overlays/{im.name}.png"] = overlay(page.pixels, dets, marks, lines)
    if decoded is not None:
        from ..decode.records import decode_json

        files["decode.json"] = json.dumps(decode_json(decoded), indent=1) + "\n"
    return files


def _progress(console: Console) -> Progress:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(TextColumn("{task.description:<10}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                    console=console, transient=True, disable=not console.is_terminal)


@handled
def run(
    manual: Annotated[Path, typer.Argument(help="The manual: a PDF, a folder of page images, or a YAML manifest.")],
    catalog: Annotated[Path, typer.Option("--catalog", "-c", help="The product's catalog (YAML).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write images, detections, overlays, ATSG.")],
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
    decode: Annotated[bool, typer.Option(
        "--decode/--no-decode", help="Choose among the detector's candidates the consistent set of highest score "
                                     "(--no-decode: build from what the detector kept).")] = True,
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
    cat = read_catalog(catalog)
    if detector not in DETECTORS:
        raise InputError(f"--detector: unknown detector {detector!r}; choose from {', '.join(DETECTORS)}")
    det = DETECTORS[detector](DetectorInput(cat, catalog, model, labels, classes, threshold))
    if decode:
        from ..decode.floor import lower

        thresholds = lower(det, threshold)  # the detector now hands over its weaker candidates too
    console = Console(stderr=True)
    for part in cat.parts:
        if detector == "template" and not part.templates:
            typer.echo(f"warning: {part.name} has no template image: the template detector cannot see it", err=True)
    with _progress(console) as progress:
        task = progress.add_task("pages")
        images = instruction_images(manual, dpi, gutter, lambda: progress.advance(task))
        check = getattr(det, "check", None)
        warnings: list[str] = check(images) if callable(check) else []
        task = progress.add_task("images", total=len(images))
        found = detect_all(det, images, jobs, lambda _: progress.advance(task))
    if decode:
        from ..decode.floor import kept

        # Page kinds from what the detector keeps (the weak candidates blur a parts list), then the
        # candidates grouped by those kinds.
        ims, _, kinds = classify(images, kept(found, thresholds), cat, auto=auto, parts_pages=frozenset(listed))
        pages = frozenset(im.page for im, k in zip(ims, kinds, strict=True) if k == PARTS)
        images, found, kinds = classify(images, found, cat, auto=False, parts_pages=pages)
    else:
        images, found, kinds = classify(images, found, cat, auto=auto, parts_pages=frozenset(listed))
    the_manual = Manual(tuple(Image(im.name, dets, kind) for im, dets, kind in zip(images, found, kinds, strict=True)),
                        str(manual))
    decoded = None
    if decode:
        from ..decode import decode as decode_atsg

        decoded = decode_atsg(cat, the_manual, thresholds)
        the_manual = decoded.manual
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
    files = run_files(graph, the_manual, images, manual, dpi, decoded)
    with AtomicDir(out) as stage:
        write_files(stage, files)
        written = write_outputs(graph, stage, render)
    n_det = sum(len(im.detections) for im in the_manual.images)
    parts = sum(k == PARTS for k in kinds)
    verdict = "consistent" if graph.consistent else "NOT consistent"
    typer.echo(f"{graph.product}: {len(images)} images ({parts} parts list), {n_det} detections, "
               f"{len(graph.units)} units, {verdict}; wrote images/, overlays/, detections.json, "
               + ("decode.json, " if decoded is not None else "") + f"{', '.join(written)} to {out}")
    if decoded is not None:
        from ..decode.records import summary as decode_summary

        typer.echo(decode_summary(decoded))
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

