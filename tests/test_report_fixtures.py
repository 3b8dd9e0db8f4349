"""What the report's tests share: a generated manual of any size, its pictures, and a plan.json.

The plan fixture follows ``atsg-plan/1`` as ``atsg.plan.plan_json`` writes it (per arm a ``timeline`` of
primitives with kind, start, end, unit, tool, part, target), made here by hand so the report's tests do
not depend on a scheduler.
"""

from __future__ import annotations

import random
import struct
import zlib
from functools import cache
from typing import Any

import atsg
from atsg.catalog import Catalog, parse_catalog
from atsg.model import Atsg, Detection, Image, Manual
from atsg.plan import Plan, plan_json

PIC_W, PIC_H = 480, 360


def synthetic(images: int, *, boxes: bool = True) -> tuple[Catalog, Manual]:
    """Return a catalog and a manual of ``images`` steps: a frame that gets one panel and two screws per
    image; every tenth image builds a leg (leg + two screws) that the next image joins onto the frame,
    so the graph has cross-image inputs. Boxes are laid out deterministically."""
    rnd = random.Random(images)
    parts: dict[str, Any] = {"frame": {"role": "body", "rank": 100000, "count": 1, "hand": "gripper"},
                             "screw": {"role": "fastener", "rank": 1, "count": 1, "hand": "wrench"}}
    steps: list[list[str]] = []
    screws = 0
    leg: str | None = None
    for i in range(1, images + 1):
        if i % 10 == 0 and i < images:
            leg = f"leg_{i}"
            parts[leg] = {"role": "body", "rank": 60000 + i, "count": 1, "hand": "gripper"}
            steps.append([leg, "screw", "screw"])
        else:
            panel = f"panel_{i}"
            parts[panel] = {"role": "body", "rank": 50000 - i, "count": 1, "hand": "gripper"}
            steps.append(["frame", *([leg] if leg else []), panel, "screw", "screw"])
            leg = None
        screws += 2
    parts["screw"]["count"] = screws
    catalog = parse_catalog({"product": f"synthetic-{images}", "parts": parts, "actions": [
        {"main": "*", "part": "*", "motion": "place"}, {"main": "*", "part": "screw", "motion": "screw"}]})

    def box(k: int, n: int) -> tuple[float, float, float, float] | None:
        if not boxes:
            return None
        w = PIC_W / n
        x = k * w + rnd.uniform(4, 12)
        y = rnd.uniform(20, PIC_H / 2)
        return (round(x, 1), round(y, 1), round(x + w - 18, 1), round(y + rnd.uniform(60, PIC_H / 2 - 10), 1))

    manual = Manual(tuple(Image(f"step-{i + 1}", tuple(Detection(lab, 0.9, box(k, len(labels)))
                                                         for k, lab in enumerate(labels)))
                          for i, labels in enumerate(steps)))
    return catalog, manual


@cache
def synthetic_graph(images: int) -> Atsg:
    catalog, manual = synthetic(images)
    return atsg.build(catalog, manual)


def png(width: int, height: int, boxes: list[tuple[float, float, float, float]], noise: int = 0) -> bytes:
    """Return a greyscale PNG: white, with the outlines of ``boxes`` in black, and ``noise`` rows of
    random pixels at the bottom (incompressible, to give the file a realistic weight)."""
    rows = [bytearray(b"\xff" * width) for _ in range(height)]
    for x1, y1, x2, y2 in boxes:
        a, b = max(0, int(x1)), min(width - 1, int(x2))
        c, d = max(0, int(y1)), min(height - 1, int(y2))
        for y in (c, c + 1, d - 1, d):
            rows[y][a:b] = b"\x00" * (b - a)
        for y in range(c, d):
            rows[y][a] = rows[y][a + 1] = rows[y][b - 1] = rows[y][b] = 0
    rnd = random.Random(width * height + len(boxes))
    for y in range(max(0, height - noise), height):
        rows[y] = bytearray(rnd.randbytes(width))
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def pictures(graph: Atsg, noise: int = 0) -> dict[str, bytes]:
    """Return a PNG per instruction image of ``graph``, with its detections' boxes drawn."""
    return {im.name: png(PIC_W, PIC_H, [d.box for d in im.detections if d.box is not None], noise)
            for im in graph.images}


def plan_fixture(graph: Atsg) -> dict[str, Any]:
    """Return a two-arm plan.json (schema atsg-plan/1) of ``graph``: the units in order, gripper work on
    the left arm and wrench work on the right, each unit as pick, move, motion, release."""
    lanes: dict[str, list[dict[str, Any]]] = {"left": [], "right": []}
    tools = {"left": "gripper", "right": "wrench"}
    t = 0.0
    for u in graph.units:
        arm = "left" if u.hand == "gripper" else "right"
        if tools[arm] != u.hand:
            lanes[arm].append({"kind": "change_tool", "start": t, "end": t + 5.0, "unit": u.id, "tool": u.hand})
            tools[arm] = u.hand
            t += 5.0
        for kind, d in (("pick", 1.5), ("move", 2.0), ("motion", 3.0), ("release", 1.0)):
            step: dict[str, Any] = {"kind": kind, "start": t, "end": t + d, "unit": u.id, "tool": u.hand,
                                    "part": u.part, "target": u.main, "target_node": u.main_input}
            if kind == "motion":
                step["motion"] = u.motion
            lanes[arm].append(step)
            t += d
    return {"schema": "atsg-plan/1", "product": graph.product, "cell": "dual-arm", "holding": "fixture",
            "scheduler": "fixture", "metrics": {"makespan": t, "lower_bound": t, "critical_path": t, "total_work": t,
                                                "ratio": 1.0, "bound": t, "gap": 0.0, "optimal": None,
                                                "solve_time": 0.0, "status": "",
                                                "tool_changes": {"left": 0, "right": 0},
                                                "idle": {"left": 0.0, "right": 0.0}},
            "critical_path": [u.id for u in graph.units],
            "arms": [{"arm": a, "start_tool": tools[a], "timeline": steps} for a, steps in lanes.items()]}


def fixture_plan(graph: Atsg) -> Plan:
    """Return :func:`plan_fixture` as the planner's reader reads it."""
    return plan_json.load(plan_fixture(graph))


def test_the_synthetic_manual_builds_one_consistent_product() -> None:
    graph = synthetic_graph(30)
    assert graph.consistent, graph.warnings
    assert len(graph.images) == 30
    assert any(u.part.startswith("leg_") for u in graph.units)  # an assembly joined from another image


def test_png_has_the_size_it_says() -> None:
    data = png(40, 30, [(2, 2, 20, 20)])
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert struct.unpack(">II", data[16:24]) == (40, 30)
