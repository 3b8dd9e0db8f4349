"""The readers of atsg.read on hand-made values and tiny drawn pages: steps in sequence and their
regions, the footer, page kinds, inventory items, callouts, callouts as evidence, the proposed catalog."""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml
from PIL import ImageDraw

from atsg.catalog import parse_catalog
from atsg.errors import CatalogError
from atsg.io.proposal import catalog_yaml
from atsg.model import Detection
from atsg.read.containers import CIRCLE, FRAME, Container, circles, frames
from atsg.read.evidence import with_callouts
from atsg.read.inventory import items
from atsg.read.model import COVER, END, INFO, INVENTORY, STEPS, Callout, ManualText, PageText, Step
from atsg.read.pages import page_kinds
from atsg.read.propose import propose
from atsg.read.steps import find_steps, footer_top, regions
from atsg.read.words import ARTICLE, COUNT, NUMBER, Word

from .drawn import DPI, grey, page

W, H = 1240, 1754


def number(value: int, x: float, y: float, size: float = 50.0) -> Word:
    return Word(NUMBER, str(value), (x, y, x + 0.7 * size, y + size), 1.0, size, 0.3)


def count(value: int, x: float, y: float) -> Word:
    return Word(COUNT, str(value), (x, y, x + 40, y + 24), 1.0, 24)


def article(value: str, x: float, y: float) -> Word:
    return Word(ARTICLE, value, (x, y, x + 60, y + 14), 1.0, 14)


def text_page(n: int, words: list[Word], containers: tuple[Container, ...] = ()) -> PageText:
    return PageText(n, (W, H), tuple(words), containers)


def test_steps_are_the_longest_run_counting_up_through_the_pages() -> None:
    pages = [
        text_page(1, []),
        text_page(2, [number(1, 100, 90), number(2, 100, 880)]),
        text_page(3, [number(3, 100, 90)]),
        # step 4, then a tightening order 1-4 in detail panels: bold numbers that are no steps
        text_page(4, [number(4, 100, 90), number(1, 110, 290), number(2, 660, 290), number(3, 110, 1280),
                      number(4, 660, 1280)]),
    ]
    steps = find_steps(pages, [H] * 4)
    assert [(s.number, s.page) for s in steps] == [(1, 2), (2, 2), (3, 3), (4, 4)]


def test_a_missed_number_breaks_the_run_and_the_longer_part_wins() -> None:
    pages = [text_page(1, [number(1, 100, 90)]), text_page(2, [number(3, 100, 90)]),
             text_page(3, [number(4, 100, 90), number(5, 100, 800)])]
    assert [s.number for s in find_steps(pages, [H] * 3)] == [3, 4, 5]


def test_regions_split_rows_at_the_next_number_and_columns_at_its_left_edge() -> None:
    stacked = regions([number(1, 100, 90), number(2, 100, 880)], (W, H), 1650)
    assert stacked[0] == (0, 0, W, 855) and stacked[1] == (0, 855, W, 1650)
    side = regions([number(2, 700, 95), number(1, 100, 90)], (W, H), 1650)
    assert side[1][2] == side[0][0] == 675 and side[0][2] == W


def test_footer_is_the_last_band_below_a_blank_strip() -> None:
    g = np.full((H, W), 255, np.uint8)
    g[100:1500, 100:1100] = 0  # the drawing
    g[1680:1695, 80:100] = 0  # the page number
    top = footer_top(g, DPI)
    assert 1500 < top < 1680
    g[1500:1680, 100:1100] = 0  # a drawing running into the bottom: no footer to cut
    assert footer_top(g, DPI) == H


def test_page_kinds() -> None:
    pages = [text_page(1, []), text_page(2, []), text_page(3, [count(4, 100, 400), count(8, 300, 400)]),
             text_page(4, []), text_page(5, [])]
    steps = [Step(1, 4, (0, 0, 1, 1), (0, 0, W, H))]
    kinds = [k.kind for k in page_kinds(pages, steps)]
    assert kinds == [COVER, INFO, INVENTORY, STEPS, END]


def test_inventory_counts_name_the_drawing_above_them_and_articles_the_nearest() -> None:
    canvas = page((W, 900))
    d = ImageDraw.Draw(canvas)
    d.rectangle((100, 100, 140, 400), outline=0, width=3)  # a long screw
    d.rectangle((400, 250, 520, 400), outline=0, width=3)  # a bracket
    d.rectangle((90, 470, 160, 520), outline=0, width=3)  # a drawing just below the "4x": not its item
    d.rectangle((700, 100, 1100, 700), outline=0, width=3)  # an info frame ...
    d.line((800, 300, 900, 320), fill=0, width=3)  # ... showing something with its article
    words = [count(4, 100, 430), count(16, 420, 430), article("115980", 150, 200),
             article("120298", 530, 300), article("100092", 820, 340)]
    frame = Container(FRAME, (700.0, 100.0, 1100.0, 700.0), (900.0, 400.0), 0.0)
    found = items(2, grey(canvas), DPI, words, (frame,))
    assert [(it.count, it.article, it.box[1]) for it in found] == [(4, "115980", 100), (16, "120298", 250)]
    assert not any(it.tool for it in found)


