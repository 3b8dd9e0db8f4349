"""The product description ``atsg synth`` draws a manual from (YAML), and its schema.

    product: office-chair
    steps_per_page: 2                       # optional, 1..4
    parts:
      seat:                                  # catalog fields, then the 3D shape
        {role: body, rank: 6, hand: gripper, shape: [{kind: slab, size: [480, 460, 80], radius: 90}]}
      screw:
        {role: fastener, rank: 1, hand: wrench, shape: [{kind: screw, diameter: 8, length: 30}]}
    actions:                                 # the catalog's action relationship, as in catalog.yaml
      - {main: "*", part: screw, motion: screw}
    steps:
      - main: seat                           # the assembly the step works on (new if none is live)
        pose: [180, 0, 0]                    # how that assembly lies in this step (degrees x, y, z)
        view: [-55, 30]                      # camera azimuth and elevation
        add:                                 # what joins it, each at its place in the main part's frame
          - {part: screw, at: [[-90, 60, -8], [90, 60, -8]], rot: [180, 0, 0], explode: [0, 0, -60]}
          - {part: caster, ring: {n: 5, radius: 312}, backoff: 80}  # 5 places round z; out along own +z
          - {assembly: back_rest, at: [0, -200, 0]}          # a live assembly joined whole
        inset: screw                         # a detail box repeating a part (as real manuals do)
        tighten: screw                       # a hex key and turn arrows on the inserted screws
        focus: [seat_plate]                  # fit the view to these parts (the rest may leave the picture)
        jitter: [10, 5]                      # random change of azimuth and elevation (degrees), by seed
        turn: false                          # a "turn it over" arrow
        repeat: 2                            # "2x": the step is done twice, drawn once (see scene.play)

A shape is a list of primitives (see :mod:`atsg.synth.shapes`), each with ``at``, ``rot`` and ``tone``.
``count`` may be given per part; it must then equal the number of instances the steps use. ``scale``
draws a part larger than its size (as manuals enlarge small hardware); ``view`` is its parts-list view;
``article`` is its 6-digit article number (the ``ikea`` layout prints it; else it draws one by seed).
:func:`parse_product` validates and returns a frozen :class:`Product`; errors are one line naming the key.
"""

from __future__ import annotations

import inspect
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, model_validator

from .. import limits
from ..errors import ProductError
from ..validation import describe
from .shapes import BUILDERS

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Primitive:
    kind: str
    params: tuple[tuple[str, Any], ...]
    at: Vec3 = (0.0, 0.0, 0.0)
    rot: Vec3 = (0.0, 0.0, 0.0)
    tone: int = 255


@dataclass(frozen=True, slots=True)
class PartSpec:
    name: str
    role: str
    rank: int
    hand: str
    shape: tuple[Primitive, ...]
    count: int | None = None
    aliases: tuple[str, ...] = ()
    view: tuple[float, float] | None = None  # the parts list's view of it (azimuth, elevation)
    scale: float = 1.0  # drawn this much larger than its size (manuals enlarge small hardware)
    article: str | None = None  # its 6-digit article number, as flat-pack manuals print it

    @property
    def is_fastener(self) -> bool:
        return self.role == "fastener"

    @property
    def precedence(self) -> tuple[bool, int]:
        return (not self.is_fastener, self.rank)


@dataclass(frozen=True, slots=True)
class Ring:
    """``n`` places evenly around the z axis; ``only`` picks some of them (by index)."""

    n: int
    radius: float
    z: float = 0.0
    phase: float = 0.0
    only: tuple[int, ...] | None = None


@dataclass(frozen=True, slots=True)
class Item:
    """What one entry of a step's ``add`` joins: new parts of ``part`` or the live ``assembly``."""

    part: str | None
    assembly: str | None
    at: tuple[Vec3, ...]
    rot: Vec3
    explode: Vec3
    ring: Ring | None = None
    backoff: float = 0.0  # more explode along each instance's own +z (a screw pulled out of its hole)


@dataclass(frozen=True, slots=True)
class Step:
    main: str
    pose: Vec3
    view: tuple[float, float]
    add: tuple[Item, ...]
    inset: str | None = None
    tighten: str | None = None
    turn: bool = False
    focus: tuple[str, ...] = ()
    jitter: tuple[float, float] = (10.0, 5.0)
    repeat: int = 1


@dataclass(frozen=True, slots=True)
class Product:
    name: str
    parts: Mapping[str, PartSpec]
    actions: tuple[tuple[str, str, str], ...]
    steps: tuple[Step, ...]
    regroup: bool = True
    steps_per_page: int = 2


