"""``atsg train``: a compact single-stage detector for one product's part types, trained here from
scratch on images made here with exact labels, exported to ONNX for ``atsg run --detector onnx``.

    samples    a product with a 3D description: its steps drawn by atsg synth (views widened)
    paste      a product known by its catalog's templates only: copy-paste synthesis among clutter
    targets    letterboxed inputs as at run time, CenterNet targets on the stride-8 grid
    net        the network (PyTorch) and its YOLOv8-layout wrapper for export
    loop       the training loop; metrics: mAP@0.5; export: ONNX bytes with the class names

PyTorch is an optional extra (``pip install 'atsg[train]'``); running a trained model needs only
onnxruntime. Only :mod:`atsg.cli.train_cmd` touches files.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable, Mapping, Sequence

from ..catalog import Catalog
from ..errors import InputError
from ..synth.product import Product
from .paste import paste_samples
from .samples import Grey, Sample, synth_samples

EXTRA = "train"
TRAIN_IMAGES = 150  # instruction images drawn to train on (about), and a tenth as many to validate on
PASTED = 800
TRAIN_DPI = 100  # steps drawn for training: the network sees them scaled down further, so this loses
# nothing, and drawing takes half the time it takes at 150 dpi
SEED_BASE = 10_000  # manuals drawn for training take seeds from here: far from the seeds benchmarks test on


class TrainingUnavailable(InputError):
    """Training asked of an installation without PyTorch."""


def require_torch() -> None:
    """Raise :class:`TrainingUnavailable` (saying which extra to install) when PyTorch is missing."""
    if importlib.util.find_spec("torch") is None or importlib.util.find_spec("onnx") is None:
        raise TrainingUnavailable(f"atsg train needs PyTorch and onnx: pip install 'atsg[{EXTRA}]'")


def synth_data(product: Product, catalog: Catalog, seed: int, images: int = TRAIN_IMAGES,
               done: Callable[[], None] | None = None) -> tuple[list[Sample], list[Sample]]:
    """Return (training, validation) samples of ``product``'s drawn steps, from disjoint manual seeds.

    Raises :class:`InputError` when the product's part types are not the catalog's."""
    if set(product.parts) != set(catalog.names):
        extra = sorted(set(product.parts) ^ set(catalog.names))[0]
        where = "the product" if extra in product.parts else "the catalog"
        raise InputError(f"the product {product.name!r} and the catalog differ: only {where} has {extra!r}")
    manuals = max(2, math.ceil(images / max(1, len(product.steps))))
    base = SEED_BASE + 1000 * seed
    train = synth_samples(product, catalog.names, range(base, base + manuals), TRAIN_DPI, done)
    val = synth_samples(product, catalog.names, range(base + manuals, base + manuals + max(1, manuals // 10)),
                        TRAIN_DPI, done)
    return train, val


def pasted_data(templates: Mapping[str, Sequence[Grey]], catalog: Catalog, seed: int,
                images: int = PASTED) -> tuple[list[Sample], list[Sample]]:
    """Return (training, validation) sheets of the catalog's templates pasted among clutter."""
    by_class = {i: templates[n] for i, n in enumerate(catalog.names) if templates.get(n)}
    missing = [n for n in catalog.names if not templates.get(n)]
    if missing:
        raise InputError(f"part type {missing[0]!r} has no template image to train on (give it 'templates:', "
                         "or train from a product description with --product)")
    base = SEED_BASE + 1000 * seed
    return paste_samples(by_class, images, base), paste_samples(by_class, max(8, images // 10), base + 1)
