"""Detectors: an instruction image in, ``Detection(label, score, box)`` values out, in reading order.

    template   (default, training-free) the catalog's template images, chamfer-matched over scales
               and right-angle poses (:mod:`.template`, :mod:`.chamfer`)
    onnx       a YOLO-family detector exported to ONNX (v5, v8, 11 layouts), run by onnxruntime
    labels     detections someone already has: our JSON, COCO, YOLO txt, labelme

``DETECTORS`` (:mod:`.registry`) maps each name to its :class:`~.registry.DetectorSpec`, whose ``create``
checks its inputs at once (a missing template, an ONNX that is not a detector, a label no catalog type
answers to: a one-line error) and returns a picklable detector. :func:`.pool.detect_all` runs one over
many images, in parallel if asked.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .registry import DETECTOR_NAMES, DETECTORS, Capabilities, DetectorSpec

if TYPE_CHECKING:
    from .base import Detector, DetectorBase, DetectorInput
    from .pool import detect_all

# The registry is light (the CLI builds its help from it); the rest loads numpy and OpenCV when first used.
_LAZY = {"Detector": "base", "DetectorBase": "base", "DetectorInput": "base", "detect_all": "pool"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["DETECTORS", "DETECTOR_NAMES", "Capabilities", "Detector", "DetectorBase", "DetectorInput",
           "DetectorSpec", "detect_all"]
