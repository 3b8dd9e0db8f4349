"""Rebuild the graph from the corrected units: object, motion and hand nodes, child-part information.

Each unit has its own motion node and a hand node for its joined input; every root chain (the
assembly held while parts are joined to it) shares one holding hand node. So a tree of L parts has
L - 1 units, 2L - 1 object nodes, L - 1 motion nodes and L - 1 + (root chains) hand nodes.

A node's ``note`` says what its unit does not: where a lone part was detected (or that the count check
added it) and what a holding hand holds. A unit's motion, joined hand and output nodes leave it empty:
their unit says what they are and why (its ``provenance``), and saying it again on three nodes per
unit made a large atsg.json 8% larger.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..catalog import Catalog
from ..model import Counts, Final, Instance, Node, NodeKind, Unit, UnitOrigin, counts, new_node, new_unit
from .state import Join


@dataclass(frozen=True, slots=True)
class Graph:
    units: tuple[Unit, ...]
    nodes: tuple[Node, ...]
    edges: tuple[tuple[str, str], ...]
    final: Final | None
    open_chains: tuple[int, ...]  # roots of the assemblies with units left unjoined, final one last


def absorb(held: dict[int, dict[str, int]], main_root: int, part_root: int, part: str) -> None:
    """Record in ``held`` (root -> subordinate parts) that ``part_root``'s assembly joined ``main_root``'s."""
    sub = held.pop(main_root, None) or {}
    for t, n in (held.pop(part_root, None) or {}).items():
        sub[t] = sub.get(t, 0) + n
    sub[part] = sub.get(part, 0) + 1
    held[main_root] = sub


class _Holdings:
    """One assembly's subordinate parts, kept ready to be copied out as canonical ``Counts``.

    Each unit changes one or a few types of a multiset that may hold thousands (a product with many
    distinct panels), and every output node needs its own ``Counts``. Sorting the whole multiset again
    for each node made long chains on large assemblies the build's largest cost; keeping the
    ``(type, n)`` pairs and the sorted order of the types makes each node's ``Counts`` a plain copy,
    and the order is sorted again only when a new type arrives.
    """

    __slots__ = ("order", "pairs", "unsorted")

    def __init__(self) -> None:
        self.pairs: dict[str, tuple[str, int]] = {}
        self.order: list[str] = []  # the keys of ``pairs``, sorted unless ``unsorted``
        self.unsorted = False

    def add(self, type_: str, n: int) -> None:
        old = self.pairs.get(type_)
        if old is None:
            self.order.append(type_)
            self.unsorted = True
            self.pairs[type_] = (type_, n)
        else:
            self.pairs[type_] = (type_, old[1] + n)

    def counts(self) -> Counts:
        if self.unsorted:
            self.order.sort()  # a sorted run plus a few new types: about one pass for timsort
            self.unsorted = False
        return tuple(map(self.pairs.__getitem__, self.order))


def _leaf_note(inst: Instance) -> str:
    if inst.origin is UnitOrigin.COUNT_ADDED:
        return "added by the count check"
    if inst.origin is UnitOrigin.REPEATED:
        return (f"a copy of detection {inst.position + 1} of image {inst.image} (score {inst.score:g}): "
                "the image's step is done more than once")
    return f"detected in image {inst.image} (detection {inst.position + 1}, score {inst.score:g})"


def rebuild(catalog: Catalog, joins: tuple[Join, ...], instances: tuple[Instance, ...]) -> Graph:
    """Return the units, nodes and edges of ``joins`` in execution order, and the finished product."""
    nodes: list[Node] = []
    edges: list[tuple[str, str]] = []
    units: list[Unit] = []
    current: dict[int, str] = {}  # root -> its assembly's latest object node
    held: dict[int, _Holdings] = {}  # root -> subordinate parts, as in that node
    holding: dict[int, str] = {}  # root -> its chain's holding hand node
    actions: dict[tuple[str, str], tuple[str, str]] = {}  # (main, part) -> (motion, hand), looked up once
    # Enum .value is a Python-level descriptor call; a unit reads it for up to three nodes.
    origin_text = {o: o.value for o in UnitOrigin}
    regrouped = origin_text[UnitOrigin.REGROUPED]
    object_kind, motion_kind, hand_kind = NodeKind.OBJECT, NodeKind.MOTION, NodeKind.HAND
    add_node, add_edges, add_unit = nodes.append, edges.extend, units.append
    objects = 0  # object nodes made so far: o1, o2, ...

    # The loop body runs once per unit (100,000 at 10,000 images): a unit's two inputs are looked up
    # inline rather than through a helper, which cost a call per input.
    for k, j in enumerate(joins, start=1):
        main_root, part_root, image = j.main_root, j.part_root, j.image
        action = actions.get((j.main, j.part))
        if action is None:
            action = actions[(j.main, j.part)] = (catalog.motion(j.main, j.part), catalog[j.part].hand)
        motion, hand = action
        unit_origin = origin_text[j.origin]
        moved = j.origin is UnitOrigin.REGROUPED  # its lone inputs are marked regrouped too
        main_in = current.get(main_root)
        if main_in is None:  # a lone part's own object node, made when it first takes part in a unit
            inst = instances[main_root]
            objects += 1
            main_in = f"o{objects}"
            add_node(new_node(main_in, object_kind, inst.type, image, (), main_root,
                              regrouped if moved else origin_text[inst.origin], _leaf_note(inst)))
        part_in = current.pop(part_root, None)
        if part_in is None:
            inst = instances[part_root]
            objects += 1
            part_in = f"o{objects}"
            add_node(new_node(part_in, object_kind, inst.type, image, (), part_root,
                              regrouped if moved else origin_text[inst.origin], _leaf_note(inst)))
        hold = holding.get(main_root)
        if hold is None:
            hold = holding[main_root] = f"g{len(holding) + 1}"
            add_node(new_node(hold, hand_kind, catalog[j.main].hand, image, origin="holding",
                              note=f"holds the {j.main} assembly while parts are joined to it"))
        objects += 1
        m_id, h_id, out = f"m{k}", f"h{k}", f"o{objects}"
        add_node(new_node(m_id, motion_kind, motion, image, (), None, unit_origin))
        add_node(new_node(h_id, hand_kind, hand, image, (), None, "joined"))

        sub = held.get(main_root)
        if sub is None:
            sub = held[main_root] = _Holdings()
        gained = held.pop(part_root, None)
        if gained is not None:
            for t, n in gained.pairs.values():
                sub.add(t, n)
        sub.add(j.part, 1)
        add_node(new_node(out, object_kind, j.main, image, sub.counts(), None, "built"))
        current[main_root] = out
        add_edges(((main_in, m_id), (part_in, m_id), (h_id, m_id), (hold, m_id), (m_id, out)))
        add_unit(new_unit(f"u{k}", image, motion, j.main, j.part, hand, j.origin, main_root, part_root,
                          main_in, part_in, out, m_id, h_id, hold, j.note))

    open_chains = [r for r in holding if r in current]
    final = None
    if joins:
        root = joins[-1].main_root
        open_chains.remove(root)
        open_chains.append(root)
        parts = dict(held[root].pairs.values())
        parts[instances[root].type] = parts.get(instances[root].type, 0) + 1
        final = Final(instances[root].type, counts(parts))
    return Graph(tuple(units), tuple(nodes), tuple(edges), final, tuple(open_chains))
