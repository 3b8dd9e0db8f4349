"""The ATSG against the true one: the unit sequence, unit by unit, and the corrections it took.

A unit is compared as ``(image, motion, main, part)``. The run's image numbers are first mapped to
the truth's through the image pairing (a split that differs renumbers the steps), so a unit in the
right step compares equal however the pages were cut.
"""

from __future__ import annotations

import difflib
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..model import Atsg

UnitKey = tuple[int, str, str, str]


@dataclass(frozen=True, slots=True)
class UnitDiff:
    """One difference: a true unit the ATSG lacks (``missing``), one it has in excess (``extra``)."""

    kind: str
    unit: UnitKey

    def __str__(self) -> str:
        image, motion, main, part = self.unit
        return f"{self.kind}: image {image}: {motion} {main} <- {part}"


@dataclass(frozen=True, slots=True)
class SequenceScore:
    """``exact``: the unit sequences are equal; ``same_units``: equal per image, order aside;
    ``diffs``: what differs, in sequence order; ``corrections``: how many of each kind the ATSG made."""

    exact: bool
    same_units: bool
    consistent: bool
    truth: tuple[UnitKey, ...]
    ours: tuple[UnitKey, ...]
    diffs: tuple[UnitDiff, ...]
    corrections: tuple[tuple[str, int], ...]
    corrected: tuple[str, ...]


def compare_units(graph: Atsg, truth_units: Sequence[UnitKey], step_map: Mapping[int, int]) -> SequenceScore:
    """Return how the units of ``graph`` compare with ``truth_units``; ``step_map`` takes the run's
    step numbers to the truth's (a step with no true counterpart keeps its number, negated)."""
    ours = tuple((step_map.get(u.image, -u.image), u.motion, u.main, u.part) for u in graph.units)
    want = tuple((int(u[0]), str(u[1]), str(u[2]), str(u[3])) for u in truth_units)
    diffs: list[UnitDiff] = []
    matcher = difflib.SequenceMatcher(a=want, b=ours, autojunk=False)
    for op, a0, a1, b0, b1 in matcher.get_opcodes():
        if op == "equal":
            continue
        diffs.extend(UnitDiff("missing", u) for u in want[a0:a1])
        diffs.extend(UnitDiff("extra", u) for u in ours[b0:b1])
    tally = Counter(c.kind.value for c in graph.corrections)
    corrected = tuple(f"{c.kind.value}: {c.type} (image {step_map.get(c.image, -c.image)}): {c.reason}"
                      for c in graph.corrections)
    return SequenceScore(ours == want, Counter(ours) == Counter(want), graph.consistent, want, ours, tuple(diffs),
                         tuple(sorted(tally.items())), corrected)
