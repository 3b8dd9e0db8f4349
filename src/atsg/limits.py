"""Every size limit atsg puts on its inputs, named once, with the figure each was chosen from.

Manuals, catalogs and manifests come from other people; without limits a 553-byte PDF asks for 5 GB of
pixels and ``count: 1000000000`` for 6 GB of units. Each limit is far above what any real manual needs
(the three IKEA manuals in ``shared/real-manuals``: 8 pages, at most 16 of one part, 5 inventory
items) and above the largest generated manual of the benchmarks (``benchmarks/build_scale.py`` at
10,000 images: 8,465 part types, 99,962 parts, 53,054 of one fastener, 114,778 detections, at most 14
per image; its atsg.json is 136 MB), so that every real manual fits with room to spare and the
benchmarks still run. Past a limit, the reader raises :class:`LimitError`: one line naming the limit.
"""

from __future__ import annotations

from .errors import FileFormatError

MB = 2**20

# --- bytes of a file ----------------------------------------------------------------------------------
TEXT_BYTES = 64 * MB
"""A YAML or text input (catalog, manifest, cell, product, class list). The benchmark's 8,465-type
catalog is 0.5 MB; a real catalog a few kB."""
JSON_BYTES = 24 * MB
"""A JSON input from elsewhere (detections, labels, truth): the benchmark's detections of 10,000 images
are 8 MB, and DETECTIONS_PER_FILE with boxes is under 20 MB. Parsed JSON can take 30x its bytes
(``[],`` repeated: 33 MB made 1 GB), so this cap is what keeps a hostile file under 1 GB."""
GRAPH_BYTES = 512 * MB
"""atsg's own atsg.json and plan.json, read back by ``atsg plan``, ``tables`` and ``report``: the
benchmark's atsg.json at 99,962 parts is 136 MB. A file this large takes more than 1 GB to read."""
IMAGE_BYTES = 256 * MB
"""A page image or template (PNG/JPEG). An A4 page at 600 dpi is at most 104 MB of raw RGB."""
PDF_BYTES = 1024 * MB
"""A PDF manual. The real IKEA manuals are 0.4-1.1 MB; a scanned 100-page manual some 100 MB."""

MODEL_BYTES = 2048 * MB
"""An ONNX model (``--detector onnx``): YOLO models are 10-300 MB."""

# --- structure ----------------------------------------------------------------------------------------
YAML_NESTING = 100
"""Levels of nested mappings and lists in a YAML file; ours have at most 6."""
YAML_VALUES = 5_000_000
"""Values of a YAML file, each use of an alias counted again (a "billion laughs" file of 1 kB names a
billion): 70x the benchmark's catalog (about 70,000)."""
JSON_NESTING = 1024
"""Levels of nesting in a JSON file: orjson's own limit (it reads every JSON file first); ours have at
most 6. A lower one would cost a walk over every value of a 136 MB atsg.json."""

# --- counts -------------------------------------------------------------------------------------------
CATALOG_TYPES = 50_000
"""Part types in a catalog: 6x the benchmark's 8,465 (a real manual: 3-20)."""
CATALOG_PARTS = 200_000
"""Parts in the finished product (a type's ``count``, and the sum of all counts): 2x the benchmark's
99,962 (a real manual: under 100). Pass 2 makes a unit for every part the drawings miss, so this bounds
the build's memory (360 MB at 100,000 parts)."""
DETECTIONS_PER_IMAGE = 10_000
"""Detections in one image: 700x the benchmark's 14 (a real step shows under 50 parts)."""
DETECTIONS_PER_FILE = 250_000
"""Detections in one file: 2x the benchmark's 114,778. Pass 1 makes a unit of each before pass 2
removes the extra ones, so this too bounds the build's memory."""
IMAGES_PER_FILE = 200_000
"""Images in one detections file: 20x the benchmark's 10,001."""
PDF_PAGES = 2_000
"""Pages of one PDF: the longest IKEA manuals have about 100; the real ones here 8."""
PAGE_PIXELS = 64_000_000
"""Pixels of one page or image at the chosen dpi: an A4 page at 600 dpi is 34.8 million, A3 at 500 dpi
48 million (the default, 150 dpi, gives 2.2 million for A4). Also Pillow's decompression-bomb limit."""
MAX_DPI = 600
"""Resolution a PDF page is rendered at, from ``--dpi`` or a manifest's ``dpi``."""
SYNTH_PARTS = 2_000
"""Part instances in a product description for ``atsg synth``: the bundled ones have 14-34."""
NAME_BYTES = 200
"""UTF-8 bytes of a name as a file name, before its suffix (most file systems allow 255)."""

# --- numbers ------------------------------------------------------------------------------------------
NUMBER = 1e12
"""Magnitude of any number in a YAML file (and in a JSON file the json module reads): above the exact
integers of a double (2**53 = 9e15) arithmetic silently loses units. The largest real figures: page
coordinates (under 30,000 px at 600 dpi on A0), durations (under 100 s), counts (53,054)."""
COORDINATE = 1e7
"""Magnitude of a box coordinate or region, in pixels (or normalised): 300x an A0 page at 600 dpi."""
DURATION_S = 86_400.0
"""Seconds of one motion, tool change, pick, move or release in a cell: a day (real ones: 1-30 s)."""


class LimitError(FileFormatError):
    """An input past one of the limits above; the message names the limit and the figure."""


def check(value: float, limit: float, what: str) -> None:
    """Raise :class:`LimitError` when ``value`` exceeds ``limit``: ``what`` says what was counted."""
    if value > limit:
        raise LimitError(f"{what}: {_figure(value)} is over atsg's limit of {_figure(limit)}")


def _figure(x: float) -> str:
    if isinstance(x, int) or float(x).is_integer():
        return f"{int(x):,}"
    return f"{x:g}"
