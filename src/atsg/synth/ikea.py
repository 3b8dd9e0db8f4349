"""The ``ikea`` layout: a manual drawn the way flat-pack furniture manuals are (``atsg synth --layout ikea``).

A cover; pictogram pages (do not assemble alone, call us, tools needed), laid out one of three ways;
an inventory of the hardware only (bodies first appear in the steps), each item drawn once, larger than
the steps draw it, with its count ("4x") and a 6-digit article number (some tiny or turned); then the
steps, one or two to a page with only white space between them (no frames, no gutters to rely on), each
with its bold number, its "2x" mark when it is repeated, callouts (zoom circles or framed boxes with the
count the step uses and the article) and now and then a do/don't inset. Every number is pixels only; some
manuals (by seed, or ``text_layer``) also carry an invisible text layer, with a decoy outside the page box.

:func:`synthesize_ikea` is pure, like :func:`atsg.synth.manual.synthesize`, and returns the same
:class:`SynthManual` with its :class:`~atsg.synth.ikea_record.IkeaRecord`, from which
:mod:`atsg.synth.ikea_truth` writes the truth in the schema of the real manuals' truth files.
"""

from __future__ import annotations

import random
import statistics
from dataclasses import replace

import numpy as np
from PIL import Image

from . import ikea_pages, pictograms
from .callouts import Callout, DoDont, draw_callout, draw_do_dont
from .ikea_pages import Hardware
from .ikea_record import IkeaRecord, PageKind, StepRecord, TextRun
from .manual import A4, Placed, SynthManual, clip, first_looks, ink_box, part_drawing
from .product import Product
from .scene import Play, StepScene, play
from .shapes import allen_key
from .stepimage import Box, Obj, draw_step

TOOL_OF_HAND = {"screwdriver": "screwdriver", "hex_key": "hex key", "wrench": "hex key", "allen_key": "hex key",
                "hammer": "hammer"}
FRONT = ("together", "apart", "shared")  # tools and info on one page; each on its own; tools over the inventory
DECOY = "1 2 3 4 5 6 7"  # the hidden text of pages cut from a larger sheet


def _union(boxes: list[Box]) -> Box:
    return (min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes), max(b[3] for b in boxes))


def _articles(product: Product, rng: random.Random) -> dict[str, str]:
    """Return each fastener's article number (the product's, else drawn by seed, all distinct)."""
    out: dict[str, str] = {}
    taken = {p.article for p in product.parts.values() if p.article}
    for name, spec in product.parts.items():
        if not spec.is_fastener:
            continue
        if spec.article:
            out[name] = spec.article
            continue
        while (number := str(rng.randint(100000, 199999))) in taken:
            pass
        taken.add(number)
        out[name] = number
    return out


def _pages_of_steps(n: int, rng: random.Random) -> list[list[int]]:
    """Split steps 0..n-1 into pages of one or two."""
    out: list[list[int]] = []
    i = 0
    while i < n:
        take = 2 if i + 1 < n and rng.random() < 0.7 else 1
        out.append(list(range(i, i + take)))
        i += take
    return out


def _new_parts(sc: StepScene, hardware: bool) -> list[tuple[str, int]]:
    """Return the new hardware (or the new body parts) a step brings, by type in drawn order, with how
    many one copy uses; an assembly joined whole is not new."""
    kinds = {s.instance: s.type for s in sc.shown}
    found: dict[str, int] = {}
    for mv in sc.moves:
        if mv.fastener == hardware and (hardware or len(mv.paths) == len(mv.instances)):
            for i in mv.instances:
                found[kinds[i]] = found.get(kinds[i], 0) + 1
    return list(found.items())


