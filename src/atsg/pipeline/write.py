"""What each stage of a run writes into its folder, each batch atomically (:class:`~atsg.io.files.AtomicDir`).

    detection_files   images/, overlays/ (as detected), images.json, detections.json
    atsg_outputs      atsg.json, report.md, and the drawings and report.html (``atsg build``'s registry)
    corrected_overlays  the overlays the ATSG corrected, redrawn
    plan_files        plan.json, gantt.png and every export of a plan
    write_report      report.html from what a folder holds (``atsg report``, and after ``atsg plan``), with
                      the 3D replay of a simulated run in it or in its sim/

The contents are made by the pure functions of method/, render/, report/ and plan/; only the ``write_``
functions here touch the folder.
"""

from __future__ import annotations

import io
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import AtsgError
from ..io import atsg_json
from ..io import run_folder as rf
from ..io.detections import dump_detections
from ..io.files import AtomicDir, Content, write_as_made, write_atomically
from ..model import Atsg, Detection, Image, ImageKind, Manual
from ..outputs import EXPORTERS, RENDERERS, should_render

if TYPE_CHECKING:  # the planner, the renderers and the ingest's arrays are imported where used
    from ..decode import Decoded
    from ..ingest import InstructionImage
    from ..plan import Plan, Problem
    from ..render.overlay import Mark

REPORT = "report.html"


def png(pixels: Any, dpi: float | None = None) -> bytes:
    """Return the PNG bytes of an RGB (or grey) array, stating ``dpi`` if given."""
    from PIL import Image as PILImage

    buf = io.BytesIO()
    PILImage.fromarray(pixels).save(buf, format="PNG", **({"dpi": (dpi, dpi)} if dpi is not None else {}))
    return buf.getvalue()


def detection_files(manual: Manual, images: Sequence[InstructionImage], source: str | Path,
                    dpi: float, decoded: Decoded | None = None) -> dict[str, Content]:
    """Return the detection stage's files: detections.json, images.json, each image and its overlay as
    detected (the ATSG stage redraws the overlays with its corrections), and with decoding
    ``decode.json`` (every candidate's verdict) and the refused candidates drawn on the overlays."""
    from ..render.overlay import DETECTED, Mark, overlay

    rows = [(im.name, page.page, page.page_name, page.region, im.kind)
            for im, page in zip(manual.images, images, strict=True)]
    files: dict[str, Content] = {
        rf.DETECTIONS: _json(dump_detections(manual)),
        rf.IMAGES: rf.dump_images(rf.image_index(rows, str(source), dpi)),
    }
    for im, page in zip(manual.images, images, strict=True):
        pixels = page.pixels
        files[rf.image_file(im.name)] = png(pixels)
        dets, marks = with_refused(decoded, im, [Mark(DETECTED)] * len(im.detections))
        files[rf.overlay_file(im.name)] = overlay(pixels, dets, marks, printed(im))
    if decoded is not None:
        from ..decode.records import decode_json

        files[rf.DECODE] = _json(decode_json(decoded))
    return files


def with_refused(decoded: Decoded | None, im: Image, marks: list[Mark]) -> tuple[tuple[Detection, ...], list[Mark]]:
    """The detections to draw on ``im``'s overlay and their marks: its own, and the candidates decoding
    refused there, in their own colour with the reason."""
    if decoded is None:
        return im.detections, marks
    from ..decode.records import refused_in
    from ..render.overlay import REFUSED, Mark

    refused, why = refused_in(decoded, im.name)
    return (*im.detections, *refused), [*marks, *(Mark(REFUSED, f"refused: {w}") for w in why)]


def printed(im: Image) -> list[str]:
    """The overlay's line naming the image's printed step and page, when the print was read for them."""
    return [f"printed step {im.step}, page {im.page}"] if im.step is not None else []


