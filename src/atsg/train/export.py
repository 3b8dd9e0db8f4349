"""A trained network to ONNX bytes in the YOLOv8 layout, its class names in the model's metadata.

The metadata carries what :mod:`atsg.detect.onnx` reads from any YOLO export (``names``, ``task``,
``imgsz``) and ``atsg_classes``, the catalog types in class order, by which that detector knows a model
made by ``atsg train`` and holds it to its catalog. The legacy TorchScript exporter (``dynamo=False``)
needs only the ``onnx`` package.
"""

from __future__ import annotations

import io
import json
import warnings

import onnx
import torch

from .net import STRIDE, Exported, Net

OPSET = 17


def onnx_bytes(net: Net, classes: tuple[str, ...], size: tuple[int, int], info: dict[str, str] | None = None) -> bytes:
    """Return the ONNX model of ``net`` for inputs of ``size`` = (W, H), ``classes`` in its metadata."""
    w, h = size
    exported = Exported(net).eval()
    buf = io.BytesIO()
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # the legacy exporter, chosen on purpose
        # The legacy exporter writes to a file object too, though its hints name only paths.
        torch.onnx.export(exported, (torch.zeros(1, 3, h, w),), buf,  # type: ignore[arg-type]
                          input_names=["images"], output_names=["output0"], opset_version=OPSET, dynamo=False)
    model = onnx.load_from_string(buf.getvalue())
    meta = {"names": str(dict(enumerate(classes))), "task": "detect", "imgsz": str([h, w]), "stride": str(STRIDE),
            "atsg_classes": json.dumps(list(classes)), "author": "atsg train"}
    meta.update(info or {})
    del model.metadata_props[:]
    for key, value in meta.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, value
    return bytes(model.SerializeToString())