class _Layout:
    """The state of one manual being laid out: the random source, sizes and what is recorded."""

    def __init__(self, pl: Play, product: Product, seed: int, dpi: int) -> None:
        self.pl, self.product, self.rng, self.dpi = pl, product, random.Random(seed), dpi
        self.k = dpi / 150
        self.size = (round(A4[0] * dpi), round(A4[1] * dpi))
        pw, ph = self.size
        self.content = (0.07 * pw, 0.06 * ph, 0.93 * pw, 0.91 * ph)
        self.looks = first_looks(pl, product)
        self.fasteners = {p.name for p in pl.catalog.parts if p.is_fastener}
        self.articles = _articles(product, self.rng)

    def page(self) -> Image.Image:
        return Image.new("L", self.size, 255)

    def drawing(self, type_: str, most: float) -> tuple[Image.Image, Box]:
        return ikea_pages.fitted_drawing(self.pl.meshes[(type_, False)], self.looks[type_], self.k, 1e9,
                                         (most, most))

    def step(self, page: Image.Image, page_no: int, region: Box, sc: StepScene
             ) -> tuple[StepRecord, Placed, list[TextRun], float]:
        """Draw step ``sc`` in ``region`` of ``page``; return its record, its placed image, what it printed
        and its drawing's scale."""
        k, rng = self.k, self.rng
        rx1, ry1, rx2, ry2 = region
        runs: list[TextRun] = []
        number_box = pictograms.text(page, (rx1, ry1), str(sc.number), rng.uniform(48, 62) * k, bold=True)
        runs.append(TextRun(str(sc.number), number_box))
        hardware: list[tuple[str, int, str | None]] = [
            (t, n, None if rng.random() < 0.08 else self.articles[t]) for t, n in _new_parts(sc, True)[:2]]
        others = sorted(self.fasteners - {t for t, _, _ in hardware})
        do_dont = bool(hardware) and bool(others) and rng.random() < 0.3
        if not hardware and rng.random() < 0.3:  # a zoom on body parts: "4x", no article (a leg, a glide)
            no_article: str | None = None
            hardware = [(t, n, no_article) for t, n in _new_parts(sc, False) if n >= 2][:1]
        col = 0.27 * (rx2 - rx1) if hardware else 0.0
        art = (rx1 + 70 * k, ry1 + 6 * k, rx2 - col - (12 * k if col else 0.0), ry2)
        drawn = draw_step(self.pl, replace(sc, inset=None), (round(art[2] - art[0]), round(art[3] - art[1])), rng,
                          self.dpi, number=False)
        ax, ay = pictograms.darken(page, drawn.image, (art[0], art[1]))
        ink = ink_box(drawn.image, 0)
        boxes = [number_box, (ax + ink[0], ay + ink[1], ax + ink[2], ay + ink[3])]
        objs = [replace(o, box=(o.box[0] + ax, o.box[1] + ay, o.box[2] + ax, o.box[3] + ay)) for o in drawn.objects]

        callouts: list[Callout] = []
        insets: list[DoDont] = []
        slots = len(hardware) + do_dont
        y = ry1 + 8 * k
        for type_, count, article in hardware:
            s = min(col, (ry2 - ry1 - 16 * k) / max(slots, 1) - 14 * k) * rng.uniform(0.8, 0.95)
            box = (rx2 - col + (col - s) / 2, y, rx2 - col + (col + s) / 2, y + s)
            c = draw_callout(page, self.drawing(type_, 0.62 * s), type_, count, article, box,
                             rng.choice(("circle", "circle", "box")) if type_ in self.fasteners else "circle", k, rng)
            callouts.append(c)
            objs.append(Obj(type_, c.part_box, True, inset=True))
            boxes.append(_union([c.box] + [b for b in (c.count_box, c.article_box) if b is not None]))
            runs += [TextRun(t, b) for t, b in ((f"{count}x", c.count_box), (article, c.article_box))
                     if t is not None and b is not None]
            y = boxes[-1][3] + 14 * k
        if do_dont:
            right, wrong = hardware[0][0], rng.choice(others)  # do_dont: hardware holds fasteners
            h = min(0.6 * col, ry2 - y)
            if h > 40 * k:
                box = (rx2 - col, y, rx2, y + h)
                d = draw_do_dont(page, (right, self.articles[right], self.drawing(right, 0.45 * h)),
                                 (wrong, self.articles[wrong], self.drawing(wrong, 0.45 * h)), box, k, rng)
                insets.append(d)
                objs += [Obj(t, b, True, inset=True) for t, _, b in (d.right, d.wrong)]
                boxes.append(box)
                runs += [TextRun(t, b) for t, b in d.article_boxes]
        repeat_box = None
        if sc.repeat > 1:
            at = (rx1, rng.uniform(number_box[3] + 30 * k, max(number_box[3] + 31 * k, ry1 + 0.7 * (ry2 - ry1))))
            repeat_box = pictograms.text(page, at, f"{sc.repeat}x", 30 * k, bold=True)
            runs.append(TextRun(f"{sc.repeat}x", repeat_box))
            boxes.append(repeat_box)
        pad = 6 * k
        u = _union(boxes)
        reg = (max(0, round(u[0] - pad)), max(0, round(u[1] - pad)), min(page.width, round(u[2] + pad)),
               min(page.height, round(u[3] + pad)))
        rel = tuple(clip(replace(o, box=(o.box[0] - reg[0], o.box[1] - reg[1], o.box[2] - reg[0], o.box[3] - reg[1])),
                         reg) for o in objs)
        action = None if sc.units else ("turn" if sc.turn_over else "tighten" if sc.turns else "look")
        record = StepRecord(sc.number, page_no, reg, number_box, sc.repeat, repeat_box, tuple(callouts),
                            tuple(insets), action)
        return record, Placed(page_no, reg, "step", rel, sc.repeat, sc.number, f"step-{sc.number}"), runs, drawn.scale


