"""A person's edits to a proposed catalog (saved by ``catalog.html``), applied by ``atsg catalog --apply``.

The edits file (YAML or JSON) may hold, each optional::

    rename: {part-1: top}                   # a type's new name (its rules and guesses follow it)
    counts: {a115980: 4}                    # a count, now confirmed
    roles:  {part-3: fastener}              # body | fastener, now confirmed
    delete: [part-2]                        # not a part (a hand, an arrow)
    merge:  {part-4: part-1}                # the same part drawn twice: its templates join the other's
    add:    [{name: shelf, page: 7, box: [x1, y1, x2, y2], count: 1, role: body}]   # box in page pixels

A field a person set is no longer guessed. A name or page that does not exist is an :class:`EditsError`
naming it. :func:`apply_edits` is pure: it returns the new catalog mapping and the crops to cut.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import InputError

Box = tuple[float, float, float, float]
_KEYS = {"rename", "counts", "roles", "delete", "merge", "add"}


class EditsError(InputError):
    """An edits file that names a type or a page that does not exist, or breaks its format."""


@dataclass(frozen=True, slots=True)
class Crop:
    """A template to cut: the file name (relative to the catalog), the page (1-based) and the box."""

    file: str
    page: int
    box: Box


def _mapping(edits: Mapping[str, Any], key: str) -> dict[str, Any]:
    value = edits.get(key, {})
    if not isinstance(value, Mapping):
        raise EditsError(f"{key}: must be a mapping")
    return dict(value)


def _known(parts: Mapping[str, Any], name: object, where: str) -> str:
    if not isinstance(name, str) or name not in parts:
        raise EditsError(f"{where}: no part type {name!r} in the catalog (it has {', '.join(parts)})")
    return name


def apply_edits(catalog: Mapping[str, Any], edits: Mapping[str, Any], pages: int) -> tuple[dict[str, Any], list[Crop]]:
    """Return the catalog with ``edits`` applied and the template crops that the additions need
    (``pages``: how many pages the manual has)."""
    if not isinstance(edits, Mapping):
        raise EditsError("the edits must be a mapping")
    unknown = set(edits) - _KEYS
    if unknown:
        raise EditsError(f"unknown key {sorted(unknown)[0]!r} (known: {', '.join(sorted(_KEYS))})")
    out = copy.deepcopy(dict(catalog))
    parts: dict[str, Any] = out["parts"]
    guessed: list[str] = list(out.get("guessed", []))
    actions: list[dict[str, str]] = out["actions"]

    def confirm(name: str, key: str) -> None:
        if f"parts.{name}.{key}" in guessed:
            guessed.remove(f"parts.{name}.{key}")

    for name, value in _mapping(edits, "counts").items():
        _known(parts, name, f"counts.{name}")
        if not isinstance(value, int) or isinstance(value, bool) or value < 1:
            raise EditsError(f"counts.{name}: {value!r} is not a count of at least 1")
        parts[name]["count"] = value
        confirm(name, "count")
    for name, value in _mapping(edits, "roles").items():
        _known(parts, name, f"roles.{name}")
        if value not in ("body", "fastener"):
            raise EditsError(f"roles.{name}: {value!r} is not body or fastener")
        parts[name]["role"] = value
        confirm(name, "role")
    for name, into in _mapping(edits, "merge").items():
        _known(parts, name, f"merge.{name}")
        _known(parts, into, f"merge.{name}")
        parts[into]["templates"] = [*parts[into].get("templates", []), *parts[name].get("templates", [])]
    removed = set(_mapping(edits, "merge"))
    delete = edits.get("delete", [])
    if not isinstance(delete, list):
        raise EditsError("delete: must be a list of type names")
    for i, name in enumerate(delete):
        removed.add(_known(parts, name, f"delete.{i}"))
    for name in removed:
        del parts[name]
        guessed = [g for g in guessed if g.split(".")[1] != name]
        actions[:] = [r for r in actions if r["main"] != name and r["part"] != name]
    crops: list[Crop] = []
    add = edits.get("add", [])
    if not isinstance(add, list):
        raise EditsError("add: must be a list")
    for i, item in enumerate(add):
        if not isinstance(item, Mapping) or not isinstance(item.get("name"), str) or not item["name"]:
            raise EditsError(f"add.{i}: needs a name")
        name, page, box = item["name"], item.get("page"), item.get("box")
        if name in parts:
            raise EditsError(f"add.{i}: {name!r} is already a part type")
        if not isinstance(page, int) or not 1 <= page <= pages:
            raise EditsError(f"add.{i}: page {page!r} is not a page of the manual (it has {pages})")
        if not (isinstance(box, list) and len(box) == 4 and all(isinstance(v, int | float) for v in box)
                and box[0] < box[2] and box[1] < box[3]):
            raise EditsError(f"add.{i}: box must be [x1, y1, x2, y2] with x1 < x2 and y1 < y2")
        role = item.get("role", "body")
        if role not in ("body", "fastener"):
            raise EditsError(f"add.{i}: role {role!r} is not body or fastener")
        file = f"templates/{name}.png"
        parts[name] = {"role": role, "rank": 1 + max((int(p["rank"]) for p in parts.values()), default=0),
                       "count": int(item.get("count", 1)), "hand": "gripper" if role == "body" else "driver",
                       "templates": [file]}
        crops.append(Crop(file, page, (float(box[0]), float(box[1]), float(box[2]), float(box[3]))))
    renames = _mapping(edits, "rename")
    for old, new in renames.items():
        _known(parts, old, f"rename.{old}")
        if not isinstance(new, str) or not new or (new in parts and new != old):
            raise EditsError(f"rename.{old}: {new!r} is empty or already a part type")
    if renames:
        parts = {renames.get(k, k): v for k, v in parts.items()}
        for r in actions:
            r["main"], r["part"] = renames.get(r["main"], r["main"]), renames.get(r["part"], r["part"])
        guessed = [".".join([g.split(".")[0], renames.get(g.split(".")[1], g.split(".")[1]), g.split(".")[2]])
                   for g in guessed]
    out["parts"] = parts
    if guessed:
        out["guessed"] = guessed
    else:
        out.pop("guessed", None)
    return out, crops
