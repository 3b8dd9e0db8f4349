"""The schema of a cell's YAML (pydantic), and its faults in one line: what :func:`atsg.plan.cell.parse_cell`
validates a loaded mapping against before it makes the frozen :class:`~atsg.plan.cell.Cell`."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..limits import DURATION_S

Seconds = Annotated[float, Field(ge=0, le=DURATION_S, allow_inf_nan=False)]


class _Arm(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
    name: str = Field(min_length=1)
    tools: list[str] = Field(min_length=1)
    start_tool: str | None = None


class _Durations(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
    pick: Seconds
    move: Seconds
    release: Seconds


class _Motion(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)
    default: Seconds
    parts: dict[str, Seconds] = {}


class CellModel(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    cell: str = Field(min_length=1)
    holding: Literal["fixture", "arm"] = "fixture"
    tool_change: Seconds
    arms: list[_Arm] = Field(min_length=1)
    durations: _Durations
    motions: dict[str, Seconds | _Motion] = Field(min_length=1)
    scene: dict[str, Any] | None = None  # the cell in 3D, for atsg sim (atsg.sim.scene reads it)


def _where(loc: tuple[int | str, ...]) -> str:
    if loc[:1] == ("motions",) and len(loc) >= 3:
        loc = loc[:2] + loc[3:]  # drop the name of the union's branch pydantic tried
    return ".".join(str(x) for x in loc) or "(top level)"


def message(exc: ValidationError) -> str:
    errors = exc.errors()
    first = errors[0]
    union = first["loc"][:1] == ("motions",) and len(first["loc"]) >= 3
    if union and first["type"] == "float_type":
        # a motion is a number or a mapping: a mapping's fault lies in its own branch
        first = next((e for e in errors if len(e["loc"]) > 3), first)
    msg = "missing" if first["type"] == "missing" else first["msg"]
    if first["type"] == "greater_than_equal":
        msg = f"a duration must be >= 0 (got {first['input']})"
    elif first["type"] == "float_type" and union and len(first["loc"]) == 3:
        msg = "a motion is a number of seconds or {default: seconds, parts: {type: seconds}}"
    elif first["type"] == "too_short" and first["loc"] == ("arms",):
        msg = "the cell needs at least one arm"
    return f"{_where(first['loc'])}: {msg}"
