"""The ATSG as a networkx graph, for people who want to run their own graph algorithms."""

from __future__ import annotations

from typing import Any

from .model import Atsg


def to_networkx(graph: Atsg) -> Any:
    """Return a ``networkx.DiGraph`` of ``graph``: one node per ATSG node, with its attributes
    (``kind``, ``name``, ``image``, ``parts`` as a dict, ``origin``), and its edges (inputs and hands
    point at motions, motions at outputs)."""
    import networkx as nx  # imported here: only callers of this function pay for it

    g = nx.DiGraph(product=graph.product, consistent=graph.consistent)
    for n in graph.nodes:
        g.add_node(n.id, kind=n.kind.value, name=n.name, image=n.image, parts=dict(n.parts),
                   origin=n.origin, instance=n.instance, note=n.note)
    g.add_edges_from(graph.edges)
    return g
