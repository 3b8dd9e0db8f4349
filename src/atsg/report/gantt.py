"""The plan's Gantt chart as SVG: one lane per arm, one bar per primitive, coloured by tool.

The time axis spans ``WIDTH`` user units whatever the makespan; the page scales the chart to its
width. Bars carry ``data-u`` (their unit) so a click selects the unit's motion node, and the cursor
line ``#cursor`` is what the page's time slider moves.
"""

from __future__ import annotations

import math
from html import escape

from .plan import PlanView, Step

LEFT = 96.0  # room for the arm names
WIDTH = 1400.0
LANE, GAP, AXIS = 34.0, 10.0, 26.0
PALETTE = ("#2b8a3e", "#e8590c", "#6741d9", "#1971c2", "#c2255c", "#0c8599", "#f08c00", "#5c940d")
NO_TOOL = "#868e96"
CHANGE = "#343a40"
_AUX = ("pick", "move", "approach", "release", "retreat", "wait", "idle", "transfer", "hold")


def tool_colours(plan: PlanView) -> dict[str, str]:
    """Return the colour of each tool of ``plan`` (stable: by sorted tool name)."""
    return {t: PALETTE[i % len(PALETTE)] for i, t in enumerate(plan.tools)}


def _nice_step(span: float, ticks: int = 8) -> float:
    raw = span / ticks if span > 0 else 1.0
    mag = 10.0 ** math.floor(math.log10(raw))
    return float(next(m * mag for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * mag >= raw))


def _fmt(v: float) -> str:
    return f"{v:.0f}" if abs(v - round(v)) < 1e-9 else f"{v:.1f}"


def _bar(step: Step, lane: int, index: int, x: float, y: float, w: float, colours: dict[str, str]) -> str:
    kind = step.kind.lower()
    if "change" in kind:
        fill, cls = CHANGE, "g chg"
    else:
        fill = colours.get(step.tool, NO_TOOL)
        cls = "g aux" if any(a in kind for a in _AUX) else "g"
    unit = f' data-u="{escape(step.unit)}"' if step.unit else ""
    out = (f'<rect class="{cls}" x="{x:.2f}" y="{y:.1f}" width="{max(w, 0.6):.2f}" height="{LANE:.0f}" '
           f'fill="{fill}" data-l="{lane}" data-i="{index}"{unit}/>')
    if w >= 44:
        text = step.label
        label = text if len(text) * 6.4 < w - 6 else text[: max(1, int((w - 6) / 6.4) - 1)] + "\u2026"
        out += f'<text class="gl" x="{x + w / 2:.1f}" y="{y + LANE / 2:.1f}">{escape(label)}</text>'
    return out


def draw_gantt(plan: PlanView) -> str:
    """Return the ``<svg>`` of ``plan``'s Gantt chart (attributes in single quotes)."""
    colours = tool_colours(plan)
    height = AXIS + len(plan.lanes) * (LANE + GAP)
    scale = WIDTH / plan.makespan if plan.makespan > 0 else 1.0
    out = [f'<svg id="gantt" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {LEFT + WIDTH + 12:.0f} '
           f'{height:.0f}" data-left="{LEFT:.0f}" data-scale="{scale:.6g}" preserveAspectRatio="xMinYMin meet">']
    step = _nice_step(plan.makespan)
    t = 0.0
    while t <= plan.makespan + 1e-9:
        x = LEFT + t * scale
        out.append(f'<line class="tick" x1="{x:.1f}" y1="{AXIS - 6:.0f}" x2="{x:.1f}" y2="{height:.0f}"/>'
                   f'<text class="tl" x="{x:.1f}" y="{AXIS - 10:.0f}">{_fmt(t)}</text>')
        t += step
    for i, lane in enumerate(plan.lanes):
        y = AXIS + i * (LANE + GAP)
        out.append(f'<rect class="lane" x="{LEFT:.0f}" y="{y:.0f}" width="{WIDTH:.0f}" height="{LANE:.0f}"/>'
                   f'<text class="an" x="{LEFT - 10:.0f}" y="{y + LANE / 2:.0f}">{escape(lane.arm)}</text>')
        out.extend(_bar(s, i, j, LEFT + s.start * scale, y, (s.end - s.start) * scale, colours)
                   for j, s in enumerate(lane.steps))
    out.append(f'<line id="cursor" x1="{LEFT:.0f}" y1="{AXIS - 6:.0f}" x2="{LEFT:.0f}" y2="{height:.0f}"/></svg>')
    return "".join(out).replace('"', "'")  # it travels inside a JSON string; escape() made values quote-free
