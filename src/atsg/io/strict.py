"""What every YAML or JSON value read must be, whoever reads it: finite numbers of a sane size, text that
is Unicode, mappings without repeated keys, bounded nesting.

The fast readers check as they go (``yaml_events`` per distinct scalar, orjson by itself: no NaN, no
infinity, no lone surrogate, at most 1024 levels); the slower readers they fall back on (``yaml.load``
for anchors and tags, the json module for what orjson refuses) are held to the same rules here: by the
json module's hooks, by a loader that refuses a repeated key, and by one walk over the value.
"""

from __future__ import annotations

import math
from typing import Any, NoReturn

import yaml
from yaml.constructor import ConstructorError, SafeConstructor

from .. import limits
from ..errors import FileFormatError

_NUMBER_TYPES = (int, float)


def bad_number(x: int | float) -> str | None:
    """Return why the number ``x`` cannot be read (``None`` when it can): NaN, infinite, or too large."""
    if type(x) is float and not math.isfinite(x):
        return f"{x} is not a finite number"
    if abs(x) > limits.NUMBER:
        return f"{_short(x)} is over atsg's limit of {limits.NUMBER:g} for any number"
    return None


def _short(x: int | float) -> str:
    text = repr(x)
    return text if len(text) <= 24 else f"a number of {len(text)} digits"


def bad_text(s: str) -> str | None:
    """Return why ``s`` cannot be read as text (a lone surrogate, which no UTF-8 file can hold)."""
    if s.isascii():
        return None
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return f"{s[:40]!a} holds a lone surrogate (\\ud800-\\udfff), which is not text"
    return None


def check_value(value: Any, nesting: int) -> None:
    """Raise :class:`FileFormatError` for the first number, text or nesting in ``value`` that the rules
    refuse; shared values (YAML aliases) count as often as they are used, up to ``limits.YAML_VALUES``."""
    stack: list[tuple[Any, int]] = [(value, 1)]
    seen = 0
    while stack:
        v, depth = stack.pop()
        seen += 1
        if seen > limits.YAML_VALUES:
            raise limits.LimitError(f"more than {limits.YAML_VALUES:,} values (counting each use of an alias)")
        t = type(v)
        if t is dict or t is list:
            if depth > nesting:
                raise limits.LimitError(f"nested more than {nesting} levels deep")
            items = list(v.items()) if t is dict else v
            for item in items:
                stack.append((item, depth + (t is list)))
        elif t is tuple:  # a dict item: (key, value), at the dict's level + 1
            stack.extend((x, depth + 1) for x in v)
        elif t is str:
            why = bad_text(v)
            if why:
                raise FileFormatError(why)
        elif t in _NUMBER_TYPES:
            why = bad_number(v)
            if why:
                raise FileFormatError(why)


# --- the json module, for what orjson refuses ------------------------------------------------------------

def _constant(name: str) -> NoReturn:
    raise FileFormatError(f"{name} is not a number JSON allows (atsg reads only finite numbers)")


def _int(text: str) -> int:
    if len(text) > 20:  # int() of a huge run of digits is slow, and no such number is below the limit
        raise FileFormatError(f"a number of {len(text)} digits is over atsg's limit of {limits.NUMBER:g}")
    return int(text)


def _float(text: str) -> float:
    return float(text)  # checked with the rest by check_value (1e400 is inf)


JSON_HOOKS: dict[str, Any] = {"parse_constant": _constant, "parse_int": _int, "parse_float": _float}


# --- yaml.load, for anchors, tags and the wording of syntax errors -----------------------------------------

def duplicate_key(key: Any, line: int | None = None) -> FileFormatError:
    """Return the error for a mapping that names ``key`` twice."""
    where = f" (line {line + 1})" if line is not None else ""
    return FileFormatError(f"the key {key!r} is given twice in one mapping{where}; "
                           "atsg refuses to guess which one is meant")


def _no_repeats(loader: Any, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
    keys: set[Any] = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        try:
            key = loader.construct_object(key_node, deep=True)
            fresh = key not in keys
        except TypeError:  # unhashable: the constructor words that error
            break
        except ConstructorError:
            break
        if not fresh:
            raise duplicate_key(key, key_node.start_mark.line)
        keys.add(key)
    result: dict[Any, Any] = SafeConstructor.construct_mapping(loader, node, deep)
    return result


def strict_loader(base: type[Any]) -> type[Any]:
    """Return a subclass of the YAML loader ``base`` that refuses a key given twice in a mapping."""
    return type(f"Strict{base.__name__}", (base,), {"construct_mapping": _no_repeats})


STRICT_FAST = strict_loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader))
STRICT_PURE = strict_loader(yaml.SafeLoader)
