"""Writing what ``atsg catalog`` read: ``catalog.yaml`` (guessed fields commented), ``reading.json``.

``catalog.yaml`` is written by hand, not by a YAML dumper, so that each part sits on one line with a
comment naming the fields that were guessed; it reads back with :func:`atsg.io.catalog.read_catalog`
(a test holds the two together).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from ..read.model import ManualText

READING_SCHEMA = "atsg-reading/1"


def _flow(value: Any) -> str:
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {_flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_flow(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    return json.dumps(str(value))  # a JSON string is a YAML string: quoted, so "100001" stays text


def catalog_yaml(cat: Mapping[str, Any], source: str) -> str:
    """Return a proposed catalog mapping (see :class:`~atsg.read.propose.Proposal`) as YAML text, every
    guessed field (its ``guessed`` list) named in a comment on its part's line."""
    listed = cat.get("guessed") or []
    guessed: dict[str, list[str]] = {}
    for path in listed:
        _, name, key = path.split(".")
        guessed.setdefault(name, []).append(key)
    lines = [f"# Proposed by atsg catalog from {source}: review it (see catalog.html) before relying on it.",
             "# Fields marked 'guessed' were not read from the print; they are also listed under guessed:.",
             f"product: {_flow(cat['product'])}", "parts:"]
    parts = cat["parts"]
    assert isinstance(parts, Mapping)
    for name, entry in parts.items():
        note = f"  # guessed: {', '.join(guessed[name])}" if name in guessed else ""
        lines.append(f"  {_flow(name)}: {_flow(entry)}{note}")
    lines.append("actions:")
    actions = cat["actions"]
    assert isinstance(actions, list)
    lines.extend(f"  - {_flow(rule)}" for rule in actions)
    tools = cat.get("tools")
    if isinstance(tools, list) and tools:
        lines.append("tools:  # supplied with the product, not parts: taken for tools as each is supplied once")
        lines.extend(f"  - {_flow(t)}" for t in tools)
    if listed:
        lines.append("guessed:")
        lines.extend(f"  - {_flow(g)}" for g in listed)
    return "\n".join(lines) + "\n"


def reading_json(read: ManualText, source: str) -> str:
    """Return ``reading.json``: every page's kind and reason, the steps with their regions, the inventory
    items, the callouts, and each page's words, for a person and for the benchmark."""
    data = {
        "schema": READING_SCHEMA, "source": source, "dpi": read.dpi,
        "pages": [{"page": k.page, "kind": k.kind, "reason": k.reason,
                   "words": [{"kind": w.kind, "value": w.value, "box": [round(v, 1) for v in w.box],
                              "score": round(w.score, 3), "source": w.source} for w in p.words]}
                  for k, p in zip(read.kinds, read.pages, strict=True)],
        "steps": [{"step": s.number, "page": s.page, "region": list(s.region),
                   **({"repeat": s.repeat} if s.repeat > 1 else {})} for s in read.steps],
        "inventory": [{"page": it.page, "count": it.count, "article": it.article, "tool": it.tool,
                       "box": [round(v, 1) for v in it.box]} for it in read.items],
        "callouts": [{"step": c.step, "page": c.page, "count": c.count, "article": c.article,
                      "container": None if c.container is None else c.container.kind} for c in read.callouts],
    }
    return json.dumps(data, indent=1) + "\n"