# --- schema ---------------------------------------------------------------------------------------

_V3 = tuple[float, float, float]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _Part(_Strict):
    role: Literal["body", "fastener"]
    rank: int
    hand: str = Field(min_length=1)
    count: int | None = Field(default=None, ge=1)
    aliases: list[str] = []
    view: tuple[float, float] | None = None
    scale: float = Field(default=1.0, gt=0.0, le=10.0)
    article: str | None = Field(default=None, pattern=r"^[0-9]{6}$")
    shape: list[dict[str, Any]] = Field(min_length=1)


class _Ring(_Strict):
    n: int = Field(ge=1)
    radius: float
    z: float = 0.0
    phase: float = 0.0
    only: list[int] | None = None


class _Item(_Strict):
    part: str | None = None
    assembly: str | None = None
    at: _V3 | list[_V3] = (0.0, 0.0, 0.0)
    ring: _Ring | None = None
    rot: _V3 = (0.0, 0.0, 0.0)
    explode: _V3 = (0.0, 0.0, 0.0)
    backoff: float = 0.0

    @model_validator(mode="after")
    def _one(self) -> _Item:
        if (self.part is None) == (self.assembly is None):
            raise ValueError("give exactly one of 'part' (new parts) or 'assembly' (a live assembly)")
        if self.assembly is not None and (self.ring is not None or isinstance(self.at, list)):
            raise ValueError("an assembly is joined at one place: 'at' is one [x, y, z], no 'ring'")
        if isinstance(self.at, list) and not self.at:
            raise ValueError("'at' lists no place")
        return self


class _Step(_Strict):
    main: str
    pose: _V3 = (0.0, 0.0, 0.0)
    view: tuple[float, float] = (-55.0, 28.0)
    add: list[_Item] = []
    inset: str | None = None
    tighten: str | None = None
    turn: bool = False
    focus: list[str] = []
    jitter: tuple[float, float] = (10.0, 5.0)
    repeat: int = Field(default=1, ge=1, le=9)


class _Product(_Strict):
    product: str = Field(min_length=1)
    regroup: bool = True
    steps_per_page: int = Field(default=2, ge=1, le=4)
    parts: dict[str, _Part] = Field(min_length=1)
    actions: list[dict[str, str]] = Field(min_length=1)
    steps: list[_Step] = Field(min_length=1)


def _kind_model(kind: str) -> type[BaseModel]:
    """Return the pydantic model of one primitive kind, made from its builder's signature."""
    fn = BUILDERS[kind]
    hints = typing.get_type_hints(fn)
    fields: dict[str, Any] = {"kind": (str, ...), "at": (_V3, (0.0, 0.0, 0.0)), "rot": (_V3, (0.0, 0.0, 0.0)),
                              "tone": (int, Field(default=255, ge=0, le=255))}
    for name, param in inspect.signature(fn).parameters.items():
        default = ... if param.default is inspect.Parameter.empty else param.default
        fields[name] = (hints[name], default)
    return create_model(f"shape_{kind}", __config__=ConfigDict(extra="forbid"), **fields)


_KIND_MODELS = {kind: _kind_model(kind) for kind in BUILDERS}


def _where(loc: tuple[int | str, ...]) -> str:
    return ".".join(str(x) for x in loc) or "(top level)"


def _fail(exc: ValidationError, prefix: tuple[int | str, ...] = ()) -> ProductError:
    return ProductError(describe(exc, prefix))


# Every number of a product is a length in mm, an angle in degrees, a count or a factor; none of them is
# anywhere near this, and past it the geometry's products of coordinates overflow to inf.
MAGNITUDE = 1e6


def _bounded(value: object, where: tuple[int | str, ...]) -> None:
    """Raise :class:`ProductError` naming the first number (of a validated document) that is not finite or
    beyond ``MAGNITUDE``."""
    if isinstance(value, dict):
        for k, v in value.items():
            _bounded(v, (*where, str(k)))
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            _bounded(v, (*where, i))
    elif isinstance(value, int | float) and not isinstance(value, bool) and not abs(value) <= MAGNITUDE:
        raise ProductError(f"{_where(where)}: {value!r} is out of range (every number is within +-{MAGNITUDE:g})")


