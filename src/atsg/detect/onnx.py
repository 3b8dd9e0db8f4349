"""The ``onnx`` detector: any YOLO-family detector exported to ONNX, run with ``onnxruntime``.

The user trains the model wherever they like (or with ``atsg train``); we only run it. Class names
come from the model's metadata (``names``, as Ultralytics and YOLOv5 exports write it) or, without it,
from the catalog's part types in catalog order. Either way each name must be a catalog label, and the
number of names must match the model's output. A model made by ``atsg train`` (metadata
``atsg_classes``) was made for one catalog: its classes must be that catalog's types, in order. Anything
else is a one-line :class:`DetectorError` naming the first mismatch.
"""

from __future__ import annotations

import ast
import json
from pathlib import Path
from typing import Any

import onnxruntime as ort

from ..catalog import Catalog
from ..errors import AtsgError, DetectorError
from ..ingest.model import InstructionImage
from ..io import inputs
from ..limits import MODEL_BYTES
from ..model import Detection
from .base import DetectorBase, DetectorInput
from .nms import reading_order
from .yolo import decode, layout, letterbox

DEFAULT_SIZE = 640
DEFAULT_THRESHOLD = 0.25


def _session(path: Path, threads: int) -> ort.InferenceSession:
    options = ort.SessionOptions()
    if threads:
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
    options.log_severity_level = 3
    try:
        inputs.checked(path, MODEL_BYTES, what="ONNX model")  # a FIFO or /dev/zero is refused, not read
    except AtsgError as exc:
        raise DetectorError(exc.message, path) from None
    try:
        return ort.InferenceSession(str(path), sess_options=options, providers=["CPUExecutionProvider"])
    except Exception as exc:  # onnxruntime raises its own types for every kind of bad file
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DetectorError(f"not a readable ONNX model ({first[:160]})", path) from None


def metadata_names(meta: dict[str, str]) -> list[str] | None:
    """Return the class names an export wrote into the model's metadata, in class order, if any."""
    raw = meta.get("names")
    if raw is None:
        return None
    try:
        value: Any = ast.literal_eval(raw)
    except (ValueError, SyntaxError):
        return None
    if isinstance(value, dict):
        return [str(value[k]) for k in sorted(value)]
    if isinstance(value, list | tuple):
        return [str(v) for v in value]
    return None


def _input_size(shape: list[Any], meta: dict[str, str], path: Path) -> tuple[int, int]:
    if len(shape) != 4 or (isinstance(shape[1], int) and shape[1] != 3):
        raise DetectorError(f"not an image detector: its input has shape {shape}, not (1, 3, height, width)", path)
    size = DEFAULT_SIZE
    if "imgsz" in meta:
        try:
            parsed = ast.literal_eval(meta["imgsz"])
            size = int(parsed[0] if isinstance(parsed, list | tuple) else parsed)
        except (ValueError, SyntaxError, TypeError, IndexError):
            pass
    h = shape[2] if isinstance(shape[2], int) and shape[2] > 0 else size
    w = shape[3] if isinstance(shape[3], int) and shape[3] > 0 else size
    return int(w), int(h)


class OnnxDetector(DetectorBase):
    """A YOLO ONNX model and the catalog types its classes stand for."""

    def __init__(self, path: Path, names: tuple[str, ...], size: tuple[int, int], kind: str,
                 threshold: float = DEFAULT_THRESHOLD, threads: int = 0) -> None:
        self.path = path
        self.names = names
        self.size = size
        self.kind = kind
        self.threshold = threshold
        self.threads = threads
        self._session: ort.InferenceSession | None = None

    def __getstate__(self) -> dict[str, Any]:  # a session does not pickle: each process opens its own
        return {k: v for k, v in self.__dict__.items() if k != "_session"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._session = None

    def single_threaded(self) -> None:
        """Run inference on one thread (each ``--jobs`` worker process then uses one core)."""
        self.threads = 1
        self._session = None

    def __call__(self, image: InstructionImage) -> tuple[Detection, ...]:
        if self._session is None:
            self._session = _session(self.path, self.threads)
        session = self._session
        tensor, fit = letterbox(image.pixels, self.size)
        inp = session.get_inputs()[0]
        if "float16" in inp.type:
            tensor = tensor.astype("float16")
        output = session.run(None, {inp.name: tensor})[0]
        found = decode(output, self.kind, len(self.names), fit, threshold=self.threshold)
        return reading_order(Detection(self.names[c], round(min(1.0, max(0.0, s)), 4),
                                       (round(b[0], 1), round(b[1], 1), round(b[2], 1), round(b[3], 1)))
                             for c, s, b in found)


def _resolve(names: list[str], catalog: Catalog, path: Path) -> tuple[str, ...]:
    out: list[str] = []
    for i, name in enumerate(names):
        try:
            out.append(catalog.resolve(name))
        except AtsgError:
            raise DetectorError(f"model class {i} {name!r} is not a part type or alias of the catalog", path) from None
    return tuple(out)


def check_trained(meta: dict[str, str], catalog: Catalog, path: Path) -> None:
    """Raise :class:`DetectorError` naming the first mismatch when a model made by ``atsg train`` was
    made for other part types than ``catalog``'s (in the catalog's order)."""
    raw = meta.get("atsg_classes")
    if raw is None:
        return
    try:
        classes = [str(c) for c in json.loads(raw)]
    except (ValueError, TypeError):
        raise DetectorError("its atsg_classes metadata is not a JSON list of class names", path) from None
    types = list(catalog.names)
    for i, (have, want) in enumerate(zip(classes, types, strict=False)):
        if have != want:
            raise DetectorError(f"the model's classes do not match the catalog: class {i} is {have!r}, "
                                f"the catalog's type {i} is {want!r}", path)
    if len(classes) != len(types):
        extra = (f"the model has class {classes[len(types)]!r} beyond them" if len(classes) > len(types)
                 else f"the model has no class for {types[len(classes)]!r}")
        raise DetectorError(f"the model's classes do not match the catalog: {extra}", path)


def create(config: DetectorInput) -> OnnxDetector:
    """Open the ONNX model of ``config`` and check that it is a YOLO detector whose classes are the
    catalog's; raise :class:`DetectorError` naming the file otherwise."""
    if config.model is None:
        raise DetectorError("the onnx detector needs --model MODEL.onnx")
    path = config.model
    if not path.is_file():
        raise DetectorError("no such file", path)
    session = _session(path, 1)
    meta = dict(session.get_modelmeta().custom_metadata_map)
    task = meta.get("task")
    if task is not None and task != "detect":
        raise DetectorError(f"not a detector: the model's task is {task!r}", path)
    check_trained(meta, config.catalog, path)
    size = _input_size(list(session.get_inputs()[0].shape), meta, path)
    outputs = session.get_outputs()
    if not outputs:
        raise DetectorError("not a detector: the model has no output", path)
    shape = tuple(d if isinstance(d, int) and d > 0 else 1 for d in outputs[0].shape)
    names = metadata_names(meta)
    source = "its metadata" if names is not None else "the catalog"
    names = names if names is not None else list(config.catalog.names)
    try:
        kind = layout(shape, len(names))
    except DetectorError as exc:
        raise DetectorError(f"{exc.message} (class names from {source})", path) from None
    threshold = config.threshold if config.threshold is not None else DEFAULT_THRESHOLD
    return OnnxDetector(path, _resolve(names, config.catalog, path), size, kind, threshold)