def synthesize_ikea(product: Product, *, seed: int = 0, dpi: int = 150, text_layer: bool | None = None
                    ) -> SynthManual:
    """Return the manual of ``product`` in the ``ikea`` layout at ``dpi``; the same seed gives the same
    manual. ``text_layer`` None lets the seed decide whether the PDF carries a text layer (one in three)."""
    pl = play(product)
    lay = _Layout(pl, product, seed, dpi)
    rng, k = lay.rng, lay.k
    front = rng.choice(FRONT)
    first_step_page = 5 if front == "apart" else 4
    groups = _pages_of_steps(len(pl.steps), rng)

    step_pages: list[Image.Image] = []
    records: list[StepRecord] = []
    placed_steps: list[Placed] = []
    runs: list[list[TextRun]] = []
    scales: dict[str, list[float]] = {}
    cx1, cy1, cx2, cy2 = lay.content
    for g, group in enumerate(groups):
        page, page_no = lay.page(), first_step_page + g
        gap = rng.uniform(0.03, 0.07) * lay.size[1] if len(group) == 2 else 0.0
        rh = (cy2 - cy1 - gap * (len(group) - 1)) / len(group)
        page_runs: list[TextRun] = []
        for slot, si in enumerate(group):
            top = cy1 + slot * (rh + gap)
            rec, placed, printed, scale = lay.step(page, page_no, (cx1, top, cx2, top + rh), pl.steps[si])
            records.append(rec)
            placed_steps.append(placed)
            page_runs += printed
            for s in pl.steps[si].shown:
                scales.setdefault(s.type, []).append(scale)
        step_pages.append(page)
        runs.append(page_runs)
    median = {t: statistics.median(v) for t, v in scales.items()}

    # The front pages: cover, pictograms, inventory.
    cover = lay.page()
    last = pl.steps[-1]
    art = draw_step(pl, replace(last, moves=(), turns=(), inset=None, turn_over=False),
                    (round(0.8 * lay.size[0]), round(0.6 * lay.size[1])), rng, dpi, number=False)
    front_pages: list[Image.Image] = [cover]
    front_runs: list[list[TextRun]] = [ikea_pages.cover(cover, product.name.replace("-", " "), art.image, k)]
    kinds = [PageKind(1, "cover")]
    tools = sorted({TOOL_OF_HAND[p.hand] for p in pl.catalog.parts if p.hand in TOOL_OF_HAND}) or ["screwdriver"]
    if rng.random() < 0.3:
        tools.append("awl")
    ch = cy2 - cy1
    info = lay.page()
    if front == "together":
        ikea_pages.tools(info, (cx1, cy1, cx1 + 0.7 * (cx2 - cx1), cy1 + 0.22 * ch), tools, k)
        ikea_pages.info(info, (cx1, cy1 + 0.35 * ch, cx2, cy2), k)
        kinds.append(PageKind(2, "tools", ("info",)))
        front_pages.append(info)
    else:
        ikea_pages.info(info, (cx1, cy1, cx2, cy1 + 0.8 * ch), k)
        kinds.append(PageKind(2, "info"))
        front_pages.append(info)
    inv = lay.page()
    inv_box = (cx1, cy1, cx2, cy1 + rng.uniform(0.5, 0.9) * ch)
    if front == "apart":
        tools_page = lay.page()
        ikea_pages.tools(tools_page, (cx1, cy1, cx1 + 0.7 * (cx2 - cx1), cy1 + 0.22 * ch), tools, k)
        front_pages.append(tools_page)
        kinds.append(PageKind(3, "tools"))
    elif front == "shared":
        ikea_pages.tools(inv, (cx1, cy1, cx1 + 0.6 * (cx2 - cx1), cy1 + 0.2 * ch), tools, k)
        inv_box = (cx1, cy1 + 0.3 * ch, cx2, cy2)
    inv_no = len(front_pages) + 1
    kinds.append(PageKind(inv_no, "inventory", ("tools",) if front == "shared" else ()))
    front_runs += [[] for _ in front_pages[1:]]
    front_pages.append(inv)
    life = dpi / 25.4 * rng.uniform(0.6, 1.2)  # about life size, as inventories draw hardware
    items = [Hardware(p.name, ikea_pages.describe(p.name, tuple(x.kind for x in lay.product.parts[p.name].shape)),
                      p.count, lay.articles[p.name], True, pl.meshes[(p.name, False)], lay.looks[p.name],
                      life)
             for p in pl.catalog.parts if p.is_fastener]
    if "hex key" in tools:
        key_article = str(rng.randint(100000, 199999))
        while key_article in lay.articles.values():
            key_article = str(rng.randint(100000, 199999))
        items.append(Hardware(None, "hex key (a tool, supplied)", 1, key_article, False, allen_key(4.0, 60.0, 20.0),
                              (np.eye(3), (-50.0, 25.0)), 2.0))
    inventory, inv_runs = ikea_pages.inventory(inv, inv_no, inv_box, items, k, rng)
    front_runs.append(inv_runs)
    kinds += [PageKind(first_step_page + g, "steps") for g in range(len(groups))]

    pages = [*front_pages, *step_pages]
    all_runs = [*front_runs, *runs]
    for n, page in enumerate(pages, start=1):
        all_runs[n - 1].append(ikea_pages.page_number(page, n, k))
    with_text = (seed % 3 == 1) if text_layer is None else text_layer
    if with_text:
        for r in all_runs:
            r.append(TextRun(DECOY, (-0.6 * lay.size[0], 0.05 * lay.size[1], -0.1 * lay.size[0], 0.07 * lay.size[1])))

    inv_objs = tuple(Obj(it.type, (it.box[0] - inv_box[0], it.box[1] - inv_box[1], it.box[2] - inv_box[0],
                                   it.box[3] - inv_box[1]), True) for it in inventory if it.type is not None)
    ib = tuple(round(v) for v in inv_box)
    front_placed = [Placed(pk.page, (0, 0, lay.size[0], lay.size[1]), "parts", (), name=pk.kind)
                    for pk in kinds if pk.kind in ("cover", "info", "tools")]
    front_placed.append(Placed(inv_no, (ib[0], ib[1], ib[2], ib[3]), "parts", inv_objs, name="inventory"))
    templates = {it.type: (inv_no, it.box) for it in inventory if it.type is not None}
    drawings = {p.name: part_drawing(pl, p.name, median.get(p.name, 1.0), k, lay.looks[p.name])[0]
                for p in pl.catalog.parts if not p.is_fastener}
    units = tuple((sc.number, motion, main, part) for sc in pl.steps for motion, main, part in sc.units)
    record = IkeaRecord(tuple(kinds), tuple(inventory), tuple(records), lay.articles,
                        tuple(tuple(r) if with_text else () for r in all_runs), with_text)
    return SynthManual(product.name, dpi, seed, tuple(pages), (*front_placed, *placed_steps), units, pl.catalog,
                       templates, drawings, record)
