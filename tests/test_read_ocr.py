"""The OCR of atsg.read on tiny drawn labels: counts, articles, bold numbers, upright and turned."""

from __future__ import annotations

import pytest

from atsg.read import ocr
from atsg.read.glyphs import find_lines
from atsg.read.ocr import Recognizer
from atsg.read.words import ARTICLE, COUNT, NUMBER, classify, read_words

from .drawn import DPI, grey, label, page, paste


@pytest.fixture(scope="module")
def recognizer() -> Recognizer:
    return Recognizer()


def test_classify_shapes() -> None:
    assert classify("4x") == (COUNT, "4")
    assert classify("16X") == (COUNT, "16")
    assert classify("120938") == (ARTICLE, "120938")
    assert classify("12") == (NUMBER, "12")
    assert classify("0x") is None
    assert classify("1209381") is None
    assert classify("") is None


@pytest.mark.parametrize("angle", [0, 90, -90, 20, -25])
def test_articles_read_at_any_angle(recognizer: Recognizer, angle: float) -> None:
    canvas = page((600, 600))
    paste(canvas, label("120938", 20, angle), (200, 200))  # digits ~2.5 mm, as printed
    words = read_words(grey(canvas), DPI, recognizer)
    assert [(w.kind, w.value) for w in words] == [(ARTICLE, "120938")]


def test_counts_and_a_bold_step_number(recognizer: Recognizer) -> None:
    canvas = page((800, 600))
    paste(canvas, label("4x", 22), (100, 400))
    paste(canvas, label("16x", 22), (400, 400))
    paste(canvas, label("7", 48, stroke=3), (60, 40))  # bold, 8 mm tall: a step number
    paste(canvas, label("7", 48), (600, 40))  # the same number, light: a dimension, not a step
    words = read_words(grey(canvas), DPI, recognizer)
    assert sorted((w.kind, w.value) for w in words) == [(COUNT, "16"), (COUNT, "4"), (NUMBER, "7")]
    step = next(w for w in words if w.kind == NUMBER)
    assert step.box[0] < 300


def test_hatching_is_not_read_as_digits(recognizer: Recognizer) -> None:
    from PIL import ImageDraw

    canvas = page((600, 400))
    d = ImageDraw.Draw(canvas)
    for k in range(6):
        d.line((100 + 14 * k, 100, 110 + 14 * k, 118), fill=0, width=2)  # thread-like strokes
    assert read_words(grey(canvas), DPI, recognizer) == []


def test_glyph_lines_take_only_their_own_ink() -> None:
    canvas = page((600, 400))
    box = paste(canvas, label("108530", 16, 90), (300, 100))
    lines = find_lines(grey(canvas), DPI)
    assert len(lines) == 1
    assert abs(abs(lines[0].angle) - 90) < 1
    x1, y1, x2, y2 = lines[0].box
    assert box[0] <= x1 and x2 <= box[2] and box[1] <= y1 and y2 <= box[3]


@pytest.mark.parametrize(("text", "angle"), [("174606", 30.0), ("108271", 30.0), ("151093", -35.0)])
def test_small_turned_digits_that_touch_are_one_line(recognizer: Recognizer, text: str, angle: float) -> None:
    # 1.5 mm digits turned 30 degrees touch at the ink threshold ("4606" is one blob, twice a digit's size):
    # the blob is linked by its thickness, so the article is read whole. (That a screw's thread crests
    # across an article printed along its shank stay out of its line is held on a real manual:
    # test_read_real, Chair-agam's 106553.)
    from atsg.synth.pictograms import text as print_text

    canvas = page((400, 300))
    print_text(canvas, (150, 120), text, 12.0, angle=angle)
    words = read_words(grey(canvas), DPI, recognizer)
    assert [(w.kind, w.value) for w in words] == [(ARTICLE, text)]


def test_a_missing_model_is_one_line(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(ocr, "_MODULE", "no_such_module_here")
    with pytest.raises(ocr.OcrUnavailable, match="pip install --no-deps"):
        ocr.model_path()


@pytest.mark.parametrize(("n", "size", "dpi"), [(2, 29, 150), (2, 30, 150), (3, 31, 150), (4, 30, 150),
                                                (6, 40, 200), (8, 60, 300), (3, 60, 300)])
def test_a_large_bold_repeat_mark_is_read_whole(recognizer: Recognizer, n: int, size: float, dpi: float) -> None:
    """A "2x" printed bold and large beside a step (as the ikea layout prints it, 30 px at 150 dpi).
    Its glyphs touch, so it is one blob: its strokes are weighed against its height, not its width
    ("3x" seemed light and was not read at all). And it may lose its digit at PP-OCR's input height
    (read "x", at 0.56 or 0.84), so it is read again small, where the reading that is a label ("2x") wins
    over the surer one that is none ("x")."""
    from PIL import Image

    from atsg.synth import pictograms

    canvas = Image.new("L", (round(2 * dpi), round(1.4 * dpi)), 255)
    pictograms.text(canvas, (0.4 * dpi, 0.4 * dpi), f"{n}x", size, bold=True)
    assert [(w.kind, w.value) for w in read_words(grey(canvas), dpi, recognizer)] == [(COUNT, str(n))]
