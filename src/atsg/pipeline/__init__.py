"""A manual's pages in, its run folder out: ``run_manual(manual, catalog, out, RunOptions(...)) -> RunResult``.

The stages, each writing its files into ``out`` as it completes, each batch atomically:

    detect   ingest the pages, cut the instruction images, detect: images/, overlays/, images.json,
             detections.json
    build    the ATSG: atsg.json, report.md, drawings, report.html; the overlays redrawn with its corrections
    plan     the plan for the robot cell (unless ``cell`` is None) and the report refreshed with it

and ``run.json`` (:class:`~atsg.io.run_folder.RunRecord`) rewritten with each, naming the stages done.
A stage that cannot run (a join the catalog has no rule for, a unit the cell cannot do) raises its
one-line :class:`~atsg.errors.AtsgError` and the earlier stages' files stay, with the reason in run.json.
What the cell lacks for the catalog's actions and hands is found before anything is detected.
This is what ``atsg run`` calls; a batch runner calls it the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import replace
from itertools import chain
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from ..errors import AtsgError, CellError, EmptyManualError, InputError, MissingActionError
from ..io import inputs
from ..io import run_folder as rf
from ..io.catalog import read_catalog
from ..io.files import Content, write_as_made, write_atomically
from ..method import build as build_atsg
from ..model import Atsg, Image, ImageKind, Manual
from .options import Hooks, RunOptions, RunResult
from .write import (
    REPORT,
    atsg_outputs,
    corrected_overlays,
    detection_files,
    plan_files,
    png,
    report_page,
    write_atsg,
    write_plan,
    write_report,
)

if TYPE_CHECKING:  # the planner, the detectors and the ingest (numpy, OpenCV, pdfium) load where used
    from ..detect.base import Detector
    from ..ingest.model import InstructionImage
    from ..model import Detection
    from ..plan import Plan

    # How a caller may run the detector over a manual's images: detections per image, in order, calling
    # its last argument with each image's index as it is done.
    DetectAll = Callable[[Detector, Sequence[InstructionImage], Callable[[int], None]], list[tuple[Detection, ...]]]

__all__ = ["Hooks", "RunOptions", "RunResult", "png", "report_page", "run_manual", "write_atsg", "write_plan",
           "write_report"]


def _check_choices(options: RunOptions) -> None:
    from ..detect.registry import DETECTOR_NAMES
    from ..plan.schedulers import SCHEDULERS

    if options.detector not in DETECTOR_NAMES:
        raise InputError(f"--detector: unknown detector {options.detector!r}; choose from {', '.join(DETECTOR_NAMES)}")
    if options.cell is not None and options.scheduler not in SCHEDULERS:
        raise InputError(f"--scheduler: unknown scheduler {options.scheduler!r}; choose from {', '.join(SCHEDULERS)}")


class _Folder:
    """The run folder as the stages fill it: each stage's files appear at once, with run.json naming them."""

    def __init__(self, out: Path, record: rf.RunRecord, hooks: Hooks) -> None:
        self.out, self.record, self.hooks = out, record, hooks

    def publish(self, stage: str, batches: Iterable[Mapping[str, Content]]) -> rf.StageRecord:
        """Write ``stage``'s ``batches`` (each written while the next is made) and run.json naming them, all
        appearing at once; return the stage's record."""
        names: list[str] = []

        def with_record() -> Iterator[Mapping[str, Content]]:
            for batch in batches:
                names.extend(batch)
                yield batch
            folders = tuple(dict.fromkeys(n.split("/")[0] + "/" if "/" in n else n for n in names))
            self.record = replace(self.record, stages=(*self.record.stages, rf.StageRecord(stage, folders)))
            yield {rf.RUN: rf.dump_run(self.record)}

        write_as_made(self.out, with_record())
        done = self.record.stages[-1]
        self.hooks.stage(done)
        return done

    def stopped(self, stage: str, exc: AtsgError) -> None:
        """Say in run.json why ``stage`` could not run, when an earlier stage wrote files."""
        if not self.record.stages:
            return
        self.record = replace(self.record, stopped=stage, reason=str(exc).replace("\n", " "))
        write_atomically(self.out, {rf.RUN: rf.dump_run(self.record)})


