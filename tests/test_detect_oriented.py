"""The oriented rescoring's early rejection (:mod:`atsg.detect.oriented`) on tiny drawings made here: the
coverage bound holds, a rejected placement could not have won, the gathered coverage and precision are those
of the dense maps, and the search finds a part where the exhaustive scoring of every placement does."""

from __future__ import annotations

import itertools

import numpy as np

from atsg.detect.oriented import oriented_at, oriented_cover, oriented_lines, oriented_ring, score_bound
from atsg.detect.search import Scene, cached_pose
from tests.test_detect import FAST, detector, draw, paste


def _scene() -> tuple[Scene, tuple[int, int, int, int]]:
    canvas = np.full((240, 340), 255, np.uint8)
    box = paste(canvas, draw("plate"), 60, 40)
    paste(canvas, draw("wheel"), 230, 110)  # clutter beside it
    return Scene(np.pad(canvas, 8, constant_values=255), FAST), box


def test_the_score_never_exceeds_the_bound_of_its_coverage() -> None:
    scene, _ = _scene()
    det = detector()
    t = det.templates[0]  # the plate
    pose = cached_pose({}, t, FAST.chamfer.scales.index(1.0), (0, False), 1, scene)
    assert pose is not None
    ph, pw = pose.shape
    h, w = scene.ink.shape
    seen = 0
    for y in range(0, h - ph, 7):
        for x in range(0, w - pw, 7):
            cover = oriented_cover(scene, pose, x, y)
            s = oriented_at(scene, pose, x, y)
            assert 0.0 <= s <= score_bound(cover) + 1e-9
            seen += s > 0
    assert seen > 10  # the bound was checked where something scored, not only on white
    assert score_bound(0.0) == 0.0 and score_bound(1.0) == 1.0 and score_bound(0.5) < 0.7


def test_a_rejected_placement_returns_its_bound_below_what_it_had_to_beat_and_the_rest_score_as_before() -> None:
    scene, _ = _scene()
    t = detector().templates[0]
    pose = cached_pose({}, t, FAST.chamfer.scales.index(1.0), (0, False), 1, scene)
    assert pose is not None
    ph, pw = pose.shape
    h, w = scene.ink.shape
    rejected = kept = 0
    for y in range(0, h - ph, 5):
        for x in range(0, w - pw, 5):
            full = oriented_at(scene, pose, x, y)
            quick = oriented_at(scene, pose, x, y, beat=0.5)
            if quick == full:
                kept += 1
            else:
                rejected += 1
                assert full <= quick < 0.5
    assert rejected > 0 and kept > 0


def test_the_coarse_to_fine_search_finds_the_part_where_exhaustive_scoring_peaks() -> None:
    scene, (x0, y0, _, _) = _scene()
    det = detector()
    plates = [hit for hit in det.hits(scene) if det.templates[hit.template].label == "plate"]
    top = max(plates, key=lambda hit: hit.score)
    assert top.scale == 1.0 and top.pose == (0, False)  # drawn as the template is
    pose = cached_pose({}, det.templates[0], FAST.chamfer.scales.index(1.0), top.pose, 1, scene)
    assert pose is not None
    # Every placement within 12 pixels of where the plate was drawn (the scene is padded by 8).
    bx, by = x0 + 8 - pose.pad, y0 + 8 - pose.pad
    best = max((oriented_at(scene, pose, x, y), x, y) for y in range(by - 12, by + 13) for x in range(bx - 12, bx + 13))
    assert abs(top.box[0] - pose.pad - best[1]) <= 1 and abs(top.box[1] - pose.pad - best[2]) <= 1
    assert abs(top.score - best[0]) <= 0.02


def test_the_drawn_pixels_of_a_window_are_those_of_the_ink_with_their_nearest_direction_bin() -> None:
    scene, _ = _scene()
    drawn = scene.drawn()
    _, strict = scene.oriented(2.0)
    h, w = scene.ink.shape
    for x, y, ww, hh in ((0, 0, w, h), (50, 30, 90, 60), (w - 40, h - 25, 40, 25), (10, 100, 1, 1)):
        ys, xs, bins = drawn.within(x, y, ww, hh)
        want_y, want_x = np.nonzero(scene.ink[y:y + hh, x:x + ww])
        assert np.array_equal(ys, want_y + y) and np.array_equal(xs, want_x + x)  # reading order
        assert all(strict[int(b)][yy, xx] == 1.0 for yy, xx, b in zip(ys, xs, bins, strict=True))
    assert len(drawn.within(0, 0, w, h)[0]) == int(scene.ink.sum()) > 0


def test_gathered_coverage_and_precision_are_those_of_the_dense_maps() -> None:
    scene, _ = _scene()
    pose = cached_pose({}, detector().templates[0], FAST.chamfer.scales.index(1.0), (0, False), 1, scene)
    assert pose is not None
    ph, pw = pose.shape
    h, w = scene.ink.shape
    near, strict = scene.oriented(pose.tolerance)
    lines = oriented_lines(pose, FAST.chamfer)
    ring = oriented_ring(pose, FAST.chamfer)
    nothing = np.zeros(scene.ink.shape, np.float32)
    scored = 0
    for y in range(0, h - ph, 9):
        for x in range(0, w - pw, 9):
            # Coverage bin by bin, as it was gathered before.
            cover = sum(float(near[k][lines.ys[a:b] + y, lines.xs[a:b] + x].sum(dtype=np.float64))
                        for k, (a, b) in enumerate(itertools.pairwise(lines.starts))) / lines.n
            assert abs(oriented_cover(scene, pose, x, y) - cover) < 1e-9
            # Nothing claimed: the dense path scores as the gathered one.
            dense = oriented_at(scene, pose, x, y, claimed=nothing)
            assert abs(oriented_at(scene, pose, x, y) - dense) < 1e-5
            scored += dense > 0
    assert scored > 10
    win = (slice(40, 40 + ph), slice(30, 30 + pw))
    explained = sum(strict[k][win] * ring.near[k] for k in range(4))
    ys, xs, bins = scene.drawn().within(30, 40, pw, ph)
    assert abs(float(ring.near[bins, ys - 40, xs - 30].sum()) - float(explained.sum())) < 1e-3
