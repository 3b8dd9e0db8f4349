"""YAML read from libyaml's events straight into Python values, for the plain documents our files are.

``yaml.load`` makes a node object per scalar, resolves each node's tag in Python and then constructs the
value from the node; on a large catalog most of the time goes to those nodes, not to libyaml's parser
(``benchmarks/build_scale.py`` times the reading). :func:`load_plain` goes from the parser's events to
the values, and resolves and constructs each distinct plain scalar once, with PyYAML's own resolver and
constructors: a document it reads has exactly the value ``yaml.safe_load`` gives it (a property test
holds it to that). What it does not handle, it leaves to ``yaml.load`` by returning :data:`UNHANDLED`:
anchors and aliases, explicit tags, merge keys and other special tags, a key that is a list or mapping,
more than one document, and any syntax error (whose wording ``yaml.load`` gives).
"""

from __future__ import annotations

from typing import Any, Final

import yaml
from yaml.events import (
    DocumentEndEvent,
    DocumentStartEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
    StreamStartEvent,
)
from yaml.nodes import ScalarNode

from ..errors import FileFormatError
from ..limits import YAML_NESTING, LimitError
from . import strict

UNHANDLED: Final = object()  # what load_plain returns for a document it leaves to yaml.load

# The tags an implicit plain scalar may resolve to whose SafeConstructor reads the scalar alone; merge
# ("<<") and value ("=") change the mapping around them or fail, so they are left to yaml.load.
_PLAIN_TAGS = frozenset("tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "timestamp"))
# libyaml's parser is about five times faster than PyYAML's own on a large catalog; both feed the same
# SafeConstructor, so a valid file gives the same value either way (io.files.read_yaml loads by it too).
FAST_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_OPEN = (MappingStartEvent, SequenceStartEvent)
_CLOSE = (MappingEndEvent, SequenceEndEvent)
_FRAME = (StreamStartEvent, DocumentStartEvent, DocumentEndEvent)


class _Unhandled(Exception):
    """Raised inside the reader when the document needs yaml.load."""


def load_plain(text: str) -> Any:
    """Return the value of the YAML document ``text`` as ``yaml.safe_load`` gives it, or
    :data:`UNHANDLED` for a document this reader leaves to ``yaml.load`` (see the module's docstring)."""
    loader = FAST_LOADER(text)
    try:
        return _document(loader)
    except (_Unhandled, yaml.YAMLError):
        return UNHANDLED
    finally:
        loader.dispose()


def _document(loader: Any) -> Any:
    scalars: dict[tuple[str, bool, bool], Any] = {}  # (text, plain, quoted) -> value: repeats are many
    tags = loader.yaml_constructors

    def scalar(event: ScalarEvent) -> Any:
        key = (event.value, *event.implicit)
        try:
            return scalars[key]
        except KeyError:
            pass
        tag = loader.resolve(ScalarNode, event.value, event.implicit)
        if tag not in _PLAIN_TAGS:
            raise _Unhandled
        value = scalars[key] = tags[tag](loader, ScalarNode(tag, event.value))
        why = strict.bad_text(value) if type(value) is str else (
            strict.bad_number(value) if type(value) is int or type(value) is float else None)
        if why:
            raise FileFormatError(f"{why}{_line(event)}")
        return value

    open_: list[tuple[list[Any], bool]] = []  # the collections being read: their items, and whether a mapping
    result: Any = None
    documents = 0
    while True:
        event = loader.get_event()
        kind = type(event)
        if kind is ScalarEvent:
            if event.anchor is not None or event.tag is not None:
                raise _Unhandled
            item = scalar(event)
        elif kind in _OPEN:
            if event.anchor is not None or event.tag is not None:
                raise _Unhandled
            open_.append(([], kind is MappingStartEvent))
            if len(open_) > YAML_NESTING:
                raise LimitError(f"nested more than {YAML_NESTING} levels deep{_line(event)}")
            continue
        elif kind in _CLOSE:
            items, mapping = open_.pop()
            item = _mapping(items) if mapping else items
        elif kind in _FRAME:
            continue
        elif kind is StreamEndEvent:
            return result
        else:  # an alias
            raise _Unhandled
        if open_:
            open_[-1][0].append(item)
        else:
            documents += 1
            if documents > 1:  # yaml.load refuses it and says so
                raise _Unhandled
            result = item


def _line(event: Any) -> str:
    mark = event.start_mark
    return "" if mark is None else f" (line {mark.line + 1})"


def _mapping(items: list[Any]) -> dict[Any, Any]:
    keys = items[0::2]
    if any(type(k) is list or type(k) is dict for k in keys):  # unhashable: yaml.load words the error
        raise _Unhandled
    mapping = dict(zip(keys, items[1::2], strict=True))
    if len(mapping) != len(keys):  # a key given twice: yaml.load would keep the last one silently
        seen: set[Any] = set()
        for k in keys:
            if k in seen:
                raise strict.duplicate_key(k)
            seen.add(k)
    return mapping
