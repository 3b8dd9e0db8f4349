"""A robot cell: its arms and their tools, the time of every primitive, and how the main assembly is held.

A cell is read from YAML (``cells/dual-arm.yaml``)::

    cell: dual-arm
    holding: fixture            # or ``arm``: a second arm holds the main assembly while a part is joined
    tool_change: 5.0            # seconds
    arms:
      - {name: left, tools: [gripper, wrench], start_tool: gripper}
    durations: {pick: 1.5, move: 2.0, release: 0.5}
    motions:
      place: 3.0
      insert: {default: 4.0, parts: {caster: 2.5}}   # per-part-type overrides

:func:`parse_cell` validates a loaded mapping (pydantic) and returns a frozen :class:`Cell` whose times are
integer **ticks** (milliseconds), so schedules add and compare times exactly. Each arm has its own rack of
the tools it lists and carries one at a time.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from ..errors import AtsgError, CellError
from ..io.files import read_yaml
from .bundled import BUNDLED_CELLS, BUNDLED_DIR

TICKS = 1000  # ticks per second


def ticks(seconds: float) -> int:
    """Return ``seconds`` as whole ticks (milliseconds)."""
    return round(seconds * TICKS)


def seconds(t: int | float) -> float:
    """Return ticks as seconds, rounded to the tick."""
    if type(t) is int:
        # Whole ticks over 1000 already give the float nearest the 3-decimal value, which is what
        # round(., 3) returns; it costs ten times the division, and a large plan's files call this
        # millions of times.
        return t / TICKS
    return round(t / TICKS, 3)


class Holding(StrEnum):
    FIXTURE = "fixture"  # any free arm works on the main assembly, which a fixture holds
    ARM = "arm"  # a second arm is tied up holding the main assembly for the whole task


@dataclass(frozen=True, slots=True)
class Arm:
    name: str
    tools: tuple[str, ...]
    start_tool: str


@dataclass(frozen=True, slots=True)
class Motion:
    """The duration of one motion in ticks, with per-part-type overrides ``(type, ticks)``."""

    name: str
    default: int
    parts: tuple[tuple[str, int], ...] = ()

    def time(self, part: str) -> int:
        for name, t in self.parts:
            if name == part:
                return t
        return self.default


@dataclass(frozen=True, slots=True)
class Cell:
    """A validated robot cell; every time is in ticks."""

    name: str
    arms: tuple[Arm, ...]
    tool_change: int
    pick: int
    move: int
    release: int
    motions: tuple[Motion, ...]
    holding: Holding = Holding.FIXTURE

    @property
    def arm_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.arms)

    def motion(self, name: str) -> Motion | None:
        """Return the named motion, or None when the cell has no duration for it."""
        for m in self.motions:
            if m.name == name:
                return m
        return None

    def carriers(self, tool: str) -> tuple[int, ...]:
        """Return the indices of the arms that may carry ``tool``."""
        return tuple(i for i, a in enumerate(self.arms) if tool in a.tools)


def parse_cell(data: object) -> Cell:
    """Validate a loaded YAML mapping and return the :class:`Cell`.

    Raises :class:`CellError` naming the key and the fault (the caller adds the file name): a negative
    duration, an empty arm list, a start tool the arm does not carry, two arms of one name, ``holding: arm``
    with a single arm.
    """
    from pydantic import ValidationError  # the schema loads when a cell is first read, not at start-up

    from .cell_schema import CellModel, message

    try:
        raw = CellModel.model_validate(data)
    except ValidationError as exc:
        raise CellError(message(exc)) from None
    arms: list[Arm] = []
    for i, a in enumerate(raw.arms):
        if any(b.name == a.name for b in arms):
            raise CellError(f"arms.{i}.name: two arms are named {a.name!r}")
        start = a.tools[0] if a.start_tool is None else a.start_tool
        if start not in a.tools:
            raise CellError(f"arms.{i}.start_tool: {start!r} is not among the arm's tools ({', '.join(a.tools)})")
        arms.append(Arm(a.name, tuple(dict.fromkeys(a.tools)), start))
    holding = Holding(raw.holding)
    if holding is Holding.ARM and len(arms) < 2:
        raise CellError("holding: 'arm' ties up a second arm to hold the main assembly; this cell has one arm")
    motions = tuple(
        Motion(name, ticks(m), ()) if isinstance(m, float)
        else Motion(name, ticks(m.default), tuple((p, ticks(t)) for p, t in m.parts.items()))
        for name, m in raw.motions.items())
    d = raw.durations
    return Cell(raw.cell, tuple(arms), ticks(raw.tool_change), ticks(d.pick), ticks(d.move), ticks(d.release),
                motions, holding)


def read_cell_data(cell: str | Path) -> tuple[object, str]:
    """Return the loaded YAML of the cell at path ``cell`` (or the bundled cell of that name) and where
    it was read from (the path, or ``NAME (bundled)``): what :func:`read_cell` parses, and what
    ``atsg sim`` reads the cell's ``scene:`` from."""
    path = Path(cell)
    if not path.exists() and str(cell) in BUNDLED_CELLS:
        return read_yaml(BUNDLED_DIR / f"{cell}.yaml"), f"{cell} (bundled)"
    return read_yaml(path), str(path)


def read_cell(cell: str | Path) -> tuple[Cell, str]:
    """Return the cell at path ``cell``, or the bundled cell of that name, and where it was read from
    (the path, or ``NAME (bundled)``); raise a one-line error naming that place."""
    data, where = read_cell_data(cell)
    try:
        return parse_cell(data), where
    except AtsgError as exc:
        raise exc.with_path(where) from None
