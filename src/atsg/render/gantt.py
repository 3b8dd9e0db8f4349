"""The Gantt chart of a robot plan (``gantt.png``): one lane per arm, one colour per tool, critical path marked.

Each task is one bar from pick to release in its tool's colour; a hatched bar in the same colour is an arm
holding the main assembly (``holding: arm``); grey bars are tool changes. The tasks of the ATSG's critical
path (its longest chain of work, the bound no number of arms can beat) have a thick red outline. Drawn
with matplotlib's object API on an Agg canvas, so nothing global (pyplot, a display) is touched.
"""

from __future__ import annotations

import io

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ..plan.cell import seconds
from ..plan.timeline import Kind, Plan

LABEL_LIMIT = 80  # above this many tasks, bars are not labelled with their unit
CRITICAL = "#d62728"
CHANGE = "#9e9e9e"
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")


def gantt(plan: Plan, *, dpi: int = 110) -> bytes:
    """Return the PNG bytes of ``plan``'s Gantt chart."""
    tools = sorted({p.tool for lane in plan.lanes for p in lane.primitives} | {lane.start_tool for lane in plan.lanes})
    colour = {t: PALETTE[i % len(PALETTE)] for i, t in enumerate(tools)}
    critical = set(plan.critical)
    lanes = plan.lanes
    tasks = sum(1 for lane in lanes for p in lane.primitives if p.kind is Kind.PICK)
    label = tasks <= LABEL_LIMIT
    edge = 0.5 if label else 0.0  # white gaps between bars would hide thousands of thin ones

    fig = Figure(figsize=(12, 1.6 + 0.9 * len(lanes)), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for row, lane in enumerate(reversed(lanes)):
        y = row * 10 + 1.5
        bars: dict[tuple[str, str], list[tuple[float, float]]] = {}
        marked: list[tuple[float, float]] = []
        start: dict[str, float] = {}
        for p in lane.primitives:
            s, e = seconds(p.start), seconds(p.end)
            if p.kind is Kind.PICK:
                start[p.unit] = s
            elif p.kind is Kind.RELEASE:
                s0 = start.pop(p.unit, s)
                bars.setdefault((p.tool, "work"), []).append((s0, e - s0))
                if p.unit in critical:
                    marked.append((s0, e - s0))
                if label:
                    ax.text((s0 + e) / 2, y + 3.5, p.unit, ha="center", va="center", fontsize=7, clip_on=True)
            elif p.kind is Kind.HOLD:
                bars.setdefault((p.tool, "hold"), []).append((s, e - s))
            elif p.kind is Kind.CHANGE_TOOL:
                bars.setdefault((p.tool, "change"), []).append((s, e - s))
        for (tool, what), spans in bars.items():
            if what == "work":
                ax.broken_barh(spans, (y, 7), facecolors=colour[tool], edgecolor="white", linewidth=edge)
            elif what == "hold":
                ax.broken_barh(spans, (y, 7), facecolors=colour[tool], alpha=0.35, hatch="///",
                               edgecolor=colour[tool], linewidth=edge)
            else:
                ax.broken_barh(spans, (y + 1.5, 4), facecolors=CHANGE, hatch="xx", edgecolor="white", linewidth=edge)
        if marked:
            ax.broken_barh(marked, (y, 7), facecolors="none", edgecolor=CRITICAL, linewidth=2.0 if label else 0.6)
    ax.set_yticks([row * 10 + 5 for row in range(len(lanes))], [lane.arm for lane in reversed(lanes)])
    ax.set_ylim(0, 10 * max(1, len(lanes)))
    m = plan.metrics
    end = max(seconds(m.makespan), 1e-3)
    ax.set_xlim(0, end * 1.01)
    ax.axvline(seconds(m.lower_bound), color=CRITICAL, linestyle=":", linewidth=1)
    ax.set_xlabel("time (s)")
    ax.grid(axis="x", alpha=0.3)
    changes = ", ".join(f"{lane.arm} {n}" for lane, n in zip(lanes, m.tool_changes, strict=True))
    ax.set_title(f"{plan.product} on {plan.cell} ({plan.holding.value}), {plan.scheduler}: makespan "
                 f"{seconds(m.makespan):g} s, lower bound {seconds(m.lower_bound):g} s (x{m.ratio:.3f}); "
                 f"tool changes: {changes}", fontsize=9)
    handles = [Patch(facecolor=colour[t], label=t) for t in tools]
    handles.append(Patch(facecolor=CHANGE, hatch="xx", edgecolor="white", label="tool change"))
    if any(p.kind is Kind.HOLD for lane in lanes for p in lane.primitives):
        handles.append(Patch(facecolor="white", hatch="///", edgecolor="black", label="holding"))
    handles.append(Patch(facecolor="none", edgecolor=CRITICAL, linewidth=2, label="critical path"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.18 - 0.05 / max(1, len(lanes))),
              ncol=min(len(handles), 8), fontsize=8, frameon=False)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
