"""The detectors by name, with what each can do: light enough for the CLI to build its help from.

A detector module is imported only when its detector is made (:meth:`DetectorSpec.create`): OpenCV
and onnxruntime load then, not when ``atsg --help`` or another command starts.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .base import Detector, DetectorInput


@dataclass(frozen=True, slots=True)
class Capabilities:
    """What a detector declares about itself. ``templates``: it sees only the parts whose template images
    the catalog gives (a part without one gets a warning before the run)."""

    templates: bool = False


@dataclass(frozen=True, slots=True)
class DetectorSpec:
    """A registered detector: its module (which has ``create(DetectorInput) -> Detector``), its one-line
    description for ``--help``, and its capabilities."""

    name: str
    module: str
    summary: str
    capabilities: Capabilities = Capabilities()

    def create(self, config: DetectorInput) -> Detector:
        """Return the detector made from ``config``; its factory checks the inputs at once (one-line errors)."""
        made: Detector = importlib.import_module(self.module).create(config)
        return made


DETECTORS: dict[str, DetectorSpec] = {
    "template": DetectorSpec("template", "atsg.detect.template", "the catalog's template images, chamfer-matched",
                             Capabilities(templates=True)),
    "onnx": DetectorSpec("onnx", "atsg.detect.onnx", "a YOLO v5/v8/11 model exported to ONNX (--model)"),
    "labels": DetectorSpec("labels", "atsg.detect.labels", "detections someone already has (--labels)"),
}
DETECTOR_NAMES = tuple(DETECTORS)
