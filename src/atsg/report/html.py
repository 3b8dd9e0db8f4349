"""The report: one self-contained HTML page that shows an ATSG, its manual's images and its plan.

:func:`render` is pure: it takes the values and returns the page's text. Everything the page needs is
inside it: the stylesheet, the scripts (ours and the vendored ``svg-pan-zoom``), the drawing (SVG),
the data the scripts read (JSON), and the images (data URIs). So the file opens from disk with no
server and no network, and can be mailed as it is.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from functools import cache
from html import escape
from importlib import resources
from typing import TYPE_CHECKING, Any

from ..model import Atsg, NodeKind
from .decoding import decoding_tab
from .gantt import draw_gantt, tool_colours
from .layout import Layout, layout
from .manual import Picture, manual_view, picture
from .plan import PlanView, plan_view
from .svg import draw
from .tables import corrections, table_ii, table_iii, warnings

if TYPE_CHECKING:
    from ..io.run_folder import DecodeRecord
    from ..plan.timeline import Plan

# Above this many nodes the page leaves the drawing out: a browser cannot lay out and pan a drawing
# of hundreds of thousands of elements smoothly, and the file would weigh hundreds of megabytes.
DRAW_LIMIT = 60_000

_KIND = {NodeKind.OBJECT: "o", NodeKind.MOTION: "m", NodeKind.HAND: "h"}

# Drawn, not typed: the media-control characters are missing from many fonts.
_ICON = '<svg class="ico" viewBox="0 0 16 16" aria-hidden="true"><path d="{}"/></svg>'
ICONS = {"play": _ICON.format("M4 2.5v11l9.5-5.5z"),
         "pause": _ICON.format("M3.5 2.5h3.2v11H3.5zM9.3 2.5h3.2v11H9.3z"),
         "back": _ICON.format("M3 2.5h2v11H3zM13 2.5v11L5.5 8z"),
         "fwd": _ICON.format("M11 2.5h2v11h-2zM3 2.5v11L10.5 8z")}


@cache
def _asset(name: str) -> str:
    return resources.files("atsg.report").joinpath(name).read_text(encoding="utf-8")


def _script_json(value: Any) -> str:
    """Return ``value`` as JSON that is safe inside a ``<script>`` element: no ``<`` at all (JSON can
    hold one only in a string, where ``\\u003c`` means the same), so no name can end the element
    (``</script>``) or put the HTML parser into a comment (``<!--``) or a script's escaped states
    (``<script``), which swallow the page's own scripts."""
    text = json.dumps(value, separators=(",", ":"), ensure_ascii=False)
    return text.replace("<", "\\u003c").replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def _data(graph: Atsg, lay: Layout | None, plan: PlanView | None, pictures: dict[int, Picture]) -> dict[str, Any]:
    nodes: dict[str, Any] = {}
    # An output's child parts follow from its unit's inputs (the page derives them on demand); writing
    # them for every node would make the page grow with nodes times part types.
    outputs = {u.output for u in graph.units}
    for n in graph.nodes:
        d: dict[str, Any] = {"k": _KIND[n.kind], "n": n.name, "i": n.image, "o": n.origin, "t": n.note}
        if n.kind is NodeKind.OBJECT and n.id not in outputs:
            d["p"] = dict(n.parts)
        if n.instance is not None:
            d["s"] = n.instance
        nodes[n.id] = d
    units = [{"id": u.id, "image": u.image, "motion": u.motion, "main": u.main, "part": u.part, "hand": u.hand,
              "origin": u.origin.value, "mi": u.main_input, "pi": u.part_input, "out": u.output,
              "m": u.motion_node, "h": u.hand_node, "g": u.holding_node, "prov": u.provenance} for u in graph.units]
    kinds = {k: sum(1 for n in graph.nodes if n.kind is k) for k in NodeKind}
    out: dict[str, Any] = {
        "product": graph.product,
        "consistent": graph.consistent,
        "counts": {"nodes": len(graph.nodes), "units": len(graph.units), "images": len(graph.images),
                   "edges": len(graph.edges), "object": kinds[NodeKind.OBJECT], "motion": kinds[NodeKind.MOTION],
                   "hand": kinds[NodeKind.HAND]},
        "warnings": list(graph.warnings[:50]),
        "final": None if graph.final is None else {"main": graph.final.main, "parts": dict(graph.final.parts)},
        "nodes": nodes,
        "units": units,
        "manual": manual_view(graph),
        "pictures": {str(i): [p.width, p.height] for i, p in pictures.items()},
        "drawn": lay is not None,
    }
    if lay is not None:
        out["pos"] = {k: [round(x), round(y)] for k, (x, y) in lay.where.items()}
        out["bands"] = {str(b.image): [round(b.x), round(b.y), round(b.width), round(b.height)] for b in lay.bands}
    out["plan"] = plan is not None  # the plan itself is in #atsg-plan, read when first needed
    return out


