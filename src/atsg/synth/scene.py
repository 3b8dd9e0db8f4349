"""Playing a product's steps: which part instances each step shows, where, and the true units.

:func:`play` walks the steps with the live assemblies as state (as the method reads a manual), and
returns one :class:`StepScene` per step: every part instance drawn in it with its pose in the step's
world, the moves (loose parts and where they go), the fasteners to tighten, the inset, and the step's
true assembly units in the method's expansion order (body parts by rank, high to low, then fasteners).
It is also where a product that cannot be assembled as written is refused, naming the step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from ..catalog import Catalog, parse_catalog
from ..errors import AtsgError, ProductError
from .geometry import Array, Mesh, apply, merge, pose, translation
from .product import Item, PartSpec, Product
from .shapes import BUILDERS, HEADED

Unit = tuple[str, str, str]  # (motion, main type, joined type)
A = TypeVar("A")


@dataclass(frozen=True, slots=True, eq=False)
class Shown:
    """One part instance drawn in a step: ``pose`` maps its frame into the step's world; ``mounted``
    says an assembly holds it (else it is loose, or the lone main part)."""

    instance: int
    type: str
    pose: Array
    mounted: bool


@dataclass(frozen=True, slots=True, eq=False)
class Move:
    """One ``add`` entry drawn loose: its instances, and per instance the (loose, target) world points
    of its path (a fastener's tip to its hole; a body part's origin to its place)."""

    item: int
    instances: tuple[int, ...]
    fastener: bool
    paths: tuple[tuple[Array, Array], ...]
    targets: tuple[Array, ...]  # each instance's pose once in place


@dataclass(frozen=True, slots=True, eq=False)
class Turn:
    """An inserted fastener to tighten: its head point and its axis (pointing out of the hole)."""

    point: Array
    axis: Array


@dataclass(frozen=True, slots=True, eq=False)
class StepScene:
    number: int
    shown: tuple[Shown, ...]
    moves: tuple[Move, ...]
    turns: tuple[Turn, ...]
    inset: tuple[str, Array] | None
    units: tuple[Unit, ...]
    view: tuple[float, float]
    jitter: tuple[float, float]
    focus: tuple[str, ...] = ()
    turn_over: bool = False
    repeat: int = 1  # "Nx": done this many times, drawn once; ``units`` holds every copy's units


@dataclass(frozen=True, slots=True, eq=False)
class Play:
    catalog: Catalog
    steps: tuple[StepScene, ...]
    meshes: Mapping[tuple[str, bool], Mesh]  # (type, inserted) -> mesh in the part's frame


@dataclass(slots=True)
class _Member:
    instance: int
    type: str
    pose: Array  # in the assembly root's frame


@dataclass(slots=True)
class _Assembly:
    members: list[_Member]
    joined: int = 0  # units so far

    @property
    def type(self) -> str:
        return self.members[0].type


def part_mesh(spec: PartSpec, inserted: bool) -> Mesh:
    """Return the mesh of one part in its own frame; an inserted screw or nail keeps only its head."""
    meshes: list[Mesh] = []
    for prim in spec.shape:
        m = pose(prim.at, prim.rot)
        for mesh, head in BUILDERS[prim.kind](**dict(prim.params)):
            if inserted and spec.is_fastener and prim.kind in HEADED and not head:
                continue
            meshes.append(mesh.transformed(m) if prim.tone == 255 else mesh.transformed(m).toned(prim.tone))
    out = merge(meshes)
    if spec.scale == 1.0:
        return out
    return Mesh(out.vertices * spec.scale, out.faces, out.groups, out.tones)


def places(item: Item) -> list[Array]:
    """Return the pose (in the main frame) of each instance an ``add`` entry brings."""
    base = pose((0.0, 0.0, 0.0), item.rot)
    if item.ring is None:
        return [translation(at) @ base for at in item.at]
    r = item.ring
    out = []
    for k in range(r.n) if r.only is None else r.only:
        a = r.phase + 360.0 * k / r.n
        c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
        out.append(translation((r.radius * c, r.radius * s, r.z)) @ pose(rot=(0.0, 0.0, a)) @ base)
    return out


def _catalog(product: Product, counts: Mapping[str, int]) -> Catalog:
    data = {
        "product": product.name,
        "regroup": product.regroup,
        "parts": {n: {"role": p.role, "rank": p.rank, "count": counts.get(n, 0), "hand": p.hand,
                      "aliases": list(p.aliases)} for n, p in product.parts.items()},
        "actions": [{"main": m, "part": p, "motion": mo} for m, p, mo in product.actions],
    }
    try:
        return parse_catalog(data)
    except AtsgError as exc:
        raise ProductError(exc.message) from None


def copy_targets(n: int, fresh: bool, main: A, live: list[A], same: list[A],
                 built_again: Callable[[], A]) -> Iterator[tuple[A, Array]]:
    """Yield, for copies 2..``n`` of a step marked "``n``x", the assembly the copy is done on and the turn
    that places the copy's parts on it, keeping ``live`` (most recently changed last) as the method does:
    (a) a main new in the step (``fresh``) is built again (``built_again``), each copy live on its own;
    (b) with ``n - 1`` other live assemblies of the main's type (``same``, the most recent first), the step
    is done on each; (c) otherwise on ``main`` again, turned a further 360/n degrees about z."""
    for k in range(2, n + 1):
        if fresh:
            target = built_again()
            live.append(target)
            yield target, np.eye(4)
        elif len(same) >= n - 1:
            target = same[k - 2]
            live.remove(target)
            live.append(target)
            yield target, np.eye(4)
        else:
            yield main, pose(rot=(0.0, 0.0, 360.0 * (k - 1) / n))


def _copies(n: int, fresh: bool, main: _Assembly, live: list[_Assembly],
            joins: list[tuple[tuple[bool, int], int, str, list[_Member], _Assembly | None]],
            new: Callable[[str], int], where: str, joins_assembly: bool) -> list[Unit]:
    """Do a step marked "``n``x" again ``n - 1`` times, as the method reads the mark (spec, "Repeated
    steps"), and return the copies' units in order. ``joins`` are the step's inputs as drawn once.

    (a) a main new in this step: the sub-assembly is built again, each copy an assembly of its own (live,
    the last copy most recent); (b) a main of which ``n`` assemblies are live: the step is done on each of
    the ``n - 1`` most recent others; (c) otherwise the parts join the same main again, each copy turned
    by a further 360/n degrees about its z axis ("the other side").
    """
    if joins_assembly:
        raise ProductError(f"{where}.repeat: a repeated step joins new parts only (no 'assembly' entry)")
    order = sorted(range(len(joins)), key=lambda j: (not joins[j][0][0], -joins[j][0][1] if joins[j][0][0]
                                                     else 0, j))
    same = [a for a in reversed(live) if a.type == main.type and a is not main]
    units: list[Unit] = []
    for target, turn in copy_targets(n, fresh, main, live, same,
                                     lambda: _Assembly([_Member(new(main.type), main.type, np.eye(4))])):
        for j in order:
            _, _, kind, members, _ = joins[j]
            target.members.extend(_Member(new(m.type), m.type, turn @ m.pose) for m in members)
            target.joined += 1
            units.append(("", target.type, kind))
    return units


def play(product: Product) -> Play:
    """Play the steps of ``product``; return the per-step scenes, the catalog and the part meshes.

    Raises :class:`ProductError` for steps that cannot be assembled as written: an assembly joined
    that is not live, a step whose main is outranked by what joins it, a count that does not match,
    a new part of a type another live assembly is named after, or steps that leave more than one assembly.
    """
    parts = product.parts
    live: list[_Assembly] = []  # most recently changed last
    next_id = 0
    used: dict[str, int] = {}
    scenes: list[StepScene] = []
    meshes = {(n, b): part_mesh(p, b) for n, p in parts.items() for b in (False, True)}
    tips = {n: float(meshes[(n, False)].vertices[:, 2].min()) for n in parts}

    def new(kind: str) -> int:
        nonlocal next_id
        next_id += 1
        used[kind] = used.get(kind, 0) + 1
        return next_id - 1

    for si, step in enumerate(product.steps):
        where = f"steps.{si}"
        main = next((a for a in reversed(live) if a.type == step.main), None)
        fresh = main is None
        if main is None:
            main = _Assembly([_Member(new(step.main), step.main, np.eye(4))])
            live.append(main)
        world = pose(rot=step.pose)
        shown = [Shown(m.instance, m.type, world @ m.pose, k > 0) for k, m in enumerate(main.members)]
        moves: list[Move] = []
        joins: list[tuple[tuple[bool, int], int, str, list[_Member], _Assembly | None]] = []
        for k, item in enumerate(step.add):
            loc = f"{where}.add.{k}"
            explode = translation(item.explode)
            if item.assembly is not None:
                taken = {id(j[4]) for j in joins}  # two entries of one type join two assemblies of it
                other = next((a for a in reversed(live) if a.type == item.assembly and a is not main
                              and id(a) not in taken), None)
                if other is None:
                    raise ProductError(f"{loc}.assembly: no live {item.assembly!r} assembly to join here")
                place = places(item)[0]
                members = [_Member(m.instance, m.type, place @ m.pose) for m in other.members]
                for m in members:
                    shown.append(Shown(m.instance, m.type, world @ explode @ m.pose, m is not members[0]))
                path = (apply(world @ explode @ place, (0, 0, 0)), apply(world @ place, (0, 0, 0)))
                moves.append(Move(k, tuple(m.instance for m in members), False, (path,), (world @ place,)))
                joins.append((parts[other.type].precedence, len(members), other.type, members, other))
                continue
            assert item.part is not None
            spec = parts[item.part]
            # A new part of the main's own type (a second shelf onto the rack) is read as new once the main's
            # detection is matched to the main; beside another live assembly of its type, it would be matched there.
            if any(a.type == item.part and a is not main for a in live):
                raise ProductError(f"{loc}.part: a new {item.part!r} would be read as the live {item.part!r} "
                                   "assembly; give it a part type of its own")
            ids: list[int] = []
            paths: list[tuple[Array, Array]] = []
            targets: list[Array] = []
            for place in places(item):
                inst = new(item.part)
                ids.append(inst)
                loose = world @ explode @ place @ translation((0.0, 0.0, item.backoff))
                shown.append(Shown(inst, item.part, loose, False))
                tip = (0.0, 0.0, tips[item.part]) if spec.is_fastener else (0.0, 0.0, 0.0)
                paths.append((apply(loose, tip), apply(world @ place, (0.0, 0.0, 0.0))))
                targets.append(world @ place)
                joins.append((spec.precedence, 1, item.part, [_Member(inst, item.part, place)], None))
            moves.append(Move(k, tuple(ids), spec.is_fastener, tuple(paths), tuple(targets)))

        mine, mine_size = parts[main.type].precedence, len(main.members)
        for prec, size, kind, _, _ in joins:
            # The method's main is the top-ranked input; ties go to more parts, then to the first drawn (ours).
            if prec > mine or (prec == mine and size > mine_size):
                raise ProductError(f"{where}: {kind!r} outranks the step's main {main.type!r}, so the method "
                                   f"would make it the main; make {kind!r} the main or change the ranks")
        # The method's expansion order: body inputs by rank (high to low), then fasteners, each in drawn order.
        order = sorted(range(len(joins)), key=lambda j: (not joins[j][0][0], -joins[j][0][1] if joins[j][0][0]
                                                         else 0, j))
        units: list[Unit] = []
        for j in order:
            _, _, kind, members, other = joins[j]
            units.append(("", main.type, kind))
            main.members.extend(members)
            main.joined += 1
            if other is not None:
                live.remove(other)
        live.remove(main)
        live.append(main)
        if step.repeat > 1:
            units.extend(_copies(step.repeat, fresh, main, live, joins, new, where,
                                 any(it.assembly for it in step.add)))

        turns: list[Turn] = []
        if step.tighten is not None:
            for m in main.members:
                if m.type == step.tighten:
                    p = world @ m.pose
                    turns.append(Turn(apply(p, (0.0, 0.0, 0.0)), p[:3, :3] @ np.array([0.0, 0.0, 1.0])))
            if not turns:
                raise ProductError(f"{where}.tighten: the {main.type!r} assembly holds no {step.tighten!r}")
        inset: tuple[str, Array] | None = None
        if step.inset is not None:
            spot = next((mv.targets[0] for mv in moves
                         if any(s.type == step.inset for s in shown if s.instance in mv.instances)), None)
            if spot is None:
                spot = next((s.pose for s in shown if s.type == step.inset), None)
            if spot is None:
                raise ProductError(f"{where}.inset: step {si + 1} shows no {step.inset!r}")
            inset = (step.inset, apply(spot, (0.0, 0.0, 0.0)))
        scenes.append(StepScene(si + 1, tuple(shown), tuple(moves), tuple(turns), inset, tuple(units), step.view,
                                step.jitter, step.focus, step.turn, step.repeat))

    if len(live) > 1:
        names = ", ".join(a.type for a in live)
        raise ProductError(f"steps: {len(live)} assemblies remain at the end ({names}); join them in a last step")
    for name, spec in parts.items():
        if name not in used:
            raise ProductError(f"parts.{name}: no step uses it")
        if spec.count is not None and spec.count != used[name]:
            raise ProductError(f"parts.{name}.count: {spec.count}, but the steps use {used[name]}")
    catalog = _catalog(product, used)
    out: list[StepScene] = []
    for sc in scenes:
        units = []
        for _, main_type, kind in sc.units:
            try:
                units.append((catalog.motion(main_type, kind), main_type, kind))
            except AtsgError as exc:
                raise ProductError(f"steps.{sc.number - 1}: {exc.message}") from None
        out.append(StepScene(sc.number, sc.shown, sc.moves, sc.turns, sc.inset, tuple(units), sc.view,
                             sc.jitter, sc.focus, sc.turn_over, sc.repeat))
    return Play(catalog, tuple(out), meshes)
