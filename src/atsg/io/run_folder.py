"""The run folder's files, each with one typed reader and one writer: the one place that knows their shapes.

    images.json      ImageIndex: where each instruction image came from (schema ``atsg-images/1``)
    detections.json  Manual: what was detected in each image (:mod:`atsg.io.detections`, read here
                     with or without a catalog)
    run.json         RunRecord: what made the folder, and the files each finished stage wrote
                     (schema ``atsg-run/1``)
    plan.json        Plan: through :mod:`atsg.plan.plan_json` (schema ``atsg-plan/1``)
    sim.json         a simulated run (schema ``atsg-sim/1``, :mod:`atsg.sim.sim_json`), in the folder itself
                     (``atsg sim``'s output folder) or in its ``sim/``: :func:`find_sim`
    images/, overlays/  PNG files named after the images: :func:`image_file`, :func:`find_images`

A folder is written by :mod:`atsg.pipeline` (``atsg run``) stage by stage; ``atsg eval``, ``atsg report``
and the ``labels`` detector read it through the functions here.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from ..catalog import Catalog
from ..errors import AtsgError, FileFormatError, InputError
from ..limits import GRAPH_BYTES, IMAGE_BYTES
from ..model import ImageKind, Manual
from .detections import read_detections
from .files import check_schema, read_json
from .guard import file_name
from .inputs import read_bytes

if TYPE_CHECKING:  # plan.json's reader lives with the planner
    from ..plan.timeline import Plan

IMAGES = "images.json"
DETECTIONS = "detections.json"
RUN = "run.json"
PLAN = "plan.json"
SIM = "sim.json"
SIM_DIR = "sim"
SIM_SCHEMA = "atsg-sim/1"
DECODE = "decode.json"  # what decoding took and refused (atsg.decode.records)
ATSG = "atsg.json"
IMAGES_DIR = "images"
OVERLAYS_DIR = "overlays"

_T = TypeVar("_T")

IMAGES_SCHEMA = "atsg-images/1"
RUN_SCHEMA = "atsg-run/1"
DECODE_SCHEMA = "atsg-decode/1"
_PICTURES = (".png", ".jpg", ".jpeg")


def image_file(name: str) -> str:
    """Return the path, inside the run folder, of instruction image ``name``'s PNG (an image's name comes
    from a file or a manifest: :func:`atsg.io.guard.file_name` makes it a safe file name)."""
    return f"{IMAGES_DIR}/{file_name(name, '.png')}"


def overlay_file(name: str) -> str:
    """Return the path, inside the run folder, of image ``name``'s overlay PNG."""
    return f"{OVERLAYS_DIR}/{file_name(name, '.png')}"


# --- images.json ----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ImageEntry:
    """One instruction image: its file, its page (1-based, and the page's name), its region of the page in
    page pixels, its kind, and its step number among the step images (``None`` for a parts list)."""

    image: str
    file: str
    page: int
    page_name: str
    region: tuple[int, int, int, int]
    kind: ImageKind
    step: int | None


@dataclass(frozen=True, slots=True)
class ImageIndex:
    """``images.json``: the manual the images were cut from, the dpi its pages were read at, the images."""

    source: str
    dpi: float
    images: tuple[ImageEntry, ...]


def image_index(rows: list[tuple[str, int, str, tuple[int, int, int, int], ImageKind]], source: str,
                dpi: float) -> ImageIndex:
    """Return the index of images given as ``(name, page, page name, region, kind)``, numbering the steps."""
    steps = 0
    entries = []
    for name, page, page_name, region, kind in rows:
        steps += kind is not ImageKind.PARTS
        entries.append(ImageEntry(name, image_file(name), page, page_name, region, kind,
                                  None if kind is ImageKind.PARTS else steps))
    return ImageIndex(source, dpi, tuple(entries))


def dump_images(index: ImageIndex) -> str:
    """Return the text of ``images.json``."""
    rows = [{"image": e.image, "file": e.file, "page": e.page, "page_name": e.page_name, "region": list(e.region),
             "kind": e.kind.value, "step": e.step} for e in index.images]
    return json.dumps({"schema": IMAGES_SCHEMA, "source": index.source, "dpi": index.dpi, "images": rows},
                      indent=1) + "\n"


@contextmanager
def _fields_of(what: str) -> Iterator[None]:
    """Turn a missing key or a wrong type met while reading ``what`` (say "an images.json") into one line."""
    try:
        yield
    except KeyError as exc:
        raise FileFormatError(f"not {what}: missing field {exc.args[0]!r}") from None
    except (TypeError, ValueError, AttributeError) as exc:
        raise FileFormatError(f"not {what}: {exc}") from None


def _read(folder: Path, name: str, parse: Callable[[Any], _T]) -> _T:
    """Return ``parse`` of ``folder/name``'s JSON; every fault is raised naming the file."""
    path = folder / name
    try:
        return parse(read_json(path, cap=GRAPH_BYTES))
    except AtsgError as exc:
        raise exc.with_path(path) from None


