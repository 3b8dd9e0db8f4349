"""The product catalog: part types, the action relationship, and its validation.

A catalog is read from YAML (see ``examples/office-chair/catalog.yaml``)::

    product: office-chair
    regroup: true                 # optional, pass 1 step 5
    parts:
      seat:  {role: body, rank: 6, count: 1, hand: gripper, aliases: ["Seat"]}
      screw: {role: fastener, rank: 1, count: 8, hand: wrench, article: "100001"}
    actions:
      - {main: seat, part: screw, motion: screw}     # "*" matches any type
    tools:                        # optional: tools supplied in the box (not parts)
      - {name: a100092, article: "100092", count: 1}
    guessed: [parts.seat.count]   # optional: fields a reader guessed rather than read (atsg catalog)

:func:`parse_catalog` validates a loaded mapping (pydantic) and returns a frozen :class:`Catalog`;
reading the file is :mod:`atsg.io.files`' job.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from . import limits
from .errors import CatalogError, LabelError, MissingActionError
from .model import Role
from .validation import describe

WILDCARD = "*"


@dataclass(frozen=True, slots=True)
class PartType:
    """One kind of part; ``count`` is how many the finished product holds."""

    name: str
    role: Role
    rank: int
    count: int
    hand: str
    aliases: tuple[str, ...] = ()
    # Template images of this part (paths relative to the catalog), for the template detector.
    templates: tuple[str, ...] = ()
    # The manual's 6-digit article number of this part, when the inventory prints one.
    article: str | None = None

    @property
    def is_fastener(self) -> bool:
        return self.role is Role.FASTENER

    @property
    def precedence(self) -> tuple[bool, int]:
        """Sort key for "more main": any body part outranks any fastener, then the rank decides."""
        return (self.role is Role.BODY, self.rank)


@dataclass(frozen=True, slots=True)
class ActionRule:
    main: str
    part: str
    motion: str


@dataclass(frozen=True, slots=True)
class Tool:
    """A tool supplied with the product (an allen key): not a part, so never detected or counted."""

    name: str
    article: str | None = None
    count: int = 1


@dataclass(frozen=True, slots=True)
class Catalog:
    """A validated catalog. Lookups are precomputed; they are derived data, so not compared.
    ``guessed`` lists the fields (``parts.NAME.KEY``) a reader guessed rather than read."""

    product: str
    parts: tuple[PartType, ...]
    actions: tuple[ActionRule, ...]
    regroup: bool = True
    tools: tuple[Tool, ...] = ()
    guessed: tuple[str, ...] = ()
    _types: Mapping[str, PartType] = field(init=False, repr=False, compare=False, hash=False)
    _labels: Mapping[str, str] = field(init=False, repr=False, compare=False, hash=False)
    _rules: Mapping[tuple[str, str], str] = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        types = {p.name: p for p in self.parts}
        labels = {p.name: p.name for p in self.parts}
        for p in self.parts:
            labels.update((a, p.name) for a in p.aliases)
        object.__setattr__(self, "_types", MappingProxyType(types))
        object.__setattr__(self, "_labels", MappingProxyType(labels))
        object.__setattr__(self, "_rules", MappingProxyType({(r.main, r.part): r.motion for r in self.actions}))

    def __getitem__(self, name: str) -> PartType:
        return self._types[name]

    def __contains__(self, name: object) -> bool:
        return name in self._types

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parts)

    @property
    def labels(self) -> tuple[str, ...]:
        """Every label a detection may carry: type names, then aliases."""
        return tuple(self._labels)

    @property
    def label_types(self) -> Mapping[str, str]:
        """Every label a detection may carry, with the type it stands for (read-only)."""
        return self._labels

    def resolve(self, label: str) -> str:
        """Return the type a detection label stands for; raise :class:`LabelError` naming the choices."""
        try:
            return self._labels[label]
        except KeyError:
            choices = ", ".join(repr(x) for x in self._labels)
            raise LabelError(f"unknown label {label!r}; the catalog knows {choices}") from None

    def motion(self, main: str, part: str) -> str:
        """Return the motion joining ``part`` onto ``main``: the most specific rule wins (exact pair,
        then exact part, then exact main, then ``*``/``*``)."""
        rules = self._rules
        for key in ((main, part), (WILDCARD, part), (main, WILDCARD), (WILDCARD, WILDCARD)):
            found = rules.get(key)
            if found is not None:
                return found
        raise MissingActionError(main, part)


# --- schema ---------------------------------------------------------------------------------------


class _Part(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
    role: Literal["body", "fastener"]
    rank: int
    count: int = Field(ge=1)
    hand: str = Field(min_length=1)
    aliases: list[str] = []
    templates: list[str] = []
    article: str | None = Field(default=None, pattern=r"^[0-9]{6}$")


class _Tool(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
    name: str = Field(min_length=1)
    article: str | None = Field(default=None, pattern=r"^[0-9]{6}$")
    count: int = Field(default=1, ge=1)


class _Rule(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
    main: str = Field(min_length=1)
    part: str = Field(min_length=1)
    motion: str = Field(min_length=1)


class _Catalog(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    product: str = Field(min_length=1)
    parts: dict[str, _Part] = Field(min_length=1)
    actions: list[_Rule] = Field(min_length=1)
    regroup: bool = True
    tools: list[_Tool] = []
    guessed: list[str] = []

    @field_validator("parts")
    @classmethod
    def _names(cls, parts: dict[str, _Part]) -> dict[str, _Part]:
        if WILDCARD in parts:
            raise ValueError(f"{WILDCARD!r} is reserved for action rules and cannot name a part type")
        return parts


def parse_catalog(data: object) -> Catalog:
    """Validate a loaded YAML mapping and return the :class:`Catalog`.

    Raises :class:`CatalogError` naming the key and the fault (the caller adds the file name).
    """
    parts_given = data.get("parts") if isinstance(data, dict) else None
    if isinstance(parts_given, dict):  # counted before a model is made of each
        limits.check(len(parts_given), limits.CATALOG_TYPES, "part types in the catalog")
    try:
        raw = _Catalog.model_validate(data)
    except ValidationError as exc:
        raise CatalogError(describe(exc)) from None
    for name, p in raw.parts.items():
        limits.check(p.count, limits.CATALOG_PARTS, f"parts.{name}.count")
    limits.check(sum(p.count for p in raw.parts.values()), limits.CATALOG_PARTS, "parts in the product (all counts)")

    labels: dict[str, str] = {name: name for name in raw.parts}
    parts: list[PartType] = []
    for name, p in raw.parts.items():
        for alias in p.aliases:
            owner = labels.get(alias)
            if owner is not None and owner != name:
                raise CatalogError(f"parts.{name}.aliases: {alias!r} already names {owner!r}")
            labels[alias] = name
        aliases = tuple(dict.fromkeys(p.aliases))
        parts.append(PartType(name, Role(p.role), p.rank, p.count, p.hand, aliases, tuple(p.templates), p.article))

    seen: dict[tuple[str, str], int] = {}
    for i, rule in enumerate(raw.actions):
        for key in ("main", "part"):
            value = getattr(rule, key)
            if value != WILDCARD and value not in raw.parts:
                known = ", ".join(raw.parts)
                raise CatalogError(f"actions.{i}.{key}: unknown part type {value!r} (known: {known})")
        pair = (rule.main, rule.part)
        if pair in seen:
            raise CatalogError(f"actions.{i}: the pair {rule.main}/{rule.part} already has rule {seen[pair]}")
        seen[pair] = i
    actions = tuple(ActionRule(r.main, r.part, r.motion) for r in raw.actions)
    for i, path in enumerate(raw.guessed):
        keys = path.split(".")
        if len(keys) != 3 or keys[0] != "parts" or keys[1] not in raw.parts or keys[2] not in _Part.model_fields:
            raise CatalogError(f"guessed.{i}: {path!r} names no part field (write parts.NAME.KEY)")
    tools = tuple(Tool(t.name, t.article, t.count) for t in raw.tools)
    return Catalog(raw.product, tuple(parts), actions, raw.regroup, tools, tuple(dict.fromkeys(raw.guessed)))
