"""The registry of files ``atsg build`` writes: name -> function of the ATSG returning its content.

Renderings are kept apart: Graphviz layout grows faster than linearly, and report.html lays out and
draws the whole graph too (seconds at 100,000 parts, for a page no browser opens comfortably), so above
``RENDER_LIMIT`` nodes they are skipped unless forced. ``atsg report DIR`` still writes the page alone.
"""

from __future__ import annotations

from collections.abc import Callable

from .io import atsg_json
from .io.files import Content
from .model import Atsg

Exporter = Callable[[Atsg], Content]
Renderer = Callable[[Atsg], dict[str, Content]]

RENDER_LIMIT = 5000
RENDERED = "atsg.svg/png and report.html"  # what the RENDERERS write, in words for messages and help


def _report(graph: Atsg) -> str:
    from .render.markdown import report

    return report(graph)


def _html_report(graph: Atsg) -> dict[str, Content]:
    from .report import render

    return {"report.html": render(graph)}


def _drawings(graph: Atsg) -> dict[str, Content]:
    from .render.graphviz import draw

    return {"atsg.svg": draw(graph, "svg"), "atsg.png": draw(graph, "png")}


EXPORTERS: dict[str, Exporter] = {
    "atsg.json": atsg_json.encode_chunks,  # written piece by piece as it is encoded
    "report.md": _report,
}

RENDERERS: dict[str, Renderer] = {
    "report.html": _html_report,
    "graphviz": _drawings,
}


def should_render(graph: Atsg, render: bool | None) -> bool:
    """Return whether to run the RENDERERS: always when forced (True), never when refused (False), else by size."""
    return render if render is not None else len(graph.nodes) <= RENDER_LIMIT


def not_rendered(graph: Atsg) -> str:
    """Return the line that says why a graph this large is written without its renderings."""
    return (f"{len(graph.nodes)} nodes: over {RENDER_LIMIT}, not writing {RENDERED} (--render forces them; "
            "'atsg report DIR' writes report.html alone)")