def _int(v: Any, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise TypeError(f"{what} must be an integer, not {v!r}")
    return v


def _str(v: Any, what: str) -> str:
    if not isinstance(v, str):
        raise TypeError(f"{what} must be a string, not {v!r}")
    return v


def parse_images(data: Any) -> ImageIndex:
    """Return the :class:`ImageIndex` of a parsed ``images.json``; raise if it is not one (or another version)."""
    data = check_schema(data, IMAGES_SCHEMA, "an images.json")
    with _fields_of("an images.json"):
        dpi = data["dpi"]
        if isinstance(dpi, bool) or not isinstance(dpi, int | float):
            raise TypeError(f"dpi must be a number, not {dpi!r}")
        entries = []
        for i, r in enumerate(data["images"]):
            at = f"images.{i}"
            region = r["region"]
            if not isinstance(region, list) or len(region) != 4:
                raise TypeError(f"{at}.region must be 4 integers")
            step = r["step"]
            entries.append(ImageEntry(_str(r["image"], f"{at}.image"), _str(r["file"], f"{at}.file"),
                                      _int(r["page"], f"{at}.page"), _str(r["page_name"], f"{at}.page_name"),
                                      (_int(region[0], f"{at}.region"), _int(region[1], f"{at}.region"),
                                       _int(region[2], f"{at}.region"), _int(region[3], f"{at}.region")),
                                      ImageKind(r["kind"]), None if step is None else _int(step, f"{at}.step")))
        return ImageIndex(_str(data["source"], "source"), float(dpi), tuple(entries))


def read_images(folder: Path) -> ImageIndex:
    """Read ``folder/images.json``; every fault is raised naming the file."""
    return _read(folder, IMAGES, parse_images)


# --- decode.json -----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class DecodeNote:
    """A candidate decoding did not treat as the detector would have: refused at or above its threshold,
    or taken below it; in instruction image ``image`` (step ``step``), with decoding's reason."""

    step: int
    image: str
    label: str
    score: float
    threshold: float
    taken: bool
    reason: str


@dataclass(frozen=True, slots=True)
class DecodeRecord:
    """What ``decode.json`` says for a person: the candidates in all and taken, the images searched
    greedily, the types taken again for pass 2, why the detector's own choice was kept (or empty), and
    every refused or taken-below-threshold candidate."""

    candidates: int
    taken: int
    fallbacks: tuple[str, ...]
    repairs: tuple[str, ...]
    reverted: str
    notes: tuple[DecodeNote, ...]


def parse_decode(data: Any) -> DecodeRecord:
    """Return the :class:`DecodeRecord` of a parsed ``decode.json``; raise if it is not one."""
    data = check_schema(data, DECODE_SCHEMA, "a decode.json")
    with _fields_of("a decode.json"):
        notes: list[DecodeNote] = []
        total = 0
        for i, im in enumerate(data["images"]):
            name, step = _str(im["image"], f"images.{i}.image"), _int(im["step"], f"images.{i}.step")
            for c in im["candidates"]:
                total += 1
                taken, score, limit = c["taken"], float(c["score"]), float(c["threshold"])
                reason = _str(c["reason"], f"images.{i}.candidates.reason")
                if not isinstance(taken, bool):
                    raise TypeError(f"images.{i}.candidates.taken must be true or false")
                if reason.startswith("refused") or (taken and score < limit):
                    notes.append(DecodeNote(step, name, _str(c["label"], f"images.{i}.candidates.label"), score,
                                            limit, taken, reason))
        return DecodeRecord(total, _int(data["taken"], "taken"),
                            tuple(_str(f, "fallbacks") for f in data["fallbacks"]),
                            tuple(_str(r, "repairs") for r in data["repairs"]), _str(data.get("reverted", ""),
                                                                                      "reverted"), tuple(notes))


def read_decode(folder: Path) -> DecodeRecord | None:
    """Read ``folder/decode.json``, or return None when the run did not decode; faults name the file."""
    return _read(folder, DECODE, parse_decode) if (folder / DECODE).is_file() else None


# --- detections.json, plan.json -------------------------------------------------------------------


def read_run_detections(folder: Path, catalog: Catalog | None = None) -> Manual:
    """Read ``folder/detections.json``: labels resolved by ``catalog``, or taken as they are without one
    (a run folder's own detections name catalog types already)."""
    return read_detections(folder / DETECTIONS, catalog)


def read_plan(folder: Path) -> Plan:
    """Read ``folder/plan.json`` through the planner's own reader; every fault is raised naming the file."""
    from ..plan import plan_json

    return _read(folder, PLAN, plan_json.load)


def find_sim(folder: Path) -> Path | None:
    """Return the sim.json of ``folder``: its own (an ``atsg sim`` output folder), else ``sim/sim.json``."""
    for path in (folder / SIM, folder / SIM_DIR / SIM):
        if path.is_file():
            return path
    return None


def read_sim(path: Path) -> dict[str, Any]:
    """Read a sim.json (``path``: :func:`find_sim`'s) as the plain value it is; faults name the file."""
    return _read(path.parent, path.name, lambda data: check_schema(data, SIM_SCHEMA, "a sim.json"))


# --- images/ --------------------------------------------------------------------------------------


def _natural(p: Path) -> list[Any]:
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", p.name)]


def find_images(folder: Path, names: list[str]) -> dict[str, bytes]:
    """Return ``{image name: file bytes}`` for the instruction images in ``folder``.

    A file matches an image whose name is the file's name or its stem; when no name matches but the
    folder holds exactly one picture per image, they are paired in natural order (page-2 before page-10).
    Overlays (a name holding ``overlay``) are not instruction images and are left out.
    """
    if not folder.is_dir():
        return {}
    files = sorted((p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in _PICTURES
                    and "overlay" not in p.stem.lower()), key=_natural)
    by_key: dict[str, Path] = {}
    for p in files:
        by_key.setdefault(p.name, p)
        by_key.setdefault(p.stem, p)
    found = {n: by_key.get(n) or by_key.get(Path(n).stem) or by_key.get(_file_stem(n) or n) for n in names}
    pairs = {n: p for n, p in found.items() if p is not None}
    if not pairs and len(files) == len(names):
        pairs = dict(zip(names, files, strict=True))
    # The report is meant to be shared: a picture that links out of the run folder is not embedded.
    return {n: read_bytes(p, IMAGE_BYTES, folder.parent, "run folder's image") for n, p in pairs.items()}


def _file_stem(name: str) -> str | None:
    """Return the stem of the file ``atsg run`` writes image ``name`` to (see :func:`image_file`)."""
    try:
        return file_name(name)
    except InputError:
        return None


# --- run.json -------------------------------------------------------------------------------------

Scalar = str | int | float | bool | None


@dataclass(frozen=True, slots=True)
class StageRecord:
    """One finished stage of a run and the files (or folders, ending in ``/``) it wrote."""

    stage: str
    files: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class RunRecord:
    """``run.json``: the manual and catalog a run read, its options, the stages it finished in order,
    when a stage could not run, which one and why (``stopped``, ``reason``), and what decoding did
    (``decoding``: its counts, as :func:`atsg.decode.records.counts` makes them; empty when it did not run)."""

    manual: str
    catalog: str
    options: tuple[tuple[str, Scalar], ...]
    stages: tuple[StageRecord, ...] = ()
    stopped: str | None = None
    reason: str | None = None
    decoding: tuple[tuple[str, Scalar], ...] = ()

    def files(self) -> tuple[str, ...]:
        """Every file the finished stages wrote, in the order they wrote them."""
        return tuple(f for s in self.stages for f in s.files)


def dump_run(record: RunRecord) -> str:
    """Return the text of ``run.json``."""
    value: dict[str, Any] = {"schema": RUN_SCHEMA, "manual": record.manual, "catalog": record.catalog,
                             "options": dict(record.options),
                             "stages": [{"stage": s.stage, "files": list(s.files)} for s in record.stages]}
    if record.stopped is not None:
        value["stopped"] = {"stage": record.stopped, "reason": record.reason}
    if record.decoding:
        value["decoding"] = dict(record.decoding)
    return json.dumps(value, indent=1) + "\n"


def _scalar(v: Any, what: str) -> Scalar:
    if v is None or isinstance(v, str | int | float | bool):
        return v
    raise TypeError(f"{what} must be a number, a string, a boolean or null, not {v!r}")


def parse_run(data: Any) -> RunRecord:
    """Return the :class:`RunRecord` of a parsed ``run.json``; raise if it is not one (or another version)."""
    data = check_schema(data, RUN_SCHEMA, "a run.json")
    with _fields_of("a run.json"):
        options = data["options"]
        if not isinstance(options, dict):
            raise TypeError("options must be a mapping")
        stages = []
        for i, s in enumerate(data["stages"]):
            files = s["files"]
            if not isinstance(files, list):
                raise TypeError(f"stages.{i}.files must be a list")
            stages.append(StageRecord(_str(s["stage"], f"stages.{i}.stage"),
                                      tuple(_str(f, f"stages.{i}.files") for f in files)))
        stopped = data.get("stopped")
        decoding = data.get("decoding", {})
        if not isinstance(decoding, dict):
            raise TypeError("decoding must be a mapping")
        return RunRecord(_str(data["manual"], "manual"), _str(data["catalog"], "catalog"),
                         tuple((str(k), _scalar(v, f"options.{k}")) for k, v in options.items()), tuple(stages),
                         None if stopped is None else _str(stopped["stage"], "stopped.stage"),
                         None if stopped is None else _str(stopped["reason"], "stopped.reason"),
                         tuple((str(k), _scalar(v, f"decoding.{k}")) for k, v in decoding.items()))


def read_run_record(folder: Path) -> RunRecord:
    """Read ``folder/run.json``; every fault is raised naming the file."""
    return _read(folder, RUN, parse_run)
