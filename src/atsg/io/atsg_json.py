"""``atsg.json``: the ATSG as a versioned JSON document (schema ``atsg/1``), written and read back.

The document holds every field of :class:`~atsg.model.Atsg`, so ``read(dump(x)) == x``; its shape is
pinned by ``atsg.schema.json`` beside this module (JSON Schema 2020-12), which the tests check our
own output against. Multisets are written as ``{type: n}`` objects, edges as ``[source, target]``.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from importlib import resources
from operator import attrgetter
from pathlib import Path
from typing import Any

import orjson

from ..errors import FileFormatError, SchemaVersionError
from ..gcpause import collector_paused
from ..model import (
    SCHEMA,
    Atsg,
    Correction,
    CorrectionKind,
    Counts,
    Fate,
    Final,
    ImageRecord,
    ImageStats,
    Node,
    NodeKind,
    Stats,
    Totals,
    Unit,
    UnitOrigin,
    counts,
    new_instance,
    new_node,
    new_record,
    new_unit,
)
from .files import check_schema, read_json

_TOTALS = ("object_nodes", "motion_nodes", "hand_nodes", "part_info_added", "part_info_removed",
           "count_added", "count_removed")
_PARTS = ("part_info_added_parts", "part_info_removed_parts", "count_added_parts", "count_removed_parts")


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


def _nodes(nodes: tuple[Node, ...]) -> list[dict[str, Any]]:
    # One loop, no call per node: a node's dict was the largest part of writing 400,000 of them.
    out: list[dict[str, Any]] = []
    append, obj = out.append, NodeKind.OBJECT
    for n in nodes:
        if n.kind is obj:
            if n.instance is None:
                append({"id": n.id, "kind": n.kind, "name": n.name, "image": n.image, "parts": dict(n.parts),
                        "origin": n.origin, "note": n.note})
            else:
                append({"id": n.id, "kind": n.kind, "name": n.name, "image": n.image, "parts": dict(n.parts),
                        "instance": n.instance, "origin": n.origin, "note": n.note})
        elif n.instance is None:
            append({"id": n.id, "kind": n.kind, "name": n.name, "image": n.image, "origin": n.origin,
                    "note": n.note})
        else:
            append({"id": n.id, "kind": n.kind, "name": n.name, "image": n.image, "instance": n.instance,
                    "origin": n.origin, "note": n.note})
    return out


def _images(records: tuple[ImageRecord, ...]) -> list[dict[str, Any]]:
    # An image's ``repeat`` and ``step`` are written only when given, so that the atsg.json of a manual
    # without them is what it always was; the detections stay frozen values for orjson.
    out: list[dict[str, Any]] = []
    for r in records:
        d: dict[str, Any] = {"image": r.image, "name": r.name, "detections": r.detections,
                             "below_min_score": r.below_min_score}
        if r.repeat != 1:
            d["repeat"] = r.repeat
        if r.step is not None:
            d["step"] = r.step
        out.append(d)
    return out


def _head(graph: Atsg) -> dict[str, Any]:
    """Return the document's small fields, in order; the large arrays (``_ARRAYS``) follow them."""
    return {
        "schema": graph.schema,
        "product": graph.product,
        "consistent": graph.consistent,
        "min_score": graph.min_score,
        "final": None if graph.final is None else {"main": graph.final.main, "parts": dict(graph.final.parts)},
        "warnings": graph.warnings,
        "stats": {"images": [_row(r) for r in graph.stats.images], "entire": _totals(graph.stats.entire)},
    }


# The large arrays, in document order: key, the graph's tuple, and how a slice of it becomes what orjson
# takes. Where a model value's fields are exactly its JSON object's keys (units, corrections, images and
# their detections, instances, edges) that is the frozen values themselves, which orjson writes in Rust
# (dataclass fields in order, enums by value, tuples as arrays): making a dict for each first cost more
# than encoding the whole file. Nodes have optional keys and parts as an object, so they become dicts;
# so do images (a dict per image, its detections left as they are), for their optional keys.
_Convert = Callable[[tuple[Any, ...]], Any]
_ARRAYS: tuple[tuple[str, Callable[[Atsg], tuple[Any, ...]], _Convert | None], ...] = (
    ("units", attrgetter("units"), None),
    ("corrections", attrgetter("corrections"), None),
    ("images", attrgetter("images"), _images),
    ("instances", attrgetter("instances"), None),
    ("nodes", attrgetter("nodes"), _nodes),
    ("edges", attrgetter("edges"), None),
)
_SMALL = 5000  # nodes: up to this, atsg.json is indented to be read
_SLICE = 10_000  # array items encoded at a time when large