def _primitive(raw: dict[str, Any], where: tuple[int | str, ...]) -> Primitive:
    kind = raw.get("kind")
    if not isinstance(kind, str) or kind not in _KIND_MODELS:
        known = ", ".join(sorted(_KIND_MODELS))
        raise ProductError(f"{_where((*where, 'kind'))}: unknown shape kind {kind!r} (known: {known})")
    try:
        m = _KIND_MODELS[kind].model_validate(raw)
    except ValidationError as exc:
        raise _fail(exc, where) from None
    values = m.model_dump()
    _bounded(values, where)  # after validation: "1e300" is a number once the schema has read it
    params = tuple((k, v) for k, v in values.items() if k not in ("kind", "at", "rot", "tone"))
    try:
        BUILDERS[kind](**dict(params))
    except (ValueError, IndexError, ZeroDivisionError) as exc:
        raise ProductError(f"{_where(where)}: cannot build this {kind}: {exc}") from None
    return Primitive(kind, params, tuple(values["at"]), tuple(values["rot"]), int(values["tone"]))


def _ring(r: _Ring | None) -> Ring | None:
    return None if r is None else Ring(r.n, r.radius, r.z, r.phase, None if r.only is None else tuple(r.only))


def parse_product(data: object) -> Product:
    """Validate a loaded product mapping and return the :class:`Product`.

    Checks the schema and that every name a step uses is a part type; whether the steps can be
    assembled as written is checked when they are played (:func:`atsg.synth.scene.play`).
    Raises :class:`ProductError` naming the key and the fault.
    """
    try:
        raw = _Product.model_validate(data)
    except ValidationError as exc:
        raise _fail(exc) from None
    # Counted before a part is placed or drawn: a ring of two million screws is refused, not drawn.
    instances = 0
    for i, s in enumerate(raw.steps):
        for k, it in enumerate(s.add):
            if it.ring is not None:
                limits.check(it.ring.n, limits.SYNTH_PARTS, f"steps.{i}.add.{k}.ring.n: parts in a ring")
            instances += it.ring.n if it.ring is not None else (len(it.at) if isinstance(it.at, list) else 1)
    limits.check(instances, limits.SYNTH_PARTS, "part instances in the product")
    # After the counts, whose limit says more than a range; shapes are bounded as each is built.
    _bounded(raw.model_dump(exclude={"parts": {"__all__": {"shape"}}}), ())
    parts: dict[str, PartSpec] = {}
    for name, p in raw.parts.items():
        if name == "*":
            raise ProductError("parts.*: '*' is reserved for action rules and cannot name a part type")
        shape = tuple(_primitive(s, ("parts", name, "shape", i)) for i, s in enumerate(p.shape))
        parts[name] = PartSpec(name, p.role, p.rank, p.hand, shape, p.count, tuple(p.aliases), p.view, p.scale,
                               p.article)
    actions: list[tuple[str, str, str]] = []
    for i, rule in enumerate(raw.actions):
        if set(rule) != {"main", "part", "motion"}:
            raise ProductError(f"actions.{i}: a rule has exactly the keys main, part, motion")
        actions.append((rule["main"], rule["part"], rule["motion"]))

    def known(value: str | None, where: str, fastener: bool | None = None) -> None:
        if value is None:
            return
        if value not in parts:
            raise ProductError(f"{where}: unknown part type {value!r} (known: {', '.join(parts)})")
        if fastener is not None and parts[value].is_fastener != fastener:
            need = "is not a fastener" if fastener else "is a fastener; this needs a body part"
            raise ProductError(f"{where}: {value!r} {need}")

    steps: list[Step] = []
    for i, s in enumerate(raw.steps):
        known(s.main, f"steps.{i}.main", fastener=False)
        known(s.inset, f"steps.{i}.inset")
        known(s.tighten, f"steps.{i}.tighten", fastener=True)
        for j, f in enumerate(s.focus):
            known(f, f"steps.{i}.focus.{j}")
        items: list[Item] = []
        for k, it in enumerate(s.add):
            known(it.part, f"steps.{i}.add.{k}.part")
            known(it.assembly, f"steps.{i}.add.{k}.assembly", fastener=False)
            at = tuple(it.at) if isinstance(it.at, list) else (it.at,)
            items.append(Item(it.part, it.assembly, at, it.rot, it.explode, _ring(it.ring), it.backoff))
        steps.append(Step(s.main, s.pose, s.view, tuple(items), s.inset, s.tighten, s.turn, tuple(s.focus),
                          s.jitter, s.repeat))
    return Product(raw.product, parts, tuple(actions), tuple(steps), raw.regroup, raw.steps_per_page)
