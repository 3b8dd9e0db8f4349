"""``atsg build``: catalog + detections -> atsg.json, report.md, and the drawings and report.html, in one folder."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..errors import EmptyManualError, MissingActionError
from ..io.catalog import read_catalog
from ..io.detections import read_detections
from ..method import build as build_atsg
from ..outputs import RENDER_LIMIT, RENDERED, not_rendered, should_render
from ..pipeline.write import write_atsg
from .common import EXIT_INCONSISTENT, handled, keep_until_exit


@handled
def build(
    catalog: Annotated[Path, typer.Option("--catalog", "-c", help="The product's catalog (YAML).")],
    detections: Annotated[Path, typer.Option("--detections", "-d", help="The detections per image (JSON).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder to write atsg.json, drawings, report.md.")],
    min_score: Annotated[float, typer.Option(min=0.0, max=1.0, help="Drop detections scoring below this.")] = 0.0,
    render: Annotated[bool | None, typer.Option(
        "--render/--no-render", help=f"Write {RENDERED} (default: only up to {RENDER_LIMIT} nodes).")] = None,
) -> None:
    """Build the ATSG of a manual from its detections and the product's catalog."""
    cat = read_catalog(catalog)
    manual = read_detections(detections, cat)
    try:
        graph = build_atsg(cat, manual, min_score=min_score)
    except MissingActionError as exc:
        raise exc.with_path(catalog) from None
    except EmptyManualError as exc:
        raise exc.with_path(detections) from None
    if render is None and not should_render(graph, None):
        typer.echo(not_rendered(graph))
    written = write_atsg(graph, out, render)
    keep_until_exit((cat, manual, graph))
    verdict = "consistent" if graph.consistent else "NOT consistent"
    typer.echo(f"{graph.product}: {len(graph.units)} units, {len(graph.nodes)} nodes, {verdict}; "
               f"wrote {', '.join(written)} to {out}")
    for w in graph.warnings:
        typer.echo(f"warning: {w}", err=True)
    if not graph.consistent:
        raise typer.Exit(EXIT_INCONSISTENT)
