"""Pass 1: read the instruction images in order and expand each into units (spec, "Pass 1")."""

from __future__ import annotations

from dataclasses import dataclass

from ..catalog import Catalog
from ..model import Detection, ImageRecord, Instance, Manual
from .expand import expand
from .presence import Seen, see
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


def read_image(live: Live, units: Units, facts: TypeFacts, image: int, dets: tuple[Detection, ...],
               instances: list[Instance], n: int = 1) -> tuple[Seen, list[tuple[int, str]]]:
    """Read one instruction image into ``live``, ``units`` and ``instances`` (all changed in place), done
    ``n`` times when it is marked "Nx"; return what it saw and the (root, type) of every part regrouped out.

    The one reading of an image, so that decoding's replay of pass 1 builds what pass 1 will."""
    seen = see(live, facts, image, dets, instances)
    if n <= 1:
        return seen, expand(live, units, facts, image, seen)
    # "Nx": read once, then done again (spec, "Repeated steps")
    others, order, inserted = others_of(live, seen, n), len(units.order), len(units.inserted)
    moved = expand(live, units, facts, image, seen)
    repeat(live, units, instances, image, n, seen, units.made_since(order, inserted), others)
    return seen, moved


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
        seen, moved = read_image(live, units, facts, i, img.detections, instances, img.repeat)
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