def test_an_article_without_a_count_is_an_item_of_unknown_count() -> None:
    canvas = page((W, 900))
    ImageDraw.Draw(canvas).rectangle((100, 100, 140, 400), outline=0, width=3)
    found = items(2, grey(canvas), DPI, [article("115980", 150, 200)])
    assert [(it.count, it.article) for it in found] == [(None, "115980")]


def test_circles_and_frames_are_found() -> None:
    canvas = page((W, 900))
    d = ImageDraw.Draw(canvas)
    d.ellipse((100, 100, 400, 400), outline=0, width=3)
    d.rectangle((600, 200, 900, 500), outline=0, width=3)
    c = circles(grey(canvas), DPI)
    assert len(c) == 1 and abs(c[0].centre[0] - 250) < 6 and abs(c[0].radius - 150) < 8
    f = frames(grey(canvas), DPI)
    assert len(f) == 1 and abs(f[0].box[0] - 600) < 4 and abs(f[0].box[3] - 500) < 4


def _manual(words: list[Word], containers: tuple[Container, ...]) -> tuple[Step, PageText]:
    return Step(4, 6, (100, 90, 135, 140), (0, 0, W, 860)), text_page(6, words, containers)


def test_one_count_labels_every_article_in_its_circle_and_none_in_a_frame() -> None:
    from atsg.read.callouts import step_callouts

    circle = Container(CIRCLE, (250.0, 250.0, 510.0, 510.0), (380.0, 380.0), 130.0)
    inset = Container(FRAME, (70.0, 270.0, 230.0, 470.0), (150.0, 370.0), 0.0)
    words = [count(2, 250, 290), article("108530", 320, 330), article("120298", 370, 440),
             article("108530", 100, 370), article("109041", 170, 370)]
    step, p = _manual(words, (circle, inset))
    got = step_callouts(step, p.words, p.containers, DPI, W)
    assert sorted((c.count, c.article) for c in got) == [(2, "108530"), (2, "120298")]


def test_a_count_in_a_note_panel_across_the_page_is_no_callout() -> None:
    from atsg.read.callouts import step_callouts

    note = Container(FRAME, (70.0, 600.0, 1130.0, 850.0), (600.0, 725.0), 0.0)
    step, p = _manual([count(4, 700, 650)], (note,))
    assert step_callouts(step, p.words, p.containers, DPI, W) == []


def test_callouts_top_up_the_hardware_and_drop_what_their_circle_shows() -> None:
    circle = Container(CIRCLE, (200.0, 200.0, 400.0, 400.0), (300.0, 300.0), 100.0)
    step = Step(1, 3, (0, 0, 1, 1), (0, 100, W, 800))
    call = Callout(1, 3, 4, "115980", (150, 180, 190, 200), circle)
    found = (Detection("a115980", 0.9, (10, 10, 30, 40)),  # drawn in the step
             Detection("a115980", 0.8, (280, 180, 300, 220)),  # inside the circle (page y 280..320)
             Detection("top", 0.9, (500, 100, 900, 500)))
    out = with_callouts(step, found, [call], frozenset({"a115980", "top"}))
    assert [d.origin for d in out if d.label == "a115980"] == ["detector", "callout", "callout", "callout"]
    assert sum(d.label == "top" for d in out) == 1
    # a callout of an article the catalog lacks adds nothing
    assert with_callouts(step, found, [Callout(1, 3, 4, "999999", call.label, None)], frozenset({"top"})) == found


