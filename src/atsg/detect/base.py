"""What every detector shares: the protocol it follows and the inputs a factory may draw on."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from ..catalog import Catalog
from ..ingest.model import InstructionImage
from ..model import Detection


class Detector(Protocol):
    """A detector: an instruction image in, its detections out (in reading order). Detectors are
    picklable, so that ``--jobs N`` can hand one to each worker process."""

    def __call__(self, image: InstructionImage) -> tuple[Detection, ...]: ...

    def check(self, images: list[InstructionImage]) -> list[str]:
        """Return warnings about the detector's inputs against these images, before any is detected;
        raise when they cannot be used at all."""
        ...

    def single_threaded(self) -> None:
        """Use one thread from now on (each ``--jobs`` worker process then uses one core)."""
        ...


class DetectorBase:
    """What a detector that needs neither does: no warnings before detecting, nothing to set for one thread."""

    def check(self, images: list[InstructionImage]) -> list[str]:
        return []

    def single_threaded(self) -> None:
        return None


@dataclass(frozen=True, slots=True)
class DetectorInput:
    """What a detector is made from: the catalog (and its file, which template paths are relative to),
    an ONNX ``model``, a ``labels`` file or folder, the ``classes`` list a YOLO txt folder needs, and a
    score ``threshold`` overriding the detector's own."""

    catalog: Catalog
    catalog_path: Path | None = None
    model: Path | None = None
    labels: Path | None = None
    classes: Path | None = None
    threshold: float | None = None

    @property
    def catalog_dir(self) -> Path:
        return self.catalog_path.parent if self.catalog_path is not None else Path(".")