def corrected_overlays(graph: Atsg, manual: Manual, images: Sequence[InstructionImage],
                       plain: Mapping[str, Content], decoded: Decoded | None = None) -> dict[str, Content]:
    """Return every overlay with what the ATSG made of each detection: a step image that the ATSG corrected
    redrawn with its marks; the others as ``plain`` has them (a parts list, which the method does not read,
    and a step whose detections were all used as they were look the same either way)."""
    from ..render.overlay import DETECTED, Mark, marks_for, overlay

    out: dict[str, Content] = {}
    step = 0
    for im, page in zip(manual.images, images, strict=True):
        name = rf.overlay_file(im.name)
        out[name] = plain[name]
        if im.kind is not ImageKind.PARTS:
            step += 1
            marks, lines = marks_for(graph, step, im.detections)
            if lines or any(m != Mark(DETECTED) for m in marks):
                dets, all_marks = with_refused(decoded, im, list(marks))
                out[name] = overlay(page.pixels, dets, all_marks, printed(im) + lines)
    return out


def _json(value: Any) -> str:
    import json

    return json.dumps(value, indent=1) + "\n"


def atsg_outputs(graph: Atsg, render: bool | None) -> Iterator[Mapping[str, Content]]:
    """Yield every registered output of ``graph`` in turn (the renderings only when ``render`` or the size
    says so), so that each can be written while the next is made."""
    for name, fn in EXPORTERS.items():
        yield {name: fn(graph)}
    if should_render(graph, render):
        for renderer in RENDERERS.values():
            yield renderer(graph)


def write_atsg(graph: Atsg, out: Path, render: bool | None) -> list[str]:
    """Write every registered output of ``graph`` into ``out``, all appearing at once; return the names."""
    return write_as_made(out, atsg_outputs(graph, render))


def plan_files(prob: Problem, plan: Plan) -> dict[str, Content]:
    """Return plan.json, gantt.png and every export of ``plan``."""
    from ..plan import plan_json
    from ..plan.export import EXPORTERS as PLAN_EXPORTERS
    from ..render.gantt import gantt

    contents: dict[str, Content] = {rf.PLAN: plan_json.dumps(plan, prob), "gantt.png": gantt(plan)}
    for export in PLAN_EXPORTERS.values():
        contents.update(export(prob, plan))
    return contents


def write_plan(prob: Problem, plan: Plan, out: Path) -> list[str]:
    """Write plan.json, gantt.png and every export of ``plan`` into ``out`` atomically; return the names."""
    return write_atomically(out, plan_files(prob, plan))


def report_page(folder: Path) -> str:
    """Return report.html for run folder ``folder``: its ATSG, its plan when one is there (a plan that
    cannot be read is named on the page instead: it never stops the report), and its images."""
    from ..report import render  # imported here: only commands that write the report pay for it

    graph = atsg_json.read(folder / rf.ATSG)
    plan: Plan | None = None
    problem = ""
    if (folder / rf.PLAN).is_file():
        try:
            plan = rf.read_plan(folder)
        except AtsgError as exc:  # unreadable, not a plan, another version: all named on the page
            problem = str(exc)
    images = rf.find_images(folder / rf.IMAGES_DIR, [im.name for im in graph.images])
    replay, replay_problem = _replay(folder)
    return render(graph, plan, images, plan_problem=problem, decoding=rf.read_decode(folder),
                  replay=replay, replay_problem=replay_problem)


def _replay(folder: Path) -> tuple[dict[str, Any] | None, str]:
    """The 3D replay's data of the simulated run in ``folder`` (or its ``sim/``), or why there is none:
    ``(None, "")`` where no run is; a run that cannot be replayed is named on the page, never fatal."""
    from ..report.replay import replay_data

    path = rf.find_sim(folder)
    if path is None:
        return None, ""
    try:
        return replay_data(rf.read_sim(path)), ""
    except AtsgError as exc:
        return None, f"{path}: {exc.message}"


def write_report(folder: Path) -> Path:
    """Write ``folder/report.html`` atomically from what ``folder`` holds; return its path."""
    page = report_page(folder)
    with AtomicDir(folder) as stage:
        (stage / REPORT).write_text(page, encoding="utf-8")
    return folder / REPORT
