"""Rebuild the graph from the corrected units: object, motion and hand nodes, child-part information.

Each unit has its own motion node and a hand node for its joined input; every root chain (the
assembly held while parts are joined to it) shares one holding hand node. So a tree of L parts has
L - 1 units, 2L - 1 object nodes, L - 1 motion nodes and L - 1 + (root chains) hand nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..catalog import Catalog
from ..model import Final, Instance, Node, NodeKind, Unit, UnitOrigin, counts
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


def _leaf_note(inst: Instance) -> str:
    if inst.origin is UnitOrigin.COUNT_ADDED:
        return "added by the count check"
    return f"detected in image {inst.image} (detection {inst.position + 1}, score {inst.score:g})"


def rebuild(catalog: Catalog, joins: tuple[Join, ...], instances: tuple[Instance, ...]) -> Graph:
    """Return the units, nodes and edges of ``joins`` in execution order, and the finished product."""
    nodes: list[Node] = []
    edges: list[tuple[str, str]] = []
    units: list[Unit] = []
    current: dict[int, str] = {}  # root -> its assembly's latest object node
    held: dict[int, dict[str, int]] = {}  # root -> subordinate parts, as in that node
    holding: dict[int, str] = {}  # root -> its chain's holding hand node
    objects = 0

    def new_object() -> str:
        nonlocal objects
        objects += 1
        return f"o{objects}"

    def object_node(root: int, image: int, unit_origin: UnitOrigin) -> str:
        node = current.get(root)
        if node is None:
            inst = instances[root]
            node = new_object()
            origin = UnitOrigin.REGROUPED.value if unit_origin is UnitOrigin.REGROUPED else inst.origin.value
            nodes.append(Node(node, NodeKind.OBJECT, inst.type, image, (), root, origin, _leaf_note(inst)))
            current[root] = node
        return node

    for k, j in enumerate(joins, start=1):
        motion = catalog.motion(j.main, j.part)
        hand = catalog[j.part].hand
        main_in = object_node(j.main_root, j.image, j.origin)
        part_in = object_node(j.part_root, j.image, j.origin)
        hold = holding.get(j.main_root)
        if hold is None:
            hold = holding[j.main_root] = f"g{len(holding) + 1}"
            nodes.append(Node(hold, NodeKind.HAND, catalog[j.main].hand, j.image, origin="holding",
                              note=f"holds the {j.main} assembly while parts are joined to it"))
        m_id, h_id, out = f"m{k}", f"h{k}", new_object()
        nodes.append(Node(m_id, NodeKind.MOTION, motion, j.image, origin=j.origin.value, note=j.note))
        nodes.append(Node(h_id, NodeKind.HAND, hand, j.image, origin="joined", note=f"handles the {j.part}"))

        absorb(held, j.main_root, j.part_root, j.part)
        nodes.append(Node(out, NodeKind.OBJECT, j.main, j.image, counts(held[j.main_root]), None, "built",
                          f"{j.main} after unit u{k}"))
        del current[j.part_root]
        current[j.main_root] = out
        edges.extend(((main_in, m_id), (part_in, m_id), (h_id, m_id), (hold, m_id), (m_id, out)))
        units.append(Unit(f"u{k}", j.image, motion, j.main, j.part, hand, j.origin, j.main_root, j.part_root,
                          main_in, part_in, out, m_id, h_id, hold, j.note))

    open_chains = [r for r in holding if r in current]
    final = None
    if joins:
        root = joins[-1].main_root
        open_chains.remove(root)
        open_chains.append(root)
        parts = dict(held[root])
        parts[instances[root].type] = parts.get(instances[root].type, 0) + 1
        final = Final(instances[root].type, counts(parts))
    return Graph(tuple(units), tuple(nodes), tuple(edges), final, tuple(open_chains))
