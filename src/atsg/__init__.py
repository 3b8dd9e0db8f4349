"""atsg: Assembly Task Sequence Graphs from graphical assembly instruction manuals.

The curated API::

    import atsg
    catalog = atsg.load_catalog("catalog.yaml")
    manual = atsg.load_detections("detections.json", catalog)
    graph = atsg.build(catalog, manual)           # a frozen atsg.Atsg
    g = atsg.to_networkx(graph)                  # for your own graph algorithms
"""

from __future__ import annotations

from .catalog import ActionRule, Catalog, PartType, parse_catalog
from .errors import AtsgError
from .gcpause import collector_paused
from .graph import to_networkx
from .io.catalog import read_catalog as load_catalog
from .io.detections import parse_detections
from .io.detections import read_detections as load_detections
from .method import build as _build
from .model import Atsg, Detection, Image, Manual, Node, Unit

__version__ = "0.1.0"

# The public entry point pauses the cyclic collector (see atsg.gcpause); atsg.method.build, the pure
# function it calls, leaves the collector alone.
build = collector_paused()(_build)

__all__ = [
    "ActionRule",
    "Atsg",
    "AtsgError",
    "Catalog",
    "Detection",
    "Image",
    "Manual",
    "Node",
    "PartType",
    "Unit",
    "__version__",
    "build",
    "load_catalog",
    "load_detections",
    "parse_catalog",
    "parse_detections",
    "to_networkx",
]
