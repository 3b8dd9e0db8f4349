"""Body parts proposed from tiny drawn steps (atsg.read.bodies, .newink) and thin hardware along drawn
edges (atsg.read.edges): parts drawn joined to the assembly, copies turned, hands, frames and
pictograms left out, counts from a callout without article."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from PIL import Image, ImageDraw

from atsg.model import Detection
from atsg.read.blanking import blanks
from atsg.read.bodies import Shape, alike, propose_bodies, shape
from atsg.read.containers import CIRCLE, FRAME, Container, rim
from atsg.read.edges import along_lines
from atsg.read.glyphs import INK
from atsg.read.model import Callout, Step
from atsg.read.newink import added

from .drawn import DPI, grey, page

W, H = 1100, 1000
Point = tuple[float, float]

# A board seen from above and in front: its top face and its front edge.
TOP = [(150, 600), (650, 500), (900, 620), (400, 740)]


def board(d: ImageDraw.ImageDraw, face: Sequence[Point], at: Point = (0, 0), scale: float = 1.0,
          turn: float = 0.0) -> None:
    """Draw the board ``face`` with a 30 px thickness, scaled and turned about its first corner, at ``at``."""
    cx, cy = face[0]
    c, s = math.cos(math.radians(turn)), math.sin(math.radians(turn))

    def p(x: float, y: float) -> Point:
        dx, dy = (x - cx) * scale, (y - cy) * scale
        return cx + at[0] + c * dx - s * dy, cy + at[1] + s * dx + c * dy

    top = [p(x, y) for x, y in face]
    low = [p(x, y + 30) for x, y in face]
    d.polygon(top, outline=0, width=4)
    for k in (0, 3, 2):
        d.line([top[k], low[k]], fill=0, width=4)
    d.line([low[0], low[3], low[2]], fill=0, width=4)


def leg(d: ImageDraw.ImageDraw, foot: Point, turn: float = 0.0, length: float = 240.0) -> None:
    """Draw a square leg standing on ``foot`` (its lower end), turned ``turn`` degrees from upright."""
    c, s = math.cos(math.radians(turn)), math.sin(math.radians(turn))

    def p(u: float, v: float) -> Point:  # u across the leg, v up along it
        return foot[0] + c * u + s * v, foot[1] - c * v + s * u

    d.polygon([p(-20, 0), p(20, 0), p(20, length), p(-20, length)], outline=0, width=4)
    d.line([p(0, 8), p(0, length - 8)], fill=0, width=2)
    d.line([p(-20, length), p(0, length + 12), p(20, length)], fill=0, width=3)


def hand(d: ImageDraw.ImageDraw, at: Point) -> None:
    """Draw something curvy the size of a part (the fingers of a hand)."""
    x, y = at
    for k in range(4):
        d.line([(x + 40 * k + 14 * math.sin(t / 2.5), y + 4 * t) for t in range(50)], fill=0, width=3)
    d.ellipse([x - 20, y + 150, x + 150, y + 260], outline=0, width=3)


def steps_of(*drawn: Image.Image) -> tuple[list[Step], list[np.ndarray]]:
    steps = [Step(k + 1, k + 1, (20, 20, 40, 60), (0, 0, W, H)) for k in range(len(drawn))]
    return steps, [grey(p) for p in drawn]


def propose(drawn: list[Image.Image], callouts: tuple[Callout, ...] = ()) -> list[tuple[int, int, int]]:
    steps, greys = steps_of(*drawn)
    bodies = propose_bodies(steps, greys, [[] for _ in greys], [[] for _ in greys], DPI, callouts)
    return [(b.first_step, len(b.boxes), b.count) for b in bodies]


def first_and_second(second: list[tuple[str, object]]) -> list[Image.Image]:
    one, two = page((W, H)), page((W, H))
    board(ImageDraw.Draw(one), TOP)
    d = ImageDraw.Draw(two)
    board(d, TOP, at=(40, 25), scale=1.05)  # the view kept, drawn a little larger and elsewhere
    for what, where in second:
        {"leg": lambda w: leg(d, w), "hand": lambda w: hand(d, w)}[what](where)
    return [one, two]


LEGS = [("leg", (215, 600)), ("leg", (730, 520)), ("leg", (950, 640))]


def test_parts_drawn_standing_on_the_assembly_are_found_and_grouped() -> None:
    assert propose(first_and_second(list(LEGS))) == [(1, 1, 1), (2, 3, 3)]


def test_a_callout_without_article_counts_the_steps_one_new_part() -> None:
    drawn = first_and_second(list(LEGS))
    four = (Callout(2, 2, 4, None, (10, 10, 40, 30), None),)
    assert propose(drawn, four) == [(1, 1, 1), (2, 3, 4)]
    # a callout with an article counts hardware, not the part
    assert propose(drawn, (Callout(2, 2, 4, "115980", (10, 10, 40, 30), None),)) == [(1, 1, 1), (2, 3, 3)]


def test_a_part_drawn_across_the_assemblys_lines_is_one_part() -> None:
    drawn = first_and_second([])
    # a panel leaning on the board: its edges cross the board's, and break there
    ImageDraw.Draw(drawn[1]).polygon([(300, 300), (700, 250), (720, 700), (320, 760)], outline=0, width=4)
    assert propose(drawn) == [(1, 1, 1), (2, 1, 1)]


def test_hands_are_no_parts() -> None:
    assert propose(first_and_second([*LEGS, ("hand", (420, 40))])) == [(1, 1, 1), (2, 3, 3)]


def test_copies_turned_or_lying_are_one_part() -> None:
    one, two = page((W, H)), page((W, H))
    board(ImageDraw.Draw(one), TOP)
    d = ImageDraw.Draw(two)
    board(d, TOP)
    leg(d, (150, 350))
    leg(d, (300, 150), turn=90)  # lying
    leg(d, (800, 400), turn=-35)
    assert propose([one, two]) == [(1, 1, 1), (2, 3, 3)]


def test_detail_frames_and_lines_are_no_parts() -> None:
    drawn = first_and_second(list(LEGS))
    d = ImageDraw.Draw(drawn[1])
    d.rectangle([60, 760, 460, 980], outline=0, width=3)  # a detail panel, its drawing touching its frame
    board(d, [(80, 900), (300, 860), (440, 920), (220, 975)])
    # another, its top broken where a screwdriver reaches in
    d.line([(600, 800), (600, 990), (1000, 990), (1000, 800), (900, 800)], fill=0, width=3)
    d.line([(700, 800), (600, 800)], fill=0, width=3)
    board(d, [(620, 930), (800, 880), (980, 940), (800, 985)])
    d.line([(60, 120), (400, 120)], fill=0, width=3)  # a long line alone (a leader, a ruler)
    assert propose(drawn) == [(1, 1, 1), (2, 3, 3)]


def test_a_turn_over_pictogram_is_no_part() -> None:
    drawn = first_and_second(list(LEGS))
    board(ImageDraw.Draw(drawn[1]), TOP, at=(400, -450), scale=0.4, turn=180)  # the assembly, small, turned
    assert propose(drawn) == [(1, 1, 1), (2, 3, 3)]


def test_a_piece_of_a_callouts_drawing_is_no_part() -> None:
    drawn = first_and_second(list(LEGS))
    leg(ImageDraw.Draw(drawn[1]), (100, 400))  # a leg's end, drawn on past the zoom circle's box beside it
    steps, greys = steps_of(*drawn)
    circle = (124.0, 100.0, 400.0, 380.0)
    bodies = propose_bodies(steps, greys, [[], []], [[], [circle]], DPI)
    assert [(b.first_step, len(b.boxes)) for b in bodies] == [(1, 1), (2, 3)]


def cut_shape(ink: np.ndarray, b: tuple[int, int, int, int]) -> Shape:
    return shape(ink[b[1]:b[3] + 1, b[0]:b[2] + 1], b)


def test_shapes_alike_turned_but_not_other_parts() -> None:
    img = page((600, 600))
    d = ImageDraw.Draw(img)
    leg(d, (100, 300))
    leg(d, (300, 300), turn=60)
    board(d, [(300, 400), (500, 380), (580, 440), (380, 470)])
    ink = np.asarray(grey(img) < INK, np.uint8)
    upright, turned, other = (cut_shape(ink, b) for b in ((75, 45, 125, 305), (270, 120, 530, 330),
                                                           (295, 375, 585, 505)))
    assert alike(upright, turned)
    assert not alike(upright, other)
    # an L-shaped bracket and its mirror image, turned
    mirror = page((600, 600))
    d = ImageDraw.Draw(mirror)
    corner = [(100, 100), (130, 100), (130, 370), (200, 370), (200, 400), (100, 400)]
    d.polygon(corner, outline=0, width=4)
    d.polygon([(y + 100, x + 150) for x, y in corner], outline=0, width=4)  # mirrored across x = y
    ink = np.asarray(grey(mirror) < INK, np.uint8)
    first, second = cut_shape(ink, (96, 96, 204, 404)), cut_shape(ink, (196, 246, 504, 354))
    assert alike(first, second)


def test_the_ink_a_step_adds_to_the_previous_assembly() -> None:
    before, after = page((W, H)), page((W, H))
    board(ImageDraw.Draw(before), TOP)
    d = ImageDraw.Draw(after)
    board(d, TOP, at=(40, 25), scale=1.05)
    leg(d, (730 * 1.05 - 150 * 0.05 + 40, 545))
    prev = np.asarray(grey(before) < INK, np.uint8)[490:780, 140:910]
    cur = np.asarray(grey(after) < INK, np.uint8)
    new = added(prev, cur, DPI)
    assert new is not None
    ys, xs = np.nonzero(new.ink)
    assert new.ink.sum() < 0.5 * cur.sum()  # the board is covered ...
    assert xs.min() > 760 and xs.max() < 840 and ys.min() > 250  # ... and what is left is the leg
    # a view that changed (another drawing altogether) says nothing
    other = page((W, H))
    hand(ImageDraw.Draw(other), (400, 300))
    assert added(prev, np.asarray(grey(other) < INK, np.uint8), DPI) is None


@pytest.mark.parametrize(("box", "kept"), [
    ((498, 300, 504, 340), False),  # along a long vertical edge
    ((298, 250, 340, 254), False),  # along a long horizontal edge
    ((498, 560, 504, 600), True),  # at a long edge's end: as a screw with its driver in line is drawn
    ((698, 400, 704, 440), True),  # a short line that ends: a bolt
    ((490, 300, 520, 330), True),  # not elongated
    ((700, 600, 704, 610), False),  # 1.7 mm long: too small to be hardware drawn in a step
])
def test_hardware_along_a_longer_line_or_too_small_is_dropped(box: tuple[int, int, int, int], kept: bool) -> None:
    img = page((900, 700))
    d = ImageDraw.Draw(img)
    d.line([(500, 100), (500, 600)], fill=0, width=3)
    d.line([(150, 252), (600, 252)], fill=0, width=3)
    d.line([(700, 400), (700, 440)], fill=0, width=3)
    found = (Detection("bolt", 0.9, tuple(float(v) for v in box)),)  # type: ignore[arg-type]
    assert (along_lines(grey(img), found, {"bolt"}, DPI) == found) is kept
    # only the hardware types named are looked at
    assert along_lines(grey(img), found, {"other"}, DPI) == found


def test_a_step_drawn_twice_counts_its_parts_twice() -> None:
    steps, greys = steps_of(*first_and_second(list(LEGS)))
    steps[1] = Step(2, 2, steps[1].mark, steps[1].region, repeat=2)  # "2x" by the step: done twice
    bodies = propose_bodies(steps, greys, [[], []], [[], []], DPI)
    assert [(b.first_step, len(b.boxes), b.count) for b in bodies] == [(1, 1, 1), (2, 3, 6)]


def test_a_small_part_by_a_large_assembly_is_a_part() -> None:
    # a caster by a chair's base: 20 mm long, a sixth of the assembly's side
    drawn = first_and_second([])
    leg(ImageDraw.Draw(drawn[1]), (500, 300), length=100)
    assert propose(drawn) == [(1, 1, 1), (2, 1, 1)]


def dashed(d: ImageDraw.ImageDraw, a: Point, b: Point, dash: float = 8.0) -> None:
    """Draw a guide line from ``a`` to ``b``: dashes ``dash`` px long, as far apart."""
    n = int(math.dist(a, b) // (2 * dash))
    for k in range(n):
        t0, t1 = 2 * k * dash / math.dist(a, b), (2 * k + 1) * dash / math.dist(a, b)
        d.line([(a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1])),
                (a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1]))], fill=0, width=3)


def test_a_part_held_above_the_assembly_by_guide_lines_is_found() -> None:
    one, two = page((W, H)), page((W, H))
    board(ImageDraw.Draw(one), TOP)
    d = ImageDraw.Draw(two)
    board(d, TOP, at=(0, 100), turn=25)  # the assembly, turned: a new view
    leg(d, (300, 200), turn=90, length=300)  # a rail lying above it, led down by its screws' lines
    for x, y in ((330, 744), (560, 800)):  # to the board's back edge
        dashed(d, (x, 230), (x, y))
    assert propose([one, two]) == [(1, 1, 1), (2, 1, 1)]


def test_circles_and_frames_blanked_are_those_drawn_as_containers() -> None:
    img = page((W, H))
    d = ImageDraw.Draw(img)
    board(d, TOP)
    d.ellipse([750, 50, 950, 250], outline=0, width=3)  # a zoom circle
    d.rectangle([60, 60, 300, 300], outline=0, width=3)  # a detail frame, holding a drawing
    leg(d, (180, 280), length=180)
    d.rectangle([400, 60, 560, 240], outline=0, width=3)  # a frame holding nothing
    leg(d, (990, 900), length=600)  # a square leg drawn upright: its face is a long frame
    for r in (60, 67):  # a round seat's top and lower edge
        d.ellipse([300 - r, 880 - r, 300 + r, 880 + r], outline=0, width=3)
    g = grey(img)
    zoom = Container(CIRCLE, (750.0, 50.0, 950.0, 250.0), (851.0, 149.0), 98.0)
    corner = Container(CIRCLE, (570.0, 420.0, 730.0, 580.0), (650.0, 500.0), 80.0)  # found on the board's corner
    seat = Container(CIRCLE, (240.0, 820.0, 360.0, 940.0), (300.0, 880.0), 60.0)  # on a round part's edges
    detail, empty, face = (Container(FRAME, b, ((b[0] + b[2]) / 2, (b[1] + b[3]) / 2), 0.0)
                           for b in ((60.0, 60.0, 300.0, 300.0), (400.0, 60.0, 560.0, 240.0),
                                     (970.0, 300.0, 1010.0, 900.0)))
    grow = 1.0 * DPI / 25.4
    got = blanks([zoom, corner, seat, detail, empty, face], (), g, DPI)
    assert got == [zoom.box, (60 - grow, 60 - grow, 300 + grow, 300 + grow)]
    # a circle a callout is read in is blanked, drawn or not
    held = Callout(1, 1, 4, None, (10.0, 10.0, 40.0, 30.0), corner)
    assert corner.box in blanks([zoom, corner], (held,), g, DPI)


def test_a_new_assembly_begun_apart_is_a_part() -> None:
    # step 2 begins another assembly (a chair's base): the board is not drawn, the long leg is new
    one, two = page((W, H)), page((W, H))
    board(ImageDraw.Draw(one), TOP)
    leg(ImageDraw.Draw(two), (400, 900), turn=20, length=700)
    assert propose([one, two]) == [(1, 1, 1), (2, 1, 1)]


def test_parts_drawn_touching_in_the_first_step_are_told_apart() -> None:
    # two legs stood on the seat by their pins, in the step that first draws them all
    one = page((W, H))
    d = ImageDraw.Draw(one)
    board(d, TOP)
    for x in (300, 500):
        y = 600 - 0.2 * (x - 150)  # on the board's back edge
        d.line([(x, y), (x, y - 24)], fill=0, width=4)  # the pin
        leg(d, (x, y - 24))
    assert sorted(propose([one])) == [(1, 1, 1), (1, 2, 2)]


def test_a_filled_arrow_is_no_part() -> None:
    drawn = first_and_second(list(LEGS))
    ImageDraw.Draw(drawn[1]).polygon([(500, 60), (700, 60), (700, 20), (800, 100), (700, 180), (700, 140),
                                      (500, 140)], fill=0)
    assert propose(drawn) == [(1, 1, 1), (2, 3, 3)]


def test_the_first_steps_round_part_is_a_part() -> None:
    # a round seat drawn alone in the first step: no straight lines, still the first part
    one = page((W, H))
    d = ImageDraw.Draw(one)
    for r in (300, 312):
        d.ellipse([550 - r, 600 - r // 3, 550 + r, 600 + r // 3], outline=0, width=4)
    assert propose([one]) == [(1, 1, 1)]


def turn_arrow(d: ImageDraw.ImageDraw, at: Point) -> None:
    """Draw a curved arrow (turn the assembly over): an open arc of ~17 mm and its filled head."""
    x, y = at
    d.arc([x, y, x + 100, y + 60], 200, 340, fill=0, width=4)
    d.polygon([(x + 88, y + 8), (x + 104, y + 30), (x + 76, y + 26)], fill=0)


def test_a_curved_arrow_apart_from_the_assembly_is_no_part() -> None:
    one, two = page((W, H)), page((W, H))
    board(ImageDraw.Draw(one), TOP)
    d = ImageDraw.Draw(two)
    board(d, TOP, at=(0, 150), turn=25)  # a new view: only drawings apart are new
    turn_arrow(d, (850, 120))
    assert propose([one, two]) == [(1, 1, 1)]


@pytest.mark.parametrize(("centre", "drawn"), [((550, 500), 1.0), ((40, 500), 0.75), ((1060, 960), 0.5)])
def test_a_circles_rim_is_measured_in_a_crop_round_it_even_at_the_pages_edge(centre: Point, drawn: float) -> None:
    img = page((W, H))
    d = ImageDraw.Draw(img)
    x, y = centre
    d.ellipse([x - 80, y - 80, x + 80, y + 80], outline=0, width=3)
    board(d, TOP, at=(-100, 300))  # ink elsewhere on the page is not looked at
    found = Container(CIRCLE, (x - 83, y - 83, x + 77, y + 77), (x - 3, y - 3), 80.0)  # found a little off
    on, beside = rim(grey(img), found, DPI)
    # the share of the rim inside the page (a circle cut by the page's edge keeps the rest)
    assert drawn - 0.12 <= on <= drawn + 0.02
    assert beside <= 0.1


def test_a_drawing_cut_by_the_steps_region_is_no_part() -> None:
    drawn = first_and_second(list(LEGS))
    leg(ImageDraw.Draw(drawn[1]), (560, 990))  # a leg of the next step's drawing, reaching up past the cut
    steps, greys = steps_of(*drawn)
    steps[1] = Step(2, 2, steps[1].mark, (0, 0, W, 900))  # the region ends at the next number's top
    bodies = propose_bodies(steps, greys, [[], []], [[], []], DPI)
    assert [(b.first_step, len(b.boxes)) for b in bodies] == [(1, 1), (2, 3)]


def test_a_parts_end_face_drawn_upright_is_no_frame_to_blank() -> None:
    img = page((W, H))
    d = ImageDraw.Draw(img)
    # a rail seen from its end: the end face an upright rectangle, its other faces going on up and right
    d.rectangle([300, 400, 380, 520], outline=0, width=3)
    d.line([(300, 400), (600, 200), (680, 200), (680, 320), (380, 520)], fill=0, width=3)
    d.line([(380, 400), (680, 200)], fill=0, width=3)
    d.line([(320, 470), (360, 470)], fill=0, width=3)  # a screw's tip going into the end face
    # a detail frame, holding a drawing and sending out one leader
    d.rectangle([700, 600, 950, 850], outline=0, width=3)
    leg(d, (820, 830), length=180)
    d.line([(700, 700), (500, 760)], fill=0, width=2)
    g = grey(img)
    face, detail = (Container(FRAME, b, ((b[0] + b[2]) / 2, (b[1] + b[3]) / 2), 0.0)
                    for b in ((300.0, 400.0, 380.0, 520.0), (700.0, 600.0, 950.0, 850.0)))
    grow = 1.0 * DPI / 25.4
    assert blanks([face, detail], (), g, DPI) == [(700 - grow, 600 - grow, 950 + grow, 850 + grow)]
