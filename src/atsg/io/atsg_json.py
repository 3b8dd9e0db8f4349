"""``atsg.json``: the ATSG as a versioned JSON document (schema ``atsg/1``), written and read back.

The document holds every field of :class:`~atsg.model.Atsg`, so ``read(dump(x)) == x``; its shape is
pinned by ``atsg.schema.json`` beside this module (JSON Schema 2020-12), which the tests check our
own output against. Multisets are written as ``{type: n}`` objects, edges as ``[source, target]``.
"""

from __future__ import annotations

import json
import operator
from importlib import resources
from pathlib import Path
from typing import Any

import pydantic_core

from ..errors import FileFormatError, SchemaVersionError
from ..gcpause import collector_paused
from ..model import (
    SCHEMA,
    Atsg,
    Correction,
    CorrectionKind,
    Counts,
    DetectionRecord,
    Fate,
    Final,
    ImageRecord,
    ImageStats,
    Instance,
    Node,
    NodeKind,
    Stats,
    Totals,
    Unit,
    UnitOrigin,
    counts,
)
from .files import read_json

_TOTALS = ("object_nodes", "motion_nodes", "hand_nodes", "part_info_added", "part_info_removed",
           "count_added", "count_removed")
_PARTS = ("part_info_added_parts", "part_info_removed_parts", "count_added_parts", "count_removed_parts")
_UNIT = ("id", "image", "motion", "main", "part", "hand", "origin", "main_root", "part_root", "main_input",
         "part_input", "output", "motion_node", "hand_node", "holding_node", "provenance")
_unit_fields = operator.attrgetter(*_UNIT)  # one call returns a unit's fields in _UNIT order


def schema() -> dict[str, Any]:
    """Return the JSON Schema of ``atsg.json``."""
    text = resources.files("atsg.io").joinpath("atsg.schema.json").read_text(encoding="utf-8")
    result: dict[str, Any] = json.loads(text)
    return result


def _totals(t: Totals) -> dict[str, int]:
    return {k: getattr(t, k) for k in _TOTALS}


def _row(r: ImageStats) -> dict[str, Any]:
    return {"image": r.image, "name": r.name, **_totals(r.totals),
            **{k: dict(v) for k, v in zip(_PARTS, (r.added_parts, r.removed_parts, r.count_added_parts,
                                                   r.count_removed_parts), strict=True)}}


def _unit(u: Unit) -> dict[str, Any]:
    out = dict(zip(_UNIT, _unit_fields(u), strict=True))
    out["origin"] = u.origin.value
    return out


def _node(n: Node) -> dict[str, Any]:
    out: dict[str, Any] = {"id": n.id, "kind": n.kind.value, "name": n.name, "image": n.image}
    if n.kind is NodeKind.OBJECT:
        out["parts"] = dict(n.parts)
    if n.instance is not None:
        out["instance"] = n.instance
    out["origin"] = n.origin
    out["note"] = n.note
    return out


def dump(graph: Atsg) -> dict[str, Any]:
    """Return the JSON value of ``graph``."""
    return {
        "schema": graph.schema,
        "product": graph.product,
        "consistent": graph.consistent,
        "min_score": graph.min_score,
        "final": None if graph.final is None else {"main": graph.final.main, "parts": dict(graph.final.parts)},
        "warnings": list(graph.warnings),
        "stats": {"images": [_row(r) for r in graph.stats.images], "entire": _totals(graph.stats.entire)},
        "units": [_unit(u) for u in graph.units],
        "corrections": [{"kind": c.kind.value, "type": c.type, "image": c.image, "instance": c.instance,
                         "reason": c.reason} for c in graph.corrections],
        "images": [{"image": im.image, "name": im.name, "below_min_score": im.below_min_score,
                    "detections": [{"position": d.position, "label": d.label, "score": d.score,
                                    "box": None if d.box is None else list(d.box), "fate": d.fate.value,
                                    "instance": d.instance} for d in im.detections]}
                   for im in graph.images],
        "instances": [{"id": s.id, "type": s.type, "image": s.image, "position": s.position, "score": s.score,
                       "origin": s.origin.value} for s in graph.instances],
        "nodes": [_node(n) for n in graph.nodes],
        "edges": [list(e) for e in graph.edges],
    }


