"""``atsg run``: a manual's pages in, the ATSG and its plan out (:func:`atsg.pipeline.run_manual`).

Writes into ``--out`` stage by stage, each stage's files at once: ``images/`` (the instruction images, so a
person can check the split), ``images.json`` (where each came from), ``detections.json`` (the format
``atsg build`` reads), ``overlays/`` (each image with its detections, then with the ATSG's corrections),
everything ``atsg build`` writes (atsg.json, report.md, drawings), the plan, and ``run.json`` (the stages
done). A stage that cannot run stops the run (one line, exit 2) and the earlier stages' files stay.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..detect.registry import DETECTOR_NAMES
from ..errors import AtsgError
from ..outputs import RENDER_LIMIT, RENDERED, not_rendered, should_render
from ..plan.bundled import BUNDLED_CELLS
from .common import EXIT_INCONSISTENT, handled, keep_until_exit

if TYPE_CHECKING:
    from rich.console import Console
    from rich.progress import Progress

    from ..io.run_folder import StageRecord
    from ..model import Atsg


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
    detector: Annotated[str, typer.Option(help=f"One of: {', '.join(DETECTOR_NAMES)}.")] = "template",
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
        "--cell", help="Plan the built ATSG for this robot cell (a cell YAML, or a bundled cell: "
                       f"{', '.join(BUNDLED_CELLS)}), or 'none'.")] = "dual-arm",
    decode: Annotated[bool, typer.Option(
        "--decode/--no-decode",
        help="Choose among the detector's candidates (scores down to a floor) the consistent set of highest "
             "score; --no-decode takes what the detector kept.")] = True,
    allow_outside: Annotated[bool, typer.Option(
        help="Read templates and manifest pages outside the catalog's and manifest's folders.")] = False,
) -> None:
    """Read a manual's pages, detect the parts in each instruction image, build the ATSG and plan it."""
    from rich.console import Console

    from ..io.inputs import allow_outside as allow_outside_inputs
    from ..pipeline import Hooks, RunOptions, run_manual
    from ..plan.summary import summary

    allow_outside_inputs(allow_outside)

    reading = None
    if catalog is None:
        from .catalog_cmd import progress_counter, read_catalog_first

        with _progress(Console(stderr=True)) as progress:
            reading = read_catalog_first(manual, dpi, progress_counter(progress))
        catalog = reading.catalog_path

    options = RunOptions(detector=detector, model=model, labels=labels, classes=classes, threshold=threshold,
                         dpi=dpi, gutter=gutter, parts_pages=parts_pages, jobs=jobs, min_score=min_score,
                         render=render, cell=None if cell == "none" else cell, decode=decode)
    written: list[StageRecord] = []
    with _progress(Console(stderr=True)) as progress:
        def counter(what: str, total: int | None) -> Callable[[], None]:
            task = progress.add_task(what, total=total)
            return lambda: progress.advance(task)

        def warn(text: str) -> None:
            typer.echo(f"warning: {text}", err=True)

        try:
            result = run_manual(manual, catalog, out, options, Hooks(counter, warn, written.append), reading=reading)
        except AtsgError:
            if written:  # the stages before the one that stopped the run keep their files: say where
                typer.echo(f"kept {', '.join(dict.fromkeys(f for s in written for f in s.files))} in {out}")
            raise
        finally:
            if reading is not None:
                reading.close()
    graph = result.graph
    keep_until_exit(result)
    if render is None and not should_render(graph, None):
        typer.echo(not_rendered(graph))
    verdict = "consistent" if graph.consistent else "NOT consistent"
    atsg_files = [f for s in result.stages if s.stage == "build" for f in s.files if f != "overlays/"]
    typer.echo(f"{graph.product}: {len(result.manual.images)} images ({result.parts_lists} parts list), "
               f"{result.detections} detections, {len(graph.units)} units ({unit_origins(graph)}), {verdict}; "
               f"wrote images/, overlays/, detections.json, " + ("decode.json, " if result.decoded else "")
               + f"{', '.join(atsg_files)} to {out}")
    if result.decoded is not None:
        from ..decode.records import summary as decode_summary

        typer.echo(decode_summary(result.decoded))
    if reading is not None:
        typer.echo(f"catalog read from the manual: review {out / 'catalog' / 'catalog.yaml'} (what was read is "
                   f"drawn on {out / 'catalog' / 'pages'}/), then rerun with --catalog")
    for w in graph.warnings:
        typer.echo(f"warning: {w}", err=True)
    if not graph.consistent:
        raise typer.Exit(EXIT_INCONSISTENT)
    if result.plan is not None:
        plan_files = [f for s in result.stages if s.stage == "plan" for f in s.files if f != "report.html"]
        typer.echo(f"{summary(result.plan)}; wrote {', '.join(plan_files)}")
        if result.report is not None:
            typer.echo(f"updated {result.report}")