class ManualReading(Protocol):
    """What :mod:`atsg.read` read of a manual's print before detection, when the catalog came from the
    manual itself (``atsg run`` without ``--catalog``): :func:`run_manual` uses it as below."""

    @property
    def files(self) -> Mapping[str, bytes | str]: ...  # the proposed catalog's files, for OUT/catalog/

    def images(self) -> list[InstructionImage]: ...  # one per printed step, cut by the step numbers

    def printed(self, image: InstructionImage) -> tuple[int, int | None, int | None]: ...  # repeat, step, page

    def with_callouts(self, images: list[InstructionImage], found: list[tuple[Detection, ...]],
                      types: frozenset[str]) -> list[tuple[Detection, ...]]: ...


def run_manual(manual: Path, catalog: Path, out: Path, options: RunOptions = RunOptions(),
               hooks: Hooks = Hooks(), *, detector: Detector | None = None, detect: DetectAll | None = None,
               reading: ManualReading | None = None) -> RunResult:
    """Read the manual at ``manual`` (a PDF, a folder of page images or a YAML manifest), detect the parts
    of ``catalog`` in it, build the ATSG and plan it, writing each stage into ``out`` as it completes.

    Returns the :class:`RunResult`. Raises an :class:`~atsg.errors.AtsgError` with a one-line message for
    input it cannot use: before anything is written for a bad catalog, cell, option or manual, or a cell
    that lacks a motion or a tool the catalog's actions or hands name; after the stages before it were
    written for a stage that cannot run.

    ``detector`` is one already made from this catalog and options (a batch makes it once for all the
    manuals of a catalog); ``detect`` runs it over the images (default: ``detect_all`` in ``jobs``
    processes; a Ray batch fans the images of a large manual out as tasks of their own). ``reading`` is
    what :mod:`atsg.read` read of the print: its step images replace the gutter split, each image carries
    its printed step, page and repeat mark ("2x": ``repeat``), its callouts add evidence of the hardware a
    step uses, and the proposed catalog is written into ``out/catalog/`` with the detection stage.

    The files it reads are protected from its writers for the call only (:func:`atsg.io.inputs.scope`):
    a second call into the same ``out`` may replace what the first one wrote.
    """
    with inputs.scope():
        return _run_manual(manual, catalog, out, options, hooks, detector, detect, reading)


def _run_manual(manual: Path, catalog: Path, out: Path, options: RunOptions, hooks: Hooks,
                detector: Detector | None, detect: DetectAll | None, reading: ManualReading | None) -> RunResult:
    from ..plan.cell import read_cell
    from ..plan.needs import lacks

    _check_choices(options)
    # The cell first: a bad cell is bad input, found before any work is done or written.
    the_cell = None if options.cell is None else read_cell(options.cell)
    from ..detect import DETECTORS, DetectorInput, detect_all
    from ..ingest import instruction_images
    from ..ingest.cutfrom import read_cuts
    from ..ingest.pagekinds import classify, parse_parts_pages

    auto, listed = parse_parts_pages(options.parts_pages)
    cat = read_catalog(catalog)
    if the_cell is not None and (missing := lacks(cat, the_cell[0])):
        raise CellError(f"cell {the_cell[0].name!r} lacks {'; '.join(missing)}, which {catalog} needs to plan "
                        "(add them to the cell, or run with no plan: --cell none)", the_cell[1])
    spec = DETECTORS[options.detector]
    det = detector if detector is not None else spec.create(
        DetectorInput(cat, catalog, options.model, options.labels, options.classes, options.threshold))
    thresholds = None
    if options.decode:
        from ..decode.floor import lower

        thresholds = lower(det, options.threshold)  # the detector now hands over its weaker candidates too
    warnings: list[str] = []

    def warn(text: str) -> None:
        warnings.append(text)
        hooks.warn(text)

    if spec.capabilities.templates:
        for part in cat.parts:
            if not part.templates:
                warn(f"{part.name} has no template image: the {options.detector} detector cannot see it")
    if reading is None:
        images = instruction_images(manual, options.dpi, options.gutter, hooks.counter("pages", None))
    else:
        images = reading.images()
    for w in det.check(images):
        warn(w)
    each = _each(hooks.counter("images", len(images)))
    found = detect(det, images, each) if detect else detect_all(det, images, options.jobs, each)
    # The templates tell the parts list they were cut from, whatever the detector saw there.
    cuts = read_cuts(cat, catalog.parent) if auto else ()
    if thresholds is not None:
        from ..decode.floor import kept

        # Page kinds from what the detector keeps (the weak candidates blur a parts list), then the
        # candidates grouped by those kinds.
        shown, _, first = classify(images, kept(found, thresholds), cat, auto=auto, parts_pages=listed, cuts=cuts)
        pages = frozenset(im.page for im, k in zip(shown, first, strict=True) if k is ImageKind.PARTS)
        images, found, kinds = classify(images, found, cat, auto=False, parts_pages=pages)
    else:
        images, found, kinds = classify(images, found, cat, auto=auto, parts_pages=listed, cuts=cuts)
    if reading is not None:  # the print's callouts (see atsg.read.evidence)
        found = reading.with_callouts(images, found, frozenset(cat.names))
    the_manual = Manual(tuple(Image(im.name, dets, kind, *(reading.printed(im) if reading else (1, None, None)))
                              for im, dets, kind in zip(images, found, kinds, strict=True)), str(manual))
    decoded = None
    if thresholds is not None:
        from ..decode import decode as decode_atsg

        decoded = decode_atsg(cat, the_manual, thresholds)
        the_manual = decoded.manual

    from ..decode.records import counts

    folder = _Folder(out, rf.RunRecord(str(manual), str(catalog), options.record(),
                                       decoding=counts(decoded) if decoded is not None else ()), hooks)
    detected = detection_files(the_manual, images, manual, options.dpi, decoded)
    if reading is not None:
        detected.update({f"catalog/{name}": data for name, data in reading.files.items()})
    stages = [folder.publish("detect", [detected])]

    try:
        graph = _build(cat, the_manual, catalog, manual, options, len(images))
    except AtsgError as exc:
        folder.stopped("build", exc)
        raise
    overlays = corrected_overlays(graph, the_manual, images, detected, decoded)
    stages.append(folder.publish("build", chain([overlays], atsg_outputs(graph, options.render))))
    result = RunResult(out, the_manual, graph, None, tuple(warnings), tuple(stages), decoded=decoded)
    if the_cell is None or not graph.consistent:
        return result
    try:
        plan, files = _plan(graph, the_cell, options, out)
    except AtsgError as exc:
        folder.stopped("plan", exc)
        raise
    stages.append(folder.publish("plan", [files]))
    return RunResult(out, the_manual, graph, plan, tuple(warnings), tuple(stages),
                     out / REPORT if REPORT in files else None, decoded)