def _plan_data(plan: PlanView | None) -> dict[str, Any] | None:
    if plan is None:
        return None
    return {"makespan": plan.makespan, "colours": tool_colours(plan), "gantt": draw_gantt(plan),
            "lanes": [{"arm": lane.arm, "steps": [[s.start, s.end, s.unit, s.label, s.part, s.target, s.tool]
                                                  for s in lane.steps]} for lane in plan.lanes]}


def _boxes(graph: Atsg) -> bool:
    return any(d.box is not None for im in graph.images for d in im.detections)


def _header(graph: Atsg) -> str:
    kinds = {k: sum(1 for n in graph.nodes if n.kind is k) for k in NodeKind}
    verdict = ('<span class="verdict ok" id="verdict">consistent</span>' if graph.consistent
               else '<span class="verdict bad" id="verdict">not consistent</span>')
    stat = [("count-nodes", len(graph.nodes), "nodes"), ("count-object", kinds[NodeKind.OBJECT], "object"),
            ("count-motion", kinds[NodeKind.MOTION], "motion"), ("count-hand", kinds[NodeKind.HAND], "hand"),
            ("count-units", len(graph.units), "units"), ("count-images", len(graph.images), "images")]
    counts = "".join(f'<span class="st {i.split("-")[1]}"><b id="{i}">{v:,}</b> {label}</span>'
                     for i, v, label in stat)
    return (f'<header><div class="brand"><span class="logo">ATSG</span><h1>{escape(graph.product)}</h1>{verdict}</div>'
            f'<div class="counts">{counts}</div></header>')


def _toolbar(graph: Atsg) -> str:
    types = sorted({n.name for n in graph.nodes if n.kind is NodeKind.OBJECT})
    options = "".join(f'<option value="{escape(t)}">' for t in types)
    return ('<div class="toolbar"><div class="search"><input id="search" type="search" list="part-types" '
            'placeholder="Search a part (e.g. ' + escape(types[0] if types else "screw") + ') \u2014 press /" '
            'autocomplete="off" spellcheck="false"><datalist id="part-types">' + options + '</datalist>'
            '<span id="search-count" class="muted"></span><button id="search-prev" title="Previous match">\u25b2'
            '</button><button id="search-next" title="Next match (Enter)">\u25bc</button></div>'
            '<div class="zoom"><button id="zoom-out" title="Zoom out">\u2212</button><button id="zoom-in" '
            'title="Zoom in">+</button><button id="fit" title="Show the whole graph">Fit</button></div>'
            '<div class="legend"><span class="lg ko">object</span><span class="lg km">motion</span>'
            '<span class="lg kh">hand</span><span class="lg mr">regrouped</span><span class="lg ma">count-added</span>'
            '<span class="lg px">from another image</span></div></div>')


