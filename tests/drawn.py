"""Tiny drawn pages for the readers of atsg.read: labels in Pillow's own font (no system font needed),
turned to any angle, on white."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

DPI = 150.0
Grey = npt.NDArray[np.uint8]


def font(px: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    return ImageFont.load_default(size=px)


def label(text: str, px: int, angle: float = 0.0, stroke: int = 0) -> Image.Image:
    """Return ``text`` drawn black on white, ``px`` high, turned ``angle`` degrees counter-clockwise."""
    f = font(px)
    box = ImageDraw.Draw(Image.new("L", (1, 1))).textbbox((0, 0), text, font=f, stroke_width=stroke)
    img = Image.new("L", (int(box[2]) + 20, int(box[3]) + 20), 255)
    ImageDraw.Draw(img).text((10, 10), text, font=f, fill=0, stroke_width=stroke, stroke_fill=0)
    return img.rotate(angle, expand=True, fillcolor=255) if angle else img


def page(size: tuple[int, int] = (1240, 1754)) -> Image.Image:
    return Image.new("L", size, 255)


def paste(canvas: Image.Image, img: Image.Image, at: tuple[int, int]) -> tuple[int, int, int, int]:
    """Paste ``img`` (dark on white) at ``at`` and return its box."""
    region = canvas.crop((at[0], at[1], at[0] + img.width, at[1] + img.height))
    canvas.paste(Image.fromarray(np.minimum(np.asarray(region), np.asarray(img))), at)
    return at[0], at[1], at[0] + img.width, at[1] + img.height


def grey(canvas: Image.Image) -> Grey:
    return np.asarray(canvas, dtype=np.uint8).copy()