def read_json_text(content: object) -> object:
    """Return the JSON value of file content made in this run (text or bytes)."""
    import orjson

    assert isinstance(content, str | bytes)
    return orjson.loads(content)


def _each(tick: Callable[[], None]) -> Callable[[int], None]:
    return lambda _: tick()


def _build(cat: object, manual: Manual, catalog: Path, source: Path, options: RunOptions, n_images: int) -> Atsg:
    from ..catalog import Catalog

    assert isinstance(cat, Catalog)
    try:
        return build_atsg(cat, manual, min_score=options.min_score)
    except MissingActionError as exc:
        # Detected, not typed: a missed or false detection may ask for a pair the product never joins.
        raise MissingActionError(exc.main, exc.part, catalog) if options.detector == "labels" else InputError(
            f"{exc.message}; the {options.detector} detector's findings asked for this pair: if the product "
            "never joins them, a part was missed or falsely detected (try --threshold, or --detector labels "
            "with corrected detections)", catalog) from None
    except EmptyManualError as exc:
        raise EmptyManualError(f"{exc.message}; {n_images} image(s) were all taken as parts lists "
                               "(see --parts-pages)", source) from None


def _plan(graph: Atsg, cell: tuple[object, str], options: RunOptions, out: Path) -> tuple[Plan, dict[str, Content]]:
    """Return the plan of ``graph`` and its files, with the report showing it when the folder has a report."""
    from ..plan import Cell, Options, plan_json, problem, schedule
    from ..report import render

    the_cell, where = cell
    assert isinstance(the_cell, Cell)
    try:
        prob = problem(graph, the_cell)
    except InputError as exc:
        raise exc.with_path(where) from None
    plan = schedule(prob, options.scheduler, Options(time_limit=options.time_limit))
    files = plan_files(prob, plan)
    if (out / REPORT).exists():
        # The report shows the plan as plan.json states it (its figures rounded as written), as
        # `atsg report` would show it from the folder.
        written = plan_json.load(read_json_text(files[rf.PLAN]))
        images = rf.find_images(out / rf.IMAGES_DIR, [im.name for im in graph.images])
        files[REPORT] = render(graph, written, images)
    return plan, files