def _plan_tab(plan: PlanView | None, problem: str) -> str:
    if plan is None:
        text = escape(problem) if problem else (
            "No plan.json beside atsg.json: run <code>atsg plan</code> to schedule the units on a robot cell.")
        return f'<p class="muted" id="no-plan">{text}</p>'
    colours = tool_colours(plan)
    legend = "".join(f'<span class="tool"><i style="background:{c}"></i>{escape(t)}</span>' for t, c in colours.items())
    summary = "".join(f"<span><b>{escape(k)}</b> {escape(v)}</span>" for k, v in plan.summary)
    skipped = f'<span class="warn">{plan.skipped} unreadable steps skipped</span>' if plan.skipped else ""
    return (f'<div class="plan-bar"><button id="play" title="Play the assembly">{ICONS["play"]}</button>'
            f'<button id="step-back" title="Previous unit">{ICONS["back"]}</button>'
            f'<button id="step-fwd" title="Next unit">{ICONS["fwd"]}</button>'
            f'<input id="time" type="range" min="0" max="{plan.makespan:g}" step="any" value="0">'
            f'<output id="time-label">0 / {plan.makespan:g}</output>'
            '<select id="speed" title="Playback speed"><option value="0.5">0.5\u00d7</option>'
            '<option value="1" selected>1\u00d7</option><option value="2">2\u00d7</option>'
            '<option value="4">4\u00d7</option></select>'
            '<label><input id="follow" type="checkbox" checked> follow in graph</label>'
            f'<div class="tools">{legend}</div></div>'
            '<div class="gantt-wrap" id="gantt-wrap"></div>'
            f'<div id="plan-now" class="muted"></div><div class="plan-summary">{summary}{skipped}</div>')


def _replay_tab(replay: Mapping[str, Any] | None, problem: str) -> str:
    if replay is None:
        return f'<p class="muted" id="no-replay">{escape(problem)}</p>'
    m = replay["metrics"]
    facts = [("executed", f"{m.get('executed_makespan', 0):g} s"),
             ("scheduled", f"{m.get('scheduled_makespan', 0):g} s"),
             ("pose error max",
              f"{m.get('max_position_error_mm', 0):.2f} mm, {m.get('max_angle_error_deg', 0):.2f}\u00b0"),
             ("motions", f"{m.get('motions', 0)} ({m.get('motions_first_try', 0)} at the first try)"),
             ("verified", str(m.get("verified")))]
    summary = "".join(f"<span><b>{escape(k)}</b> {escape(v)}</span>" for k, v in facts)
    return (f'<div class="plan-bar"><button id="replay-play" title="Play the simulated run">{ICONS["play"]}</button>'
            '<input id="replay-time" type="range" min="0" max="1" step="any" value="0">'
            '<output id="replay-label"></output><select id="replay-speed" title="Playback speed (x real time)">'
            '<option value="1">1\u00d7</option><option value="5" selected>5\u00d7</option>'
            '<option value="10">10\u00d7</option><option value="20">20\u00d7</option></select>'
            f'<div class="plan-summary">{summary}</div></div>'
            '<div class="replay-main"><div id="replay-view"></div><div id="replay-now"></div></div>')


def _replay_scripts(replay: Mapping[str, Any] | None) -> str:
    if replay is None:
        return ""
    return (f'<script type="application/json" id="atsg-replay">{_script_json(replay)}</script>'
            f'<script>/*! three.js r187 (three, OrbitControls), MIT:\n{_asset("vendor/three.LICENSE")}*/\n'
            f'{_asset("vendor/three.min.js")}</script><script>{_asset("replay.js")}</script>')


