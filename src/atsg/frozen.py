"""A fast constructor for frozen slotted dataclasses, for the loops that make them by the hundred thousand.

A frozen dataclass's ``__init__`` sets each field through ``object.__setattr__`` (a frozen class refuses
plain assignment), a call per field: about five times the cost of a mutable class's ``__init__``. The
builder makes four nodes and a unit per joined part (500,000 values at 100,000 parts), and reading
``atsg.json`` back as many again, so this was the largest single cost of both.

:func:`fast_constructor` returns a mutable twin of the class: same fields, defaults and slots, whose
``__init__`` assigns plainly and then makes the new object an instance of the frozen class (CPython
allows ``__class__`` assignment between classes of the same slot layout, and checks that it is the
same). What it returns is an ordinary instance of the frozen class: same type, equality, hash, repr and
immutability as one made by the class itself, so nothing downstream can tell them apart. Its arguments
are the class's own, checked by the type checker the same way.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, ParamSpec, TypeVar, cast

P = ParamSpec("P")
T = TypeVar("T")


def fast_constructor(cls: Callable[P, T]) -> Callable[P, T]:
    """Return a constructor of the frozen, slotted dataclass ``cls`` that takes the same arguments."""
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls) and "__slots__" in cls.__dict__
            and cls.__dataclass_params__.frozen):  # type: ignore[attr-defined]
        raise TypeError(f"{cls!r} is not a frozen dataclass with slots")
    frozen: type[Any] = cls
    if hasattr(frozen, "__post_init__"):
        raise TypeError(f"{frozen.__name__} has a __post_init__, which the twin would skip")
    specs = []
    for f in dataclasses.fields(frozen):
        if not f.init:
            raise TypeError(f"{frozen.__name__}.{f.name} is not an __init__ field")
        specs.append((f.name, f.type, dataclasses.field(default=f.default, default_factory=f.default_factory)))

    def become_frozen(self: Any) -> None:
        self.__class__ = frozen

    twin = dataclasses.make_dataclass(
        f"_Fast{frozen.__name__}", specs, slots=True, eq=False, repr=False, match_args=False,
        namespace={"__post_init__": become_frozen})
    return cast(Callable[P, T], twin)
