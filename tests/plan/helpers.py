"""Cells and tiny hand-made ATSGs for the plan tests, and the one check every scheduler test runs.

:func:`tiny` builds an :class:`~atsg.model.Atsg` straight from a list of joins, so a test can state the
exact graph it needs: ``tiny(("a", "b", "gripper"), ("a", "s1", "wrench"))`` joins instance ``b`` onto
``a``'s assembly with the gripper, then ``s1`` with the wrench. An instance's type is its name without
trailing digits; a name that was the root of a built assembly stands for that whole assembly.
"""

from __future__ import annotations

import copy
import random
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from atsg.model import Atsg, Final, Instance, Node, NodeKind, NodeOrigin, Stats, Totals, Unit, UnitOrigin
from atsg.plan import Options, Plan, Problem, problem, schedule
from atsg.plan.cell import Cell, parse_cell
from atsg.plan.validate import violation

ROOT = Path(__file__).resolve().parents[2]
CELLS = ROOT / "cells"
FAST = Options(time_limit=5.0, workers=1)

Join = tuple[str, str, str] | tuple[str, str, str, str]  # (main, part, hand[, motion])


@cache
def cell_data(name: str) -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load((CELLS / f"{name}.yaml").read_text())
    return data


def cell_dict(name: str = "dual-arm", **changes: Any) -> dict[str, Any]:
    """Return a shipped cell as loaded YAML, top-level keys replaced."""
    return {**copy.deepcopy(cell_data(name)), **changes}


def cell(name: str = "dual-arm", **changes: Any) -> Cell:
    return parse_cell(cell_dict(name, **changes))


def _type(name: str) -> str:
    return name.rstrip("0123456789") or name


def tiny(*joins: Join, holding: dict[str, str] | None = None, product: str = "tiny") -> Atsg:
    """Return the ATSG of ``joins`` (see the module docstring); ``holding`` maps a root to its holding hand."""
    ids: dict[str, int] = {}
    nodes: list[Node] = []
    current: dict[str, str] = {}
    objects = [0]

    def new_object() -> str:
        objects[0] += 1
        return f"o{objects[0]}"

    def lone(name: str) -> str:
        if name not in ids:
            ids[name] = len(ids)
            nid = new_object()
            nodes.append(Node(nid, NodeKind.OBJECT, _type(name), 1, (), ids[name]))
            current[name] = nid
        return current[name]

    units: list[Unit] = []
    roots: dict[str, str] = {}
    for k, join in enumerate(joins, start=1):
        main, part, hand = join[:3]
        motion = join[3] if len(join) == 4 else ("screw" if hand == "wrench" else "place")
        mi, pi = lone(main), lone(part)
        out = new_object()
        nodes.append(Node(out, NodeKind.OBJECT, _type(main), 1, origin=NodeOrigin.BUILT))
        current[main] = out
        del current[part]
        if main not in roots:
            roots[main] = f"g{len(roots) + 1}"
            hold = (holding or {}).get(main, "gripper")
            nodes.append(Node(roots[main], NodeKind.HAND, hold, 1, origin=NodeOrigin.HOLDING))
        nodes.append(Node(f"h{k}", NodeKind.HAND, hand, 1, origin=NodeOrigin.JOINED))
        units.append(Unit(f"u{k}", 1, motion, _type(main), _type(part), hand, UnitOrigin.DETECTED, ids[main],
                          ids[part], mi, pi, out, f"m{k}", f"h{k}", roots[main], "hand-made"))
    instances = tuple(Instance(i, _type(n), 1, i, 1.0) for n, i in ids.items())
    return Atsg(product, True, tuple(units), tuple(nodes), (), instances, (), Stats((), Totals()),
                Final(_type(joins[0][0]), ()) if joins else None)


def random_atsg(parts: int, tools: tuple[str, ...], rng: random.Random) -> Atsg:
    """Return a random assembly of ``parts`` parts: random pairs of live assemblies joined, random tools."""
    live = [f"p{i}" for i in range(parts)]
    joins: list[Join] = []
    while len(live) > 1:
        main, part = rng.sample(live, 2)
        live.remove(part)
        joins.append((main, part, rng.choice(tools), "place"))
    return tiny(*joins, holding={name: rng.choice(tools) for name in (j[0] for j in joins)})


def checked(prob: Problem, scheduler: str, options: Options = FAST) -> Plan:
    """Return the plan of ``scheduler``, after the validator (independently of ``schedule``'s own check)."""
    plan = schedule(prob, scheduler, options)
    assert violation(prob, plan) is None
    return plan


__all__ = ["CELLS", "FAST", "ROOT", "cell", "cell_dict", "checked", "problem", "random_atsg", "tiny"]
