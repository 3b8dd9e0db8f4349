"""Decoding YOLO-family detector outputs: letterboxing, the v5 and v8/11 output layouts, NMS.

    v5:      (1, N, 5 + nc)   rows of cx, cy, w, h, objectness, class scores; score = obj * class
    v8, 11:  (1, 4 + nc, N)   columns of cx, cy, w, h, class scores (no objectness)
    v8 (transposed exports): (1, N, 4 + nc)

Boxes are in the letterboxed input's pixels; :func:`decode` maps them back to the image's.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from ..errors import DetectorError
from .nms import nms_by_class

Floats = npt.NDArray[np.float32]
V5, V8, V8T = "v5", "v8", "v8-transposed"
PAD = 114  # the grey Ultralytics pads with


@dataclass(frozen=True, slots=True)
class Letterbox:
    """How an image was fitted into the model's input: scaled by ``scale``, then padded."""

    scale: float
    pad_x: float
    pad_y: float
    width: int
    height: int


def letterbox(pixels: npt.NDArray[np.uint8], size: tuple[int, int]) -> tuple[Floats, Letterbox]:
    """Return the ``1 x 3 x H x W`` float input (RGB, 0..1) of an RGB image fitted into ``size`` =
    (W, H) keeping its aspect ratio, centred on grey padding, and how it was fitted."""
    h, w = pixels.shape[:2]
    tw, th = size
    r = min(tw / w, th / h)
    nw, nh = max(1, round(w * r)), max(1, round(h * r))
    resized = cv2.resize(pixels, (nw, nh), interpolation=cv2.INTER_AREA if r < 1 else cv2.INTER_LINEAR)
    px, py = (tw - nw) / 2.0, (th - nh) / 2.0
    canvas = np.full((th, tw, 3), PAD, np.uint8)
    left, top = round(px - 0.1), round(py - 0.1)
    canvas[top:top + nh, left:left + nw] = resized
    tensor = canvas.astype(np.float32).transpose(2, 0, 1)[None] / 255.0
    return np.ascontiguousarray(tensor), Letterbox(r, float(left), float(top), w, h)


def layout(shape: tuple[int, ...], classes: int) -> str:
    """Return which layout an output of ``shape`` has for a model of ``classes`` classes.

    Raises :class:`DetectorError` when the output is not a YOLO detection output, or fits another
    number of classes (the message says how many it fits)."""
    if len(shape) != 3 or shape[0] != 1:
        raise DetectorError(f"not a YOLO detector: its output has shape {list(shape)}, "
                            "not (1, 4 + classes, boxes) or (1, boxes, 5 + classes)")
    _, a, b = shape
    if a == 4 + classes and b != 4 + classes and b != 5 + classes:
        return V8
    if b == 5 + classes:
        return V5
    if b == 4 + classes:
        return V8T
    fits = a - 4 if a < b else b - 5
    if fits < 1:
        raise DetectorError(f"not a YOLO detector: its output has shape {list(shape)}")
    raise DetectorError(f"the model's output {list(shape)} is for {fits} classes, "
                        f"but {classes} class names were given")


def decode(output: Floats, kind: str, classes: int, fit: Letterbox, *, threshold: float = 0.25,
           overlap: float = 0.45) -> list[tuple[int, float, tuple[float, float, float, float]]]:
    """Return ``(class, score, box)`` per detection above ``threshold`` after per-class NMS, best
    first, boxes ``[x1, y1, x2, y2]`` in the original image's pixels (clipped to it)."""
    rows = output[0]
    if kind == V8:
        rows = rows.T
    rows = rows.astype(np.float32)
    # v5 scores a class given an object; v8 and 11 score the class outright.
    cls_scores = rows[:, 5:5 + classes] * rows[:, 4:5] if kind == V5 else rows[:, 4:4 + classes]
    if len(rows) == 0:
        return []
    cls = np.argmax(cls_scores, axis=1)
    score = cls_scores[np.arange(len(rows)), cls]
    keep = score >= threshold
    rows, cls, score = rows[keep], cls[keep], score[keep]
    cx, cy, bw, bh = rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3]
    boxes = np.stack([cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2], axis=1)
    boxes[:, [0, 2]] = (boxes[:, [0, 2]] - fit.pad_x) / fit.scale
    boxes[:, [1, 3]] = (boxes[:, [1, 3]] - fit.pad_y) / fit.scale
    boxes[:, [0, 2]] = boxes[:, [0, 2]].clip(0, fit.width)
    boxes[:, [1, 3]] = boxes[:, [1, 3]].clip(0, fit.height)
    boxes = boxes.astype(np.float32)
    kept = nms_by_class(boxes, score.astype(np.float32), [int(c) for c in cls], overlap)
    return [(int(cls[i]), float(score[i]), (float(boxes[i, 0]), float(boxes[i, 1]), float(boxes[i, 2]),
                                            float(boxes[i, 3])))
            for i in kept if boxes[i, 2] > boxes[i, 0] and boxes[i, 3] > boxes[i, 1]]
