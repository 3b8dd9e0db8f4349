"""Synthetic assembly manuals with ground truth, for tests, the demo and benchmarks.

    product = read_product("office-chair")          # a bundled product, or a YAML file
    manual = synthesize(product, seed=0, dpi=150)     # pages, placed images, truth, catalog
    manual = LAYOUTS["ikea"](product, seed=0, dpi=150)  # the same product drawn as flat-pack manuals are
    write_manual(manual, "out/chair")                 # manual.pdf, pages/, catalog.yaml, templates/, truth

The pipeline, one module per stage: :mod:`.product` (the YAML schema) -> :mod:`.scene` (playing the
steps: what each shows, the true units) -> :mod:`.stepimage` (one instruction image: :mod:`.camera`,
:mod:`.draw` over :mod:`.shapes` and :mod:`.geometry`, marks from :mod:`.overlay`) -> :mod:`.manual`
(the parts list and the pages) -> :mod:`.truth` (truth.json, truth detections, the catalog). Only
:mod:`.writer` touches files. ``LAYOUTS`` names the page layouts: ``line`` (:mod:`.manual`: a parts list,
steps between white gutters) and ``ikea`` (:mod:`.ikea`: cover, pictograms, an inventory of hardware with
counts and article numbers, numbered steps with callouts and "2x" marks; its truth also in the real
manuals' schema, :mod:`.ikea_truth`).
"""

from __future__ import annotations

from collections.abc import Callable

from .ikea import synthesize_ikea
from .manual import SynthManual, synthesize
from .product import Product, parse_product
from .truth import truth_detections, truth_json, truth_manual
from .writer import bundled_products, read_product, write_manual

LAYOUTS: dict[str, Callable[..., SynthManual]] = {"line": synthesize, "ikea": synthesize_ikea}

__all__ = [
    "LAYOUTS",
    "Product",
    "SynthManual",
    "bundled_products",
    "parse_product",
    "read_product",
    "synthesize",
    "synthesize_ikea",
    "truth_detections",
    "truth_json",
    "truth_manual",
    "write_manual",
]
