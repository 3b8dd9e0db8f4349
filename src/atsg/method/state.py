"""Pass-1 state: the live assemblies, indexed so that each detection costs O(1) amortised.

Everything here is mutable and private to one build; what leaves the build is frozen (:class:`Join`,
:class:`ImageTrace`, and the values of :mod:`atsg.model`). A naive build rescans every live assembly
and the whole unit list for each detection and is quadratic; these indexes keep it linear.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..catalog import Catalog
from ..frozen import fast_constructor
from ..model import Instance, UnitOrigin


@dataclass(frozen=True, slots=True)
class TypeFacts:
    """The per-type catalog facts pass 1 asks of every detection, as plain lookups built once per build:
    ``catalog[t].is_fastener`` goes through a mapping proxy and a property each time, which cost about
    a tenth of pass 1 at 100,000 parts."""

    fasteners: frozenset[str]
    precedence: dict[str, tuple[bool, int]]  # type -> sort key for "more main" (PartType.precedence)
    rank: dict[str, int]
    regroup: bool

    @classmethod
    def of(cls, catalog: Catalog) -> TypeFacts:
        return cls(frozenset(p.name for p in catalog.parts if p.is_fastener),
                   {p.name: p.precedence for p in catalog.parts}, {p.name: p.rank for p in catalog.parts},
                   catalog.regroup)


@dataclass(frozen=True, slots=True)
class Join:
    """A unit as the passes see it: the assembly rooted at ``main_root`` takes the one rooted at
    ``part_root``. ``image`` is where it runs (after any regrouping); ``note`` says why it exists."""

    seq: int
    image: int
    main_root: int
    part_root: int
    main: str
    part: str
    origin: UnitOrigin
    note: str


new_join = fast_constructor(Join)  # one per unit: see atsg.frozen


@dataclass(frozen=True, slots=True)
class ImageTrace:
    """What pass 1 saw in one image, for Table III: the present assemblies (root, position of their
    matched main detection or -1), the step-2 matches and the parts regrouped out, as (root, type)."""

    image: int
    present: tuple[tuple[int, int], ...]
    incorporated: tuple[tuple[int, str], ...]
    regrouped: tuple[tuple[int, str], ...]


class Assembly:
    """A live assembly: its root (main) instance, the subordinate parts it holds, and its recency.

    A plain slotted class: one is made per detected part (100,000 at 10,000 images), and a dataclass's
    ``__init__`` with default factories cost twice as much."""

    __slots__ = ("has_units", "holdings", "joined_types", "root", "size", "stamp", "type")

    def __init__(self, root: int, type_: str, stamp: int) -> None:
        self.root = root
        self.type = type_
        self.stamp = stamp
        self.holdings: dict[str, int] = {}  # subordinate type -> how many
        self.size = 1
        self.has_units = False
        self.joined_types: set[str] = set()


class Live:
    """The live assemblies, indexed by main type and by the subordinate types they hold."""

    def __init__(self) -> None:
        self.by_main: dict[str, dict[int, Assembly]] = {}
        self.holders: dict[str, dict[int, Assembly]] = {}
        self.clock = 0
        # The live assembly with units whose stamp is latest: every tick given to such an assembly
        # passes through join() or seen(), and an assembly leaves the live set only by a join that
        # stamps another one later.
        self.last_changed: Assembly | None = None

    def tick(self) -> int:
        self.clock += 1
        return self.clock

    def add(self, inst: Instance) -> Assembly:
        self.clock += 1
        asm = Assembly(inst.id, inst.type, self.clock)
        self.by_main.setdefault(inst.type, {})[inst.id] = asm
        return asm

    def seen(self, asm: Assembly) -> None:
        """Stamp ``asm`` as changed now: its own (main) detection is the latest thing seen of it."""
        asm.stamp = self.tick()
        if asm.has_units:
            self.last_changed = asm

    def most_recent_first(self, index: dict[str, dict[int, Assembly]], type_: str) -> list[Assembly]:
        found = index.get(type_)
        if not found:
            return []
        return sorted(found.values(), key=lambda a: -a.stamp)

    def join(self, main: Assembly, part: Assembly) -> None:
        """Move ``part`` into ``main``: it leaves the live set and its parts become ``main``'s."""
        del self.by_main[part.type][part.root]
        for t in part.holdings:
            del self.holders[t][part.root]
        gained = dict(part.holdings)
        gained[part.type] = gained.get(part.type, 0) + 1
        for t, n in gained.items():
            held = main.holdings.get(t, 0)
            if held == 0:
                self.holders.setdefault(t, {})[main.root] = main
            main.holdings[t] = held + n
        main.size += part.size
        main.has_units = True
        main.joined_types.add(part.type)
        self.clock += 1  # tick(), inline: once per unit
        main.stamp = self.clock
        self.last_changed = main

    def lone(self) -> list[Assembly]:
        """The live assemblies that never took part in a unit, in creation order."""
        out = [a for group in self.by_main.values() for a in group.values() if not a.has_units]
        return sorted(out, key=lambda a: a.root)



class Units:
    """The units of pass 1 in execution order, with O(1) insertion after any unit (for regrouping).

    Units appended at the end form ``order``; a unit inserted after another hangs off it in ``after``.
    The unit after which a regrouped one goes is always the last of its (assembly, type), so it never
    has a follower yet, and one follower per unit suffices.
    """

    def __init__(self) -> None:
        self.order: list[Join] = []
        self.after: dict[int, Join] = {}
        self.last_of: dict[tuple[int, str], Join] = {}  # (main root, joined type) -> last such unit
        self.seq = 0  # the last unit's number: units are numbered 1, 2, ... as they are made
        self.inserted: list[Join] = []  # the units inserted after another, in the order they were made

    def append(self, join: Join) -> None:
        self.order.append(join)
        self.last_of[(join.main_root, join.part)] = join

    def insert_after(self, anchor: Join, join: Join) -> None:
        assert anchor.seq not in self.after, "a regroup anchor is the last unit of its type"
        self.after[anchor.seq] = join
        self.inserted.append(join)
        key = (join.main_root, join.part)
        if self.last_of.get(key) is anchor:
            self.last_of[key] = join

    def made_since(self, order: int, inserted: int) -> list[Join]:
        """Return the units made since ``order`` and ``inserted`` were the lengths of those lists, in the
        order they were made."""
        return sorted(self.order[order:] + self.inserted[inserted:], key=lambda j: j.seq)

    def flat(self) -> list[Join]:
        """Return every unit in execution order."""
        out: list[Join] = []
        after = self.after
        for join in self.order:
            out.append(join)
            nxt = after.get(join.seq)
            while nxt is not None:
                out.append(nxt)
                nxt = after.get(nxt.seq)
        return out