def _native(graph: Atsg) -> dict[str, Any]:
    """Return the JSON value of ``graph`` as orjson takes it (see ``_ARRAYS``)."""
    value = _head(graph)
    for key, field, convert in _ARRAYS:
        items = field(graph)
        value[key] = items if convert is None else convert(items)
    return value


def encode_chunks(graph: Atsg) -> Iterator[bytes | memoryview]:
    """Yield ``atsg.json`` as UTF-8 pieces, ready to write one after the other (see :func:`encode`).

    A large graph is encoded ``_SLICE`` array items at a time: at 100,000 parts the whole text (136 MB)
    and the node dicts behind it (as much again) were each made at once, and first touching that much
    fresh memory cost the process more system time than writing the file. The pieces join to exactly
    the text one ``orjson.dumps`` of the whole document makes.
    """
    if len(graph.nodes) <= _SMALL:
        yield encode(graph)
        return
    yield orjson.dumps(_head(graph))[:-1]  # without its closing brace: the arrays follow
    for key, field, convert in _ARRAYS:
        items = field(graph)
        yield f',"{key}":['.encode()
        for start in range(0, len(items), _SLICE):
            with collector_paused():  # one slice's dicts alive at a time: see collector_paused
                part = items[start:start + _SLICE]
                text = orjson.dumps(part if convert is None else convert(part))
            if start:
                yield b","
            yield memoryview(text)[1:-1]  # no copy: written as it is
        yield b"]"
    yield b"}\n"


def encode(graph: Atsg) -> bytes:
    """Return ``atsg.json`` as UTF-8 bytes: indented when small enough to read, compact when large."""
    # orjson writes the same JSON values as the json module (UTF-8 left as is, a float may be spelled
    # 1e-5 for 1e-05), as bytes: at 100,000 parts the file is over 100 MB, and a str would only be
    # encoded again to be written.
    if len(graph.nodes) > _SMALL:
        return b"".join(encode_chunks(graph))
    with collector_paused():
        return orjson.dumps(_native(graph), option=orjson.OPT_INDENT_2 | orjson.OPT_APPEND_NEWLINE)


def dump(graph: Atsg) -> dict[str, Any]:
    """Return the JSON value of ``graph``: plain dicts, lists and scalars, exactly what :func:`encode` writes."""
    with collector_paused():
        value: dict[str, Any] = orjson.loads(orjson.dumps(_native(graph)))
    return value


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
    return new_unit(u["id"], u["image"], u["motion"], u["main"], u["part"], u["hand"], UnitOrigin(u["origin"]),
                u["main_root"], u["part_root"], u["main_input"], u["part_input"], u["output"], u["motion_node"],
                u["hand_node"], u["holding_node"], u["provenance"])


_NODE_KINDS = {k.value: k for k in NodeKind}  # a dict lookup: NodeKind(...) is a Python-level call per node


def _load_node(n: dict[str, Any]) -> Node:
    parts = n.get("parts")
    kind = _NODE_KINDS.get(n["kind"])
    if kind is None:
        raise ValueError(f"{n['kind']!r} is not a valid NodeKind")
    return new_node(n["id"], kind, n["name"], n["image"], () if parts is None else _counts(parts),
                    n.get("instance"), n["origin"], n["note"])


def load(data: Any) -> Atsg:
    """Return the :class:`Atsg` of a parsed ``atsg.json``; raise if its schema version is not ours."""
    data = check_schema(data, SCHEMA, "an atsg.json")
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
            instances=tuple(new_instance(s["id"], s["type"], s["image"], s["position"], s["score"],
                                     UnitOrigin(s["origin"])) for s in data["instances"]),
            images=tuple(ImageRecord(im["image"], im["name"], tuple(
                new_record(d["position"], d["label"], d["score"],
                                None if d["box"] is None else tuple(d["box"]), Fate(d["fate"]), d["instance"])
                for d in im["detections"]), im["below_min_score"], im.get("repeat", 1), im.get("step"))
                for im in data["images"]),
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
