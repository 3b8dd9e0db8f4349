"""Detectors: an instruction image in, ``Detection(label, score, box)`` values out, in reading order.

    template   (default, training-free) the catalog's template images, chamfer-matched over scales
               and right-angle poses (:mod:`.template`, :mod:`.chamfer`)
    onnx       a YOLO-family detector exported to ONNX (v5, v8, 11 layouts), run by onnxruntime
    labels     detections someone already has: our JSON, COCO, YOLO txt, labelme

``DETECTORS`` maps each name to its factory, which checks its inputs at once (a missing template,
an ONNX that is not a detector, a label no catalog type answers to: a one-line error) and returns
a picklable detector. :func:`.pool.detect_all` runs one over many images, in parallel if asked.
The template detector's settings, per stage and in millimetres on the page, are :class:`.config.DetectorConfig`.
"""

from __future__ import annotations

from collections.abc import Callable

from . import labels, onnx, template
from .base import Detector, DetectorInput
from .config import DetectorConfig
from .pool import detect_all

DETECTORS: dict[str, Callable[[DetectorInput], Detector]] = {
    "template": template.create,
    "onnx": onnx.create,
    "labels": labels.create,
}

__all__ = ["DETECTORS", "Detector", "DetectorConfig", "DetectorInput", "detect_all"]
