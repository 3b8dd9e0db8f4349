"""A catalog proposed from what was read: hardware and tools from the inventory, bodies from the steps.

- each inventory item with an article is type ``a<article>`` (``h<k>`` without one), role fastener,
  its printed count, and its template: the drawing with its labels cut away;
- an item supplied once (:attr:`.model.Item.tool`) goes under ``tools`` with its article, not among
  the parts;
- body parts (:mod:`.bodies`) are ``part-1``, ``part-2``, ... in the order the steps first draw them,
  with their copies in that step as the count (or the step's callout count without article);
- each template states its resolution: a body's is the page's, cut from a step at the size steps draw
  it; a fastener's is :data:`INVENTORY_ZOOM` times the page's, because the inventory draws hardware 3 to
  10 times larger than the steps do (the three real manuals, and the generated ones: 3.0-11x), and
  the template detector looks for a template at 0.5 to 2 times the size its resolution says, so a
  fastener is looked for at 2.75 to 11 times smaller than the inventory draws it;
- rank by role and drawn size (every body above every fastener; larger drawings rank higher), hand by
  role (``gripper`` for bodies, ``driver`` for fasteners: we do not tell a screw from a dowel), and
  default actions: a fastener is screwed, a body placed.

Every field that was not read from the print is listed in ``guessed`` (``parts.NAME.KEY``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .bodies import Body
from .glyphs import Grey
from .model import ManualText

FASTENER_HAND = "driver"
BODY_HAND = "gripper"
FASTENER_MOTION = "screw"
BODY_MOTION = "place"
INVENTORY_ZOOM = 5.5  # how much larger the inventory draws hardware than the steps (3-10x: the middle)


@dataclass(frozen=True, slots=True, eq=False)
class Proposal:
    """The proposed catalog as a plain mapping (as YAML holds it), the fields guessed, the template
    crops by file name (relative to the catalog), and what a person should know (one line each);
    ``template_dpi``: the resolution each template states (see the module); ``first_steps``: the
    printed step that first draws each proposed body part."""

    catalog: dict[str, object]
    guessed: tuple[str, ...]
    templates: dict[str, npt.NDArray[np.uint8]]
    notes: tuple[str, ...]
    unread_counts: tuple[str, ...]
    template_dpi: dict[str, float] = field(default_factory=dict)
    first_steps: dict[str, int] = field(default_factory=dict)


def _crop(grey: Grey, box: tuple[float, float, float, float], cut: Sequence[tuple[float, float, float, float]],
          pad: int) -> npt.NDArray[np.uint8]:
    page = grey.copy()
    for x1, y1, x2, y2 in cut:
        page[max(0, int(y1) - 2):int(y2) + 3, max(0, int(x1) - 2):int(x2) + 3] = 255
    x1, y1, x2, y2 = (int(v) for v in box)
    h, w = page.shape
    return page[max(0, y1 - pad):min(h, y2 + pad + 1), max(0, x1 - pad):min(w, x2 + pad + 1)].copy()


def propose(read: ManualText, greys: Sequence[Grey], bodies: Sequence[Body], product: str) -> Proposal:
    """Return the catalog proposed for a manual (see the module)."""
    pad = max(2, round(read.dpi / 50))
    parts: dict[str, dict[str, object]] = {}
    tools: list[dict[str, object]] = []
    guessed: list[str] = []
    unread: list[str] = []
    templates: dict[str, npt.NDArray[np.uint8]] = {}
    notes: list[str] = []
    hardware = [it for it in read.items if not it.tool]
    # Larger hardware ranks higher among the fasteners (the paper orders types by role, then size).
    by_size = sorted(hardware, key=lambda it: (it.box[2] - it.box[0]) * (it.box[3] - it.box[1]))
    rank_of = {id(it): k + 1 for k, it in enumerate(by_size)}
    unnamed = 0
    for it in read.items:
        if it.article is not None:
            name = f"a{it.article}"
        else:
            unnamed += 1
            name = f"h{unnamed}"
        if name in parts or any(t["name"] == name for t in tools):
            notes.append(f"{name}: printed twice in the inventory; the first is kept")
            continue
        others = [b for other in read.items if other is not it for b in other.labels]
        crop = _crop(greys[it.page - 1], it.box, (*it.labels, *others), pad)
        if it.tool:
            tool: dict[str, object] = {"name": name, "count": it.count or 1}
            if it.article is not None:
                tool["article"] = it.article
            tools.append(tool)
            templates[f"templates/{name}.png"] = crop
            continue
        entry: dict[str, object] = {"role": "fastener", "rank": rank_of[id(it)], "count": it.count or 1,
                                    "hand": FASTENER_HAND, "templates": [f"templates/{name}.png"]}
        if it.article is not None:
            entry["article"] = it.article
        parts[name] = entry
        templates[f"templates/{name}.png"] = crop
        guessed.append(f"parts.{name}.hand")
        if it.count is None:
            guessed.append(f"parts.{name}.count")
            unread.append(name)
    base = len(hardware) + 1
    by_area = sorted(range(len(bodies)), key=lambda i: -_area(bodies[i]))
    body_rank = {i: base + len(bodies) - k for k, i in enumerate(by_area)}
    for i, b in enumerate(bodies):
        name = f"part-{i + 1}"
        parts[name] = {"role": "body", "rank": body_rank[i], "count": b.count, "hand": BODY_HAND,
                       "templates": [f"templates/{name}.png"]}
        templates[f"templates/{name}.png"] = b.crop
        guessed.extend(f"parts.{name}.{key}" for key in ("role", "rank", "count"))
        counted = "" if b.count == len(b.boxes) else f" (count {b.count}: the step's callout without article)"
        notes.append(f"{name}: first drawn in step {b.first_step} (page {b.page}), {len(b.boxes)} there{counted}")
    actions: list[dict[str, str]] = [{"main": "*", "part": n, "motion": FASTENER_MOTION}
                                     for n, e in parts.items() if e["role"] == "fastener"]
    actions.append({"main": "*", "part": "*", "motion": BODY_MOTION})
    catalog: dict[str, object] = {"product": product, "parts": parts, "actions": actions}
    if tools:
        catalog["tools"] = tools
    if guessed:
        catalog["guessed"] = guessed
    zoomed = {f"templates/{n}.png" for n, e in parts.items() if e["role"] == "fastener"}
    dpis = {name: read.dpi * (INVENTORY_ZOOM if name in zoomed else 1.0) for name in templates}
    firsts = {f"part-{i + 1}": b.first_step for i, b in enumerate(bodies)}
    return Proposal(catalog, tuple(guessed), templates, tuple(notes), tuple(unread), dpis, firsts)


def _area(b: Body) -> float:
    x1, y1, x2, y2 = b.boxes[0]
    return (x2 - x1) * (y2 - y1)
