"""Pass 1: read the instruction images in order and expand each into units (spec, "Pass 1")."""

from __future__ import annotations

from dataclasses import dataclass

from ..catalog import Catalog
from ..model import ImageRecord, Instance, Manual
from .expand import expand
from .presence import see
from .repeat import others_of, repeat
from .state import ImageTrace, Join, Live, TypeFacts, Units


@dataclass(frozen=True, slots=True)
class Pass1:
    """Units in execution order, every part instance, what each image saw, and the live assemblies
    left at the end that never took part in a unit (``lone``). The assemblies with units that stay
    unjoined are found by the rebuild, after pass 2 has corrected the units."""

    joins: tuple[Join, ...]
    instances: tuple[Instance, ...]
    traces: tuple[ImageTrace, ...]
    records: tuple[ImageRecord, ...]
    lone: tuple[int, ...]


def read_images(catalog: Catalog, manual: Manual, below: tuple[int, ...] = ()) -> Pass1:
    """Run pass 1 over the instruction images of ``manual`` (numbered from 1).

    ``below`` gives, per instruction image, how many detections ``min_score`` dropped (for the record).
    """
    facts = TypeFacts.of(catalog)
    live = Live()
    units = Units()
    instances: list[Instance] = []
    traces: list[ImageTrace] = []
    records: list[ImageRecord] = []
    for i, img in enumerate(manual.steps, start=1):
        seen = see(live, facts, i, img.detections, instances)
        if img.repeat > 1:  # "Nx": read once, then done again (spec, "Repeated steps")
            others, order, inserted = others_of(live, seen, img.repeat), len(units.order), len(units.inserted)
            moved = expand(live, units, facts, i, seen)
            repeat(live, units, instances, i, img.repeat, seen, units.made_since(order, inserted), others)
        else:
            moved = expand(live, units, facts, i, seen)
        present = tuple((a.root, seen.main_position.get(a.root, -1)) for a, _ in seen.present)
        traces.append(ImageTrace(i, present, tuple(seen.incorporated), tuple(moved)))
        records.append(ImageRecord(i, img.name, tuple(seen.records), below[i - 1] if below else 0, img.repeat,
                                   img.step))
    return Pass1(
        tuple(units.flat()),
        tuple(instances),
        tuple(traces),
        tuple(records),
        tuple(a.root for a in live.lone()),
    )
