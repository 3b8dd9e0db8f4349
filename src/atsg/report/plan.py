"""Reading a ``plan.json`` for the report, defensively: the one place that knows its shape.

The planner writes, per arm, a timeline of primitives with ``start``, ``end``, ``part``, ``target``
and ``tool``. This module accepts the shapes that description allows (arms as a mapping or a list,
timelines under a few names, a flat list of steps naming their arm, ``duration`` instead of ``end``)
and returns :class:`PlanView`, or ``None`` when nothing usable is there: a report must never fail
because the planner's format moved on. Steps link to ATSG units through a ``unit`` (or ``task``) field.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

_LISTS = ("timeline", "primitives", "steps", "schedule", "tasks", "actions", "items")
_START = ("start", "t0", "begin", "from")
_END = ("end", "t1", "finish", "to")
_KIND = ("primitive", "kind", "action", "type", "op", "name")
_UNIT = ("unit", "unit_id", "task", "task_id")
_SUMMARY = ("summary", "metrics", "stats", "result")


@dataclass(frozen=True, slots=True)
class Step:
    start: float
    end: float
    kind: str  # the primitive: pick, move, motion, change_tool, ...
    label: str  # what to print on its bar: the motion's own name for a motion primitive
    part: str
    target: str
    tool: str
    unit: str | None


@dataclass(frozen=True, slots=True)
class Lane:
    arm: str
    steps: tuple[Step, ...]


@dataclass(frozen=True, slots=True)
class PlanView:
    """A plan as the report shows it: one lane per arm, its makespan, and the figures it reports."""

    lanes: tuple[Lane, ...]
    makespan: float
    summary: tuple[tuple[str, str], ...]
    tools: tuple[str, ...]
    skipped: int  # steps that could not be read


def _num(v: Any) -> float | None:
    if isinstance(v, bool) or not isinstance(v, int | float):
        return None
    return float(v)


def _first(d: dict[str, Any], keys: tuple[str, ...]) -> Any:
    for k in keys:
        if k in d and d[k] is not None:
            return d[k]
    return None


def _text(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, dict):
        v = _first(v, ("name", "type", "id"))
    return "" if v is None or isinstance(v, dict | list) else str(v)


def _unit(v: Any, units: frozenset[str]) -> str | None:
    if isinstance(v, dict):
        v = _first(v, ("id", "unit"))
    if isinstance(v, bool) or v is None:
        return None
    s = str(v)
    if s in units:
        return s
    m = re.fullmatch(r"[A-Za-z_-]*(\d+)", s)
    if m is not None and f"u{int(m.group(1))}" in units:
        return f"u{int(m.group(1))}"
    return None


def _step(raw: Any, units: frozenset[str]) -> Step | None:
    if not isinstance(raw, dict):
        return None
    start = _num(_first(raw, _START))
    end = _num(_first(raw, _END))
    if end is None and start is not None:
        d = _num(raw.get("duration"))
        end = None if d is None else start + d
    if start is None or end is None or end < start:
        return None
    kind = _text(_first(raw, _KIND)) or "step"
    label = _text(raw.get("motion")) if kind == "motion" else ""
    return Step(start, end, kind, label or kind, _text(raw.get("part")),
                _text(raw.get("target")), _text(_first(raw, ("tool", "hand"))), _unit(_first(raw, _UNIT), units))


def _steps_of(value: Any) -> list[Any] | None:
    if isinstance(value, list):
        return value
    if isinstance(value, dict):
        for k in _LISTS:
            if isinstance(value.get(k), list):
                return list(value[k])
    return None


def _raw_lanes(data: dict[str, Any]) -> list[tuple[str, list[Any]]]:
    """Return ``(arm, raw steps)`` pairs from any of the accepted shapes."""
    for key in ("arms", "timelines", "lanes"):
        arms = data.get(key)
        if isinstance(arms, dict):
            found = [(str(name), s) for name, v in arms.items() if (s := _steps_of(v)) is not None]
            if found:
                return found
        if isinstance(arms, list) and arms and all(isinstance(a, dict) for a in arms):
            found = []
            for i, a in enumerate(arms):
                s = _steps_of(a)
                if s is not None:
                    found.append((_text(_first(a, ("name", "arm", "id"))) or f"arm {i + 1}", s))
            if found:
                return found
    flat = _steps_of(data)
    if flat is not None:
        grouped: dict[str, list[Any]] = {}
        for s in flat:
            arm = _text(s.get("arm")) if isinstance(s, dict) else ""
            grouped.setdefault(arm or "arm", []).append(s)
        return list(grouped.items())
    return []


def _scalar(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _summary(data: dict[str, Any]) -> tuple[tuple[str, str], ...]:
    out: list[tuple[str, str]] = []
    sources = [data] + [data[k] for k in _SUMMARY if isinstance(data.get(k), dict)]
    for src in sources:
        for k, v in src.items():
            if isinstance(v, dict) and src is not data:  # per arm figures: {"left": 1, "right": 2}
                flat = [f"{a} {_scalar(x)}" for a, x in v.items() if not isinstance(x, dict | list)]
                if flat:
                    out.append((str(k), ", ".join(flat)))
            elif k != "schema" and v is not None and v != "" and not isinstance(v, dict | list):
                out.append((str(k), _scalar(v)))
    return tuple(out[:24])


def read_plan(data: Any, units: frozenset[str]) -> PlanView | None:
    """Return the report's view of a parsed ``plan.json``, or ``None`` if it holds no readable timeline."""
    if not isinstance(data, dict):
        return None
    lanes: list[Lane] = []
    skipped = 0
    for arm, raw in _raw_lanes(data):
        steps = [s for r in raw if (s := _step(r, units)) is not None]
        skipped += len(raw) - len(steps)
        steps.sort(key=lambda s: (s.start, s.end))
        lanes.append(Lane(arm, tuple(steps)))
    if not any(lane.steps for lane in lanes):
        return None
    makespan = max(s.end for lane in lanes for s in lane.steps)
    declared = _num(data.get("makespan"))
    if declared is not None and declared > makespan:
        makespan = declared
    tools = tuple(sorted({s.tool for lane in lanes for s in lane.steps if s.tool}))
    return PlanView(tuple(lanes), makespan, _summary(data), tools, skipped)