def test_the_proposed_catalog_reads_back_with_its_guesses() -> None:
    from atsg.read.bodies import Body
    from atsg.read.model import Item

    g = np.full((400, 400), 255, np.uint8)
    g[50:300, 50:70] = 0
    read = ManualText((), (), (), (Item(2, (50, 50, 70, 300), 4, "115980", ((50, 310, 90, 330),)),
                                   Item(2, (100, 50, 300, 100), None, "120298", ()),
                                   Item(2, (100, 200, 300, 260), 1, "100092", (), tool=True)), (), DPI)
    body = Body(1, 3, ((0, 0, 100, 50),), g[:50, :100])
    proposal = propose(read, [g, g], [body], "bench")
    text = catalog_yaml(proposal.catalog, "bench.pdf")
    cat = parse_catalog(yaml.safe_load(text))
    assert cat.names == ("a115980", "a120298", "part-1")
    assert cat["a115980"].article == "115980" and cat["a115980"].count == 4
    assert [(t.name, t.article) for t in cat.tools] == [("a100092", "100092")]
    assert "parts.a120298.count" in cat.guessed and "parts.part-1.count" in cat.guessed
    assert "# guessed: hand, count" in text
    assert proposal.unread_counts == ("a120298",)
    assert cat.motion("part-1", "a115980") == "screw" and cat.motion("part-1", "part-1") == "place"
    assert set(proposal.templates) == {"templates/a115980.png", "templates/a120298.png", "templates/a100092.png",
                                       "templates/part-1.png"}
    # the count label is cut out of the screw's template
    assert proposal.templates["templates/a115980.png"].min() == 0
    # hardware is looked for 2.75-11 times smaller than the inventory draws it: its template says so by
    # its resolution; a body's is cut from a step at the page's
    assert proposal.template_dpi["templates/a115980.png"] == 5.5 * DPI
    assert proposal.template_dpi["templates/part-1.png"] == DPI


def test_catalog_keys_article_tools_guessed() -> None:
    base = {"product": "p", "parts": {"a": {"role": "body", "rank": 1, "count": 1, "hand": "gripper",
                                            "article": "100001"}},
            "actions": [{"main": "*", "part": "*", "motion": "place"}]}
    cat = parse_catalog(base | {"tools": [{"name": "key", "article": "100092"}], "guessed": ["parts.a.count"]})
    assert cat["a"].article == "100001" and cat.tools[0].count == 1 and cat.guessed == ("parts.a.count",)
    with pytest.raises(CatalogError, match=r"guessed\.0"):
        parse_catalog(base | {"guessed": ["parts.b.count"]})
    with pytest.raises(CatalogError, match="article"):
        parse_catalog(base | {"parts": {"a": base["parts"]["a"] | {"article": "12"}}})  # type: ignore[index]


def _proposed() -> dict[str, object]:
    return {"product": "p", "parts": {
        "a115980": {"role": "fastener", "rank": 1, "count": 4, "hand": "driver", "article": "115980",
                    "templates": ["templates/a115980.png"]},
        "part-1": {"role": "body", "rank": 3, "count": 1, "hand": "gripper", "templates": ["templates/part-1.png"]},
        "part-2": {"role": "body", "rank": 2, "count": 1, "hand": "gripper", "templates": ["templates/part-2.png"]}},
        "actions": [{"main": "*", "part": "a115980", "motion": "screw"},
                    {"main": "part-2", "part": "*", "motion": "place"}, {"main": "*", "part": "*", "motion": "place"}],
        "guessed": ["parts.part-1.count", "parts.part-1.role", "parts.part-2.count"]}


def test_edits_rename_count_merge_delete_add() -> None:
    from atsg.read.edits import apply_edits

    final, crops = apply_edits(_proposed(), {"rename": {"part-1": "top"}, "counts": {"part-1": 1},
                                             "merge": {"part-2": "part-1"},
                                             "add": [{"name": "leg", "page": 2, "box": [10, 20, 110, 220],
                                                      "count": 4}]},
                               pages=3)
    cat = parse_catalog(final)
    assert cat.names == ("a115980", "top", "leg")
    assert cat["top"].templates == ("templates/part-1.png", "templates/part-2.png")
    assert cat["leg"].count == 4 and cat["leg"].rank > cat["top"].rank
    assert cat.guessed == ("parts.top.role",)  # the count was set by a person; part-2 is gone
    assert [(c.file, c.page, c.box) for c in crops] == [("templates/leg.png", 2, (10.0, 20.0, 110.0, 220.0))]
    assert all(r.main != "part-2" for r in cat.actions)


@pytest.mark.parametrize(("edits", "fault"), [
    ({"delete": ["nope"]}, "delete.0: no part type 'nope'"),
    ({"counts": {"part-9": 2}}, "counts.part-9"),
    ({"add": [{"name": "leg", "page": 9, "box": [0, 0, 1, 1]}]}, "page 9 is not a page"),
    ({"add": [{"name": "leg", "page": 1, "box": [5, 0, 1, 1]}]}, "box must be"),
    ({"rename": {"part-1": "part-2"}}, "already a part type"),
    ({"colour": {}}, "unknown key 'colour'"),
])
def test_edits_naming_what_does_not_exist_are_refused(edits: dict[str, object], fault: str) -> None:
    from atsg.read.edits import EditsError, apply_edits

    with pytest.raises(EditsError, match=re.escape(fault)):
        apply_edits(_proposed(), edits, pages=3)


