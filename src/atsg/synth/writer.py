"""The generator's files: reading a product description, writing a generated manual's folder.

    DIR/manual.pdf                  every page, losslessly
    DIR/pages/page-001.png ...      the same pages as PNG
    DIR/catalog.yaml                the product's catalog, ``templates:`` per part
    DIR/templates/<type>.png        each part's drawing cut from the parts-list page
    DIR/truth.json                  the ground truth (see :mod:`atsg.synth.truth`)
    DIR/truth-detections.json       what a perfect detector reports, in the detections format
    DIR/manual.json                 (ikea layout) the truth in the real manuals' schema (see ikea_truth)
    DIR/geometry.yaml, DIR/meshes/  the product's 3D description for ``atsg sim`` (the caller's ``extra``)

Everything is staged and moved into place at the end (:class:`~atsg.io.files.AtomicDir`), so a
failure leaves ``DIR`` as it was.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import yaml
from PIL import Image

from ..errors import AtsgError
from ..io.files import AtomicDir, read_yaml, write_files
from ..io.guard import file_name
from .ikea_truth import manual_truth
from .manual import SynthManual
from .pdf import pdf_bytes
from .product import Product, parse_product
from .scene import play
from .truth import catalog_data, template_images, truth_detections, truth_json

PRODUCTS = Path(__file__).with_name("products")


def bundled_products() -> dict[str, Path]:
    """Return the product descriptions shipped with atsg, by name."""
    return {p.stem: p for p in sorted(PRODUCTS.glob("*.yaml"))}


def read_product(path: str | Path) -> Product:
    """Read and check the product description at ``path`` (a file, or the name of a bundled product);
    every fault is raised naming the file."""
    p = Path(path)
    if not p.exists() and str(path) in bundled_products():
        p = bundled_products()[str(path)]
    data = read_yaml(p)
    try:
        product = parse_product(data)
        play(product)  # refuse steps that cannot be assembled before anything is drawn
    except AtsgError as exc:
        raise exc.with_path(p) from None
    return product


def _png(img: Image.Image, dpi: int) -> bytes:
    buf = io.BytesIO()
    img.save(buf, format="PNG", optimize=True, dpi=(dpi, dpi))  # the detector sizes templates by it
    return buf.getvalue()


def manual_files(m: SynthManual) -> dict[str, bytes]:
    """Return every file of the manual's folder, by relative path."""
    texts = m.record.text if m.record is not None and m.record.text_layer else None
    files: dict[str, bytes] = {"manual.pdf": pdf_bytes(m.pages, m.dpi, texts)}
    for i, page in enumerate(m.pages, start=1):
        files[f"pages/page-{i:03d}.png"] = _png(page, m.dpi)
    names: dict[str, str] = {}
    for kind, img in template_images(m).items():
        names[kind] = f"templates/{file_name(kind, '.png')}"  # a part type named "../x" stays inside
        files[names[kind]] = _png(img, m.dpi)
    files["catalog.yaml"] = yaml.safe_dump(catalog_data(m, names), sort_keys=False).encode()
    files["truth.json"] = (json.dumps(truth_json(m), indent=1) + "\n").encode()
    files["truth-detections.json"] = (json.dumps(truth_detections(m), indent=1) + "\n").encode()
    if m.record is not None:
        files["manual.json"] = (json.dumps(manual_truth(m), indent=1) + "\n").encode()
    return files


def write_manual(m: SynthManual, out: str | Path, extra: dict[str, bytes] | None = None) -> list[str]:
    """Write the manual's folder ``out`` atomically, with the ``extra`` files; return the relative paths written."""
    files = {**manual_files(m), **(extra or {})}
    with AtomicDir(out) as stage:
        write_files(stage, files)
    return list(files)
