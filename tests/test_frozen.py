"""The fast constructors make the very values the frozen classes make."""

from __future__ import annotations

import dataclasses
import pickle
from dataclasses import dataclass

import pytest

from atsg.frozen import fast_constructor
from atsg.model import (
    DetectionRecord,
    Fate,
    Instance,
    Node,
    NodeKind,
    NodeOrigin,
    Unit,
    UnitOrigin,
    new_instance,
    new_node,
    new_record,
    new_unit,
)


def test_a_fast_value_is_the_frozen_value() -> None:
    args = ("o3", NodeKind.OBJECT, "seat", 2, (("screw", 4),), None, NodeOrigin.BUILT)
    fast, slow = new_node(*args), Node(*args)
    assert type(fast) is Node and fast == slow and hash(fast) == hash(slow) and repr(fast) == repr(slow)
    assert fast.note == "" and new_node("g1", NodeKind.HAND, "gripper", 1) == Node("g1", NodeKind.HAND, "gripper", 1)
    assert pickle.loads(pickle.dumps(fast)) == slow and dataclasses.replace(fast, name="base").name == "base"
    with pytest.raises(dataclasses.FrozenInstanceError):
        fast.name = "base"  # type: ignore[misc]


def test_every_fast_constructor_matches_its_class() -> None:
    unit = ("u1", 1, "screw", "seat", "screw", "wrench", UnitOrigin.DETECTED, 0, 1, "o1", "o2", "o3", "m1", "h1",
            "g1", "why")
    assert new_unit(*unit) == Unit(*unit)
    assert new_instance(3, "screw", 1, 2, 0.5) == Instance(3, "screw", 1, 2, 0.5)
    assert new_record(0, "seat", 1.0, None, Fate.NEW, 0) == DetectionRecord(0, "seat", 1.0, None, Fate.NEW, 0)
    assert new_unit(*unit) != Unit(*unit[:-1], "another")


def test_only_frozen_slotted_dataclasses_take_one() -> None:
    @dataclass(slots=True)
    class Mutable:
        x: int

    @dataclass(frozen=True)
    class NoSlots:
        x: int

    @dataclass(frozen=True, slots=True)
    class Checked:
        x: int

        def __post_init__(self) -> None:
            assert self.x > 0

    for cls in (Mutable, NoSlots, Checked):
        with pytest.raises(TypeError):
            fast_constructor(cls)