def test_catalog_html_is_one_self_contained_file() -> None:
    from atsg.render.catalog_html import catalog_html

    page_png = b"\\x89PNG-page"
    text = catalog_html(_proposed(), {"templates/part-1.png": b"\\x89PNG-t"}, [(page_png, 2.0)], "m.pdf")
    assert "http" not in text.replace("http-equiv", "") and "<script src" not in text
    assert text.count("data-part=") == 3 and 'data-page="1" data-scale="2.0000"' in text
    assert "data:image/png;base64," in text and "guessed" in text


def test_overlay_lists_callout_detections_apart() -> None:
    from atsg.method import build
    from atsg.model import Image, Manual
    from atsg.render.overlay import marks_for

    from .handmade import catalog

    cat = catalog()
    steps = (Detection("side", 0.9, (10, 10, 100, 100)), Detection("screw", 1.0, None, "callout"),
             Detection("screw", 1.0, None, "callout"))
    graph = build(cat, Manual((Image("a", steps),)))
    _, lines = marks_for(graph, 1, steps)
    assert "from callouts: 2 x screw" in lines


def test_an_article_printed_just_outside_a_circles_rim_is_that_circles() -> None:
    from atsg.read.callouts import step_callouts

    circle = Container(CIRCLE, (250.0, 250.0, 510.0, 510.0), (380.0, 380.0), 130.0)
    # by the circle's lower right, outside its outline (1.3 radii from its centre) but within 8 mm of it
    words = [count(4, 245, 470), article("150494", 470, 500)]
    step, p = _manual(words, (circle,))
    got = step_callouts(step, p.words, p.containers, DPI, W)
    assert [(c.count, c.article, c.container) for c in got] == [(4, "150494", circle)]
    # farther out it is no article of the circle's (and too far from the count to be taken loose)
    step, p = _manual([count(4, 245, 470), article("150494", 620, 640)], (circle,))
    assert [(c.count, c.article) for c in step_callouts(step, p.words, p.containers, DPI, W)] == [(4, None)]


def _repeat_page(words: list[Word], containers: tuple[Container, ...] = ()) -> tuple[Step, PageText]:
    return Step(3, 5, (100.0, 90.0, 135.0, 140.0), (0, 0, W, 860)), text_page(5, [number(3, 100, 90), *words],
                                                                               containers)


def test_a_count_by_the_step_number_in_white_space_is_its_repeat_mark() -> None:
    from atsg.read.repeats import with_repeats

    from .drawn import label, paste

    blank = grey(page((W, H)))
    step, p = _repeat_page([count(2, 100, 400), count(4, 700, 300), article("101350", 760, 340)])
    (read,) = with_repeats([step], [p] * 5, [blank] * 5, DPI)
    assert (read.repeat, read.repeat_mark) == (2, (100, 400, 140, 424))
    # its own ink, which a text layer's box may miss by a pixel or two, is no ink around it
    canvas = page((W, H))
    x1, y1, x2, y2 = paste(canvas, label("2x", 24, stroke=1), (90, 390))
    step, p = _repeat_page([Word(COUNT, "2", (x1 + 12.0, y1 + 11.0, x2 - 8.0, y2 - 9.0), 1.0, 24, source="text")])
    assert with_repeats([step], [p] * 5, [grey(canvas)] * 5, DPI)[0].repeat == 2
    # beside it on its row, too
    step, p = _repeat_page([count(3, 200, 100)])
    assert with_repeats([step], [p] * 5, [blank] * 5, DPI)[0].repeat == 3


@pytest.mark.parametrize("why", ["container", "article", "ink", "column", "above"])
def test_a_count_that_labels_something_is_no_repeat_mark(why: str) -> None:
    from PIL import ImageDraw

    from atsg.read.repeats import with_repeats

    canvas = page((W, H))
    mark = count(2, 100, 400)
    words: list[Word] = [mark]
    containers: tuple[Container, ...] = ()
    if why == "container":  # the zoom circle it labels
        containers = (Container(CIRCLE, (150.0, 380.0, 410.0, 640.0), (280.0, 510.0), 130.0),)
    elif why == "article":  # a callout whose circle was not found: its article is near
        words.append(article("106553", 180, 440))
    elif why == "ink":  # printed on a panel's frame line, which breaks around it (Table-lack's step 5)
        ImageDraw.Draw(canvas).line((120, 300, 120, 400 - 0.6 * 24), fill=0, width=2)
    elif why == "column":  # far right of the number's column
        words = [count(2, 600, 400)]
    else:  # above the number
        words = [count(2, 100, 20)]
    step, p = _repeat_page(words, containers)
    assert with_repeats([step], [p] * 5, [grey(canvas)] * 5, DPI)[0].repeat == 1
