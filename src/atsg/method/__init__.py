"""The ATSG method as a pure function: ``build(catalog, manual) -> Atsg``.

    pass1.read_images   presence, incorporated and new parts, expansion, regrouping   (per image)
    repeat.repeat       a step marked "Nx": copies 2..N of its units                    (per such image)
    collate.collate     pass 2: drop stray parts, remove excess, add missing            (whole manual)
    rebuild.rebuild     units -> object/motion/hand nodes and edges, the final product
    stats.tabulate      the paper's Tables II and III
"""

from __future__ import annotations

from ..catalog import Catalog
from ..errors import EmptyManualError
from ..gcpause import collector_paused
from ..model import Atsg, Manual, counts
from .collate import collate
from .pass1 import read_images
from .rebuild import rebuild
from .stats import tabulate

__all__ = ["build"]


def build(catalog: Catalog, manual: Manual, *, min_score: float = 0.0) -> Atsg:
    """Build and correct the ATSG of ``manual``.

    Returns the ATSG; it is ``consistent`` when one product remains and it holds every catalog part
    exactly ``count`` times. Raises :class:`~atsg.errors.EmptyManualError` for a manual without
    instruction images and :class:`~atsg.errors.MissingActionError` for a needed pair with no rule.
    """
    with collector_paused():
        return _build(catalog, manual, min_score)


def _build(catalog: Catalog, manual: Manual, min_score: float) -> Atsg:
    steps = manual.steps
    if not steps:
        raise EmptyManualError("the manual has no instruction image (every image is empty or a parts page)")
    kept = manual.above(min_score)
    below = tuple(len(a.detections) - len(b.detections) for a, b in zip(steps, kept.steps, strict=True))
    p1 = read_images(catalog, kept, below)
    fixed = collate(catalog, p1)
    graph = rebuild(catalog, fixed.joins, fixed.instances)
    types = {inst.id: inst.type for inst in fixed.instances}
    stats = tabulate(graph.units, graph.nodes, p1.traces, p1.records, fixed.corrections, types)

    problems: list[str] = []  # each makes the result inconsistent (exit code 1 from the CLI)
    if len(graph.open_chains) > 1:
        names = ", ".join(f"{fixed.instances[r].type} (from image {fixed.instances[r].image})"
                          for r in graph.open_chains)
        problems.append(f"the manual does not converge: {len(graph.open_chains)} assemblies remain: {names}")
    want = counts({p.name: p.count for p in catalog.parts})
    if graph.final is None:
        problems.append("no unit was built: nothing was ever joined")
    elif graph.final.parts != want:
        have = dict(graph.final.parts)
        diff = ", ".join(f"{t} {have.get(t, 0)}/{n}" for t, n in want if have.get(t, 0) != n)
        problems.append(f"the final {graph.final.main} does not hold the catalog's parts: {diff}")
    consistent = not fixed.conflict and not problems
    return Atsg(catalog.product, consistent, graph.units, graph.nodes, graph.edges, fixed.instances,
                p1.records, stats, graph.final, fixed.corrections, (*fixed.warnings, *problems), min_score)