def encode(graph: Atsg) -> bytes:
    """Return ``atsg.json`` as UTF-8 bytes, ready to write: indented when small enough to read, compact
    when large."""
    # dump() makes a dict for every unit, node, detection and instance, all alive until the text is
    # made: the collector is paused meanwhile (see collector_paused). pydantic-core's encoder writes
    # the same JSON as the json module (UTF-8 left as is; a float may be spelled 1e-5 for 1e-05), in
    # a quarter of the time, and as bytes: at 100,000 parts the file is over 100 MB, and a str would
    # only be encoded again to be written.
    with collector_paused():
        value = dump(graph)
        data = pydantic_core.to_json(value, indent=1 if len(graph.nodes) <= 5000 else None)
        del value
    return data + b"\n"


def dumps(graph: Atsg) -> str:
    """Return ``atsg.json``'s text (see :func:`encode`)."""
    return encode(graph).decode()


def _counts(value: dict[str, int]) -> Counts:
    """Return ``counts(value)`` of a multiset as read. The ones we write are canonical (sorted, every
    n > 0): one ``min`` over the values and a sort of a sorted list, both in C, give the same result, where
    :func:`~atsg.model.counts` filters pair by pair in Python (a large share of reading 400,000 nodes)."""
    if min(value.values(), default=1) > 0:
        return tuple(sorted(value.items()))
    return counts(value)


def _load_unit(u: dict[str, Any]) -> Unit:
    return Unit(u["id"], u["image"], u["motion"], u["main"], u["part"], u["hand"], UnitOrigin(u["origin"]),
                u["main_root"], u["part_root"], u["main_input"], u["part_input"], u["output"], u["motion_node"],
                u["hand_node"], u["holding_node"], u["provenance"])


def _load_node(n: dict[str, Any]) -> Node:
    parts = _counts(n["parts"]) if "parts" in n else ()
    return Node(n["id"], NodeKind(n["kind"]), n["name"], n["image"], parts, n.get("instance"), n["origin"], n["note"])


def load(data: Any) -> Atsg:
    """Return the :class:`Atsg` of a parsed ``atsg.json``; raise if its schema version is not ours."""
    if not isinstance(data, dict) or "schema" not in data:
        raise FileFormatError("not an atsg.json: no 'schema' field")
    if data["schema"] != SCHEMA:
        raise SchemaVersionError(f"schema {data['schema']!r} is not {SCHEMA!r}, the version this atsg reads")
    try:
        stats = data["stats"]
        rows = tuple(
            ImageStats(r["image"], r["name"], Totals(*(r[k] for k in _TOTALS)),
                       *(counts(r[k]) for k in _PARTS)) for r in stats["images"])
        final = data["final"]
        return Atsg(
            product=data["product"],
            consistent=data["consistent"],
            units=tuple(map(_load_unit, data["units"])),
            nodes=tuple(map(_load_node, data["nodes"])),
            edges=tuple((s, t) for s, t in data["edges"]),
            instances=tuple(Instance(s["id"], s["type"], s["image"], s["position"], s["score"],
                                     UnitOrigin(s["origin"])) for s in data["instances"]),
            images=tuple(ImageRecord(im["image"], im["name"], tuple(
                DetectionRecord(d["position"], d["label"], d["score"],
                                None if d["box"] is None else tuple(d["box"]), Fate(d["fate"]), d["instance"])
                for d in im["detections"]), im["below_min_score"]) for im in data["images"]),
            stats=Stats(rows, Totals(*(stats["entire"][k] for k in _TOTALS))),
            final=None if final is None else Final(final["main"], counts(final["parts"])),
            corrections=tuple(Correction(CorrectionKind(c["kind"]), c["type"], c["image"], c["instance"],
                                         c["reason"]) for c in data["corrections"]),
            warnings=tuple(data["warnings"]),
            min_score=data["min_score"],
        )
    except KeyError as exc:
        raise FileFormatError(f"not an atsg.json: missing field {exc.args[0]!r}") from None
    except (TypeError, ValueError, AttributeError) as exc:
        raise FileFormatError(f"not an atsg.json: {exc}") from None


def read(path: str | Path) -> Atsg:
    """Read ``atsg.json`` at ``path``; every fault is raised naming ``path``."""
    try:
        with collector_paused():  # a value per unit, node, detection and instance: see there
            return load(read_json(path))
    except (FileFormatError, SchemaVersionError) as exc:
        raise exc.with_path(path) from None
