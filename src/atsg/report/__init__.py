"""The self-contained interactive HTML report of a run: ``render(graph, plan, images) -> str``.

    layout   where every node sits: one band per instruction image, chains left to right
    svg      the drawing as SVG markup
    manual   what the ATSG made of each detection, and the images as data URIs
    plan     a plan.json read defensively, into lanes of timed steps
    gantt    the plan's Gantt chart as SVG
    tables   Tables II and III, corrections and warnings as HTML
    html     the page: all of the above, the stylesheet and the scripts, inlined
"""

from __future__ import annotations

from .html import render

__all__ = ["render"]
