"""The manual's images as the report shows them: each detection with what the ATSG made of it.

Every detection gets a ``mark`` (how it is drawn) and the node a click on it selects:

    new        a new part instance that the ATSG joined (its lone object node)
    present    the main part of an assembly already built (the assembly's node in this image)
    held       a part the assembly already holds: Table III's "Part information / Remove"
    removed    a part the count check removed (Table III's "Total number / Remove")
    regrouped  a part drawn late, whose unit moved to an earlier image
    dropped    a stray part that never joined anything
    unused     a new part that no unit uses (a waiting lone part)

Parts the ATSG added without a detection (count-added, and the child parts an assembly inherits
without their being drawn) have no box; they are listed per image as ``added``.
"""

from __future__ import annotations

import bisect
import struct
from dataclasses import dataclass
from typing import Any

from ..model import Atsg, CorrectionKind, Fate, NodeKind, UnitOrigin

INHERITED_SHOWN = 12


@dataclass(frozen=True, slots=True)
class Picture:
    """An image file's pixels as a data URI, with its size (``0, 0`` when the format is not known)."""

    uri: str
    width: int
    height: int


def picture(data: bytes) -> Picture:
    """Return ``data`` (PNG, JPEG, GIF or WebP bytes) as a data URI with its pixel size."""
    import base64

    kind, width, height = "png", 0, 0
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 24:
        width, height = struct.unpack(">II", data[16:24])
    elif data[:2] == b"\xff\xd8":
        kind = "jpeg"
        width, height = _jpeg_size(data)
    elif data[:4] == b"GIF8" and len(data) >= 10:
        kind = "gif"
        width, height = struct.unpack("<HH", data[6:10])
    elif data[:4] == b"RIFF" and data[8:12] == b"WEBP":
        kind = "webp"
    return Picture(f"data:image/{kind};base64,{base64.b64encode(data).decode('ascii')}", width, height)


def _jpeg_size(data: bytes) -> tuple[int, int]:
    """Return a JPEG's size from its first start-of-frame segment, or ``(0, 0)``."""
    i = 2
    while i + 9 < len(data):
        if data[i] != 0xFF:
            return 0, 0
        marker = data[i + 1]
        length = struct.unpack(">H", data[i + 2:i + 4])[0]
        if marker in (0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF):
            height, width = struct.unpack(">HH", data[i + 5:i + 9])
            return width, height
        i += 2 + length
    return 0, 0


class _Assemblies:
    """Finds the node that stands for an assembly (by its root instance) as a given image shows it."""

    def __init__(self, graph: Atsg) -> None:
        self.first: dict[tuple[int, int], str] = {}  # (image, root) -> its input node in that image's first unit
        self.outputs: dict[int, list[tuple[int, str]]] = {}  # root -> (image, output) of its chain, in order
        for u in graph.units:
            self.first.setdefault((u.image, u.main_root), u.main_input)
            self.first.setdefault((u.image, u.part_root), u.part_input)
            self.outputs.setdefault(u.main_root, []).append((u.image, u.output))

    def node(self, root: int, image: int) -> str | None:
        """Return the assembly's input node in ``image``, else its last output before ``image``."""
        found = self.first.get((image, root))
        if found is not None:
            return found
        chain = self.outputs.get(root, [])
        k = bisect.bisect_left(chain, (image, ""))
        return chain[k - 1][1] if k > 0 else None


def manual_view(graph: Atsg) -> list[dict[str, Any]]:
    """Return, per instruction image, its detections with their mark and node, and the parts added unseen."""
    lone = {n.instance: n.id for n in graph.nodes if n.kind is NodeKind.OBJECT and n.instance is not None}
    fixes = {c.instance: c for c in graph.corrections}
    origin = {s.id: s.origin for s in graph.instances}
    assemblies = _Assemblies(graph)
    units_of: dict[int, list[str]] = {}
    for u in graph.units:
        units_of.setdefault(u.image, []).append(u.id)
    rows = {r.image: r for r in graph.stats.images}
    out: list[dict[str, Any]] = []
    for im in graph.images:
        dets: list[dict[str, Any]] = []
        for d in im.detections:
            fix = fixes.get(d.instance) if d.fate is Fate.NEW else None
            node: str | None
            note = ""  # the page words the usual marks itself; only a correction brings its own reason
            if d.fate is Fate.NEW:
                node = lone.get(d.instance)
                if fix is not None and fix.kind is CorrectionKind.REMOVED:
                    mark, note = "removed", fix.reason
                elif fix is not None and fix.kind is CorrectionKind.DROPPED:
                    mark, note = "dropped", fix.reason
                elif (fix is not None and fix.kind is CorrectionKind.REGROUPED) or \
                        origin.get(d.instance) is UnitOrigin.REGROUPED:
                    mark, note = "regrouped", fix.reason if fix is not None else ""
                else:
                    mark = "new" if node is not None else "unused"
            else:
                node = assemblies.node(d.instance, im.image) or lone.get(d.instance)
                mark = "present" if d.fate is Fate.PRESENT else "held"
            dets.append({"pos": d.position, "label": d.label, "score": d.score,
                         "box": None if d.box is None else list(d.box), "fate": d.fate.value,
                         "mark": mark, "node": node, **({"note": note} if note else {})})
        added = [{"type": c.type, "node": lone.get(c.instance), "why": c.reason}
                 for c in graph.corrections if c.kind is CorrectionKind.ADDED and c.image == im.image]
        row = rows.get(im.image)
        held = row.added_parts if row is not None else ()
        # the first few types by number: an assembly late in a long manual inherits hundreds of types
        top = sorted(held, key=lambda tc: (-tc[1], tc[0]))[:INHERITED_SHOWN]
        out.append({"image": im.image, "name": im.name, "below": im.below_min_score, "dets": dets,
                    "added": added, "inherited": dict(top), "inherited_more": sum(c for _, c in held)
                    - sum(c for _, c in top), "units": units_of.get(im.image, [])})
    return out