def render(graph: Atsg, plan: Plan | None = None, images: Mapping[str, bytes] | None = None,
           *, plan_problem: str = "", decoding: DecodeRecord | None = None,
           replay: Mapping[str, Any] | None = None, replay_problem: str = "") -> str:
    """Return the report page of ``graph``, with its plan and its images (``{image name: PNG or JPEG
    bytes}``, matched to the instruction images by name) when given, and the 3D replay of a simulated
    run (``replay``: :func:`atsg.report.replay.replay_data`'s) when there is one.

    A plan with no step is left out with a note, and so is one that could not be read (``plan_problem``
    says why); images of no known name are left out. With ``decoding`` (the run's ``decode.json``), a
    tab lists the candidates decoding refused or took below their threshold, per image, with its reasons.
    A simulated run that cannot be replayed gets its tab with ``replay_problem`` in it; with neither, the
    page has no 3D tab (and no three.js).
    """
    view = plan_view(plan, frozenset(u.id for u in graph.units)) if plan is not None else None
    if plan is not None and view is None and not plan_problem:
        plan_problem = "plan.json holds no timeline this report can read."
    by_name = {im.name: im.image for im in graph.images}
    pictures = {by_name[k]: picture(v) for k, v in (images or {}).items() if k in by_name}
    lay = layout(graph) if len(graph.nodes) <= DRAW_LIMIT else None
    drawing = draw(graph, lay) if lay is not None else None
    graph_svg = drawing.svg if drawing is not None else (
        f'<p class="muted big" id="not-drawn">{len(graph.nodes):,} nodes: over {DRAW_LIMIT:,}, the graph is not '
        'drawn. The tables, images and plan below are complete.</p>')
    fixes = len(graph.corrections)
    tabs = [("images", f"Images <small>{len(graph.images)}</small>"), ("plan", "Plan" if view else "Plan \u2014"),
            *([("replay", "3D replay")] if replay is not None or replay_problem else []),
            ("tables", "Tables II &amp; III"),
            ("warnings", f"Warnings <small>{len(graph.warnings)}</small> \u00b7 corrections <small>{fixes}</small>")]
    if decoding is not None:
        tabs.append(("decoding", f"Decoding <small>{len(decoding.notes)}</small>"))
    nav = "".join(f'<button class="tabb" data-tab="{k}" id="tabb-{k}">{label}</button>' for k, label in tabs)
    pics = "".join(f'<script type="text/plain" id="img-{i}">{p.uri}</script>' for i, p in sorted(pictures.items()))
    data = _script_json(_data(graph, lay, view, pictures))
    decoded = ("" if decoding is None else
               f'<div class="tab" id="tab-decoding"><div class="decoding">{decoding_tab(decoding)}</div></div>')
    return (
        '<!doctype html><html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f'<title>ATSG report \u00b7 {escape(graph.product)}</title><style>{_asset("report.css")}</style></head>'
        f'<body class="{"" if pictures or _boxes(graph) else "nopics"}">{_header(graph)}'
        f'<div id="app"><section id="graph-pane">{_toolbar(graph)}'
        f'<div id="graph-wrap">{graph_svg}<div id="tip"></div></div></section>'
        '<aside id="panel"><div id="panel-body"></div></aside></div>'
        f'<section id="dock"><nav class="tabs">{nav}'
        '<button id="dock-toggle" title="Fold the panel">\u25be</button></nav>'
        '<div class="tab" id="tab-images"><div class="marks"><span class="mk new">new part</span>'
        '<span class="mk present">assembly present</span><span class="mk held">already held (part info)</span>'
        '<span class="mk regrouped">regrouped</span><span class="mk removed">removed (count)</span>'
        '<span class="mk dropped">dropped</span><span class="mk added">added, not drawn</span></div>'
        '<div id="strip"></div></div>'
        f'<div class="tab" id="tab-plan">{_plan_tab(view, plan_problem)}</div>'
        f'<div class="tab" id="tab-replay">{_replay_tab(replay, replay_problem)}</div>'
        f'<div class="tab" id="tab-tables"><div class="tables">{table_ii(graph)}{table_iii(graph)}</div></div>'
        f'<div class="tab" id="tab-warnings"><div class="cols"><div><h3>Warnings</h3>{warnings(graph)}</div>'
        f'<div><h3>Corrections</h3>{corrections(graph)}</div></div></div>{decoded}</section>'
        f'<script type="application/json" id="atsg-data">{data}</script>'
        f'<script type="application/json" id="atsg-bands">{_script_json(drawing.bands if drawing else {})}</script>'
        f'<script type="application/json" id="atsg-plan">{_script_json(_plan_data(view))}</script>'
        f'{pics}'
        f'<template id="icons"><i data-icon="play">{ICONS["play"]}</i>'
        f'<i data-icon="pause">{ICONS["pause"]}</i></template>'
        f'<script>/*! svg-pan-zoom 3.6.2, BSD-2-Clause:\n{_asset("vendor/svg-pan-zoom.LICENSE")}*/\n'
        f'{_asset("vendor/svg-pan-zoom.min.js")}</script><script>{_asset("report.js")}</script>'
        f'{_replay_scripts(replay)}</body></html>\n'
    )
