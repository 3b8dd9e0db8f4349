"""Reading structured files with one-line errors, and writing outputs atomically.

A failed run must leave no half-written file: :class:`AtomicDir` stages every output in a temporary
folder beside the target and moves the files into place only when all of them were written.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from types import TracebackType
from typing import Any, TypeVar

import orjson
import yaml

from .. import limits
from ..errors import AtsgError, FileFormatError, SchemaVersionError
from ..gcpause import collector_paused
from . import guard, inputs, strict
from .yaml_events import UNHANDLED, load_plain

_T = TypeVar("_T")


def _read(path: Path, read: Callable[[Path], _T]) -> _T:
    """Return ``read(path)``; raise :class:`FileFormatError` naming ``path`` if it is missing or unreadable."""
    try:
        return read(path)
    except FileNotFoundError:
        raise FileFormatError("no such file", path) from None
    except IsADirectoryError:
        raise FileFormatError("is a folder, not a file", path) from None
    except UnicodeDecodeError:
        raise FileFormatError("not a UTF-8 text file", path) from None
    except OSError as exc:
        raise FileFormatError(f"cannot read: {exc.strerror}", path) from None


def _text(data: bytes) -> str:
    """Return ``data`` as ``Path.read_text`` reads a file: UTF-8, with universal newlines."""
    return data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")


def read_text(path: str | Path, root: Path | None = None, cap: int = limits.TEXT_BYTES) -> str:
    """Return the text of ``path`` (inside ``root`` if given, see :mod:`atsg.io.inputs`); raise
    :class:`FileFormatError` if it is missing, unreadable, not a regular file or too large."""
    return _read(Path(path), lambda p: _text(inputs.read_bytes(p, cap, root, "text file")))


def read_json(path: str | Path, root: Path | None = None, cap: int = limits.JSON_BYTES) -> Any:
    """Return the parsed JSON of ``path`` (inside ``root`` if given, at most ``cap`` bytes), with the
    line and column of a syntax error; numbers, text and nesting are held to :mod:`atsg.io.strict`'s rules."""
    p = Path(path)
    data = _read(p, lambda q: inputs.read_bytes(q, cap, root, "JSON file"))
    with collector_paused():
        # orjson parses a large file two to three times as fast as the json module, from the bytes as
        # read (no text made first: 7% of reading a large atsg.json). It is stricter (no NaN, no integer
        # beyond 64 bits, no lone surrogate) and checks the UTF-8 too: whatever it refuses goes to the
        # json module, which decides what is an error and words it as we always did.
        try:
            return orjson.loads(data)
        except orjson.JSONDecodeError as exc:
            if "depth limit" in str(exc):
                raise limits.LimitError(f"nested more than {limits.JSON_NESTING} levels deep", path) from None
    text = _read(p, lambda _: _text(data))  # the bytes already read, as read_text would give them
    try:
        with collector_paused():
            value = json.loads(text, **strict.JSON_HOOKS)
            strict.check_value(value, limits.JSON_NESTING)
            return value
    except json.JSONDecodeError as exc:
        raise FileFormatError(f"not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}",
                              path) from None
    except RecursionError:
        raise limits.LimitError(f"nested more than {limits.JSON_NESTING} levels deep", path) from None
    except AtsgError as exc:
        raise exc.with_path(path) from None


def check_schema(data: Any, expected: str, what: str) -> dict[str, Any]:
    """Return ``data`` when it is a document of schema ``expected`` (``what`` names the file kind, as
    "an atsg.json"); raise :class:`FileFormatError` when it has no schema, :class:`SchemaVersionError`
    when it has another."""
    if not isinstance(data, dict) or "schema" not in data:
        raise FileFormatError(f"not {what}: no 'schema' field")
    if data["schema"] != expected:
        raise SchemaVersionError(f"schema {data['schema']!r} is not {expected!r}, the version this atsg reads")
    return data


def read_yaml(path: str | Path, root: Path | None = None) -> Any:
    """Return the parsed YAML of ``path`` (inside ``root`` if given), with the line and column of a
    syntax error; numbers, text, keys and nesting are held to :mod:`atsg.io.strict`'s rules."""
    text = read_text(path, root)
    try:
        try:
            with collector_paused():
                value = load_plain(text)  # the same value, from libyaml's events: see yaml_events
                if value is not UNHANDLED:
                    return value
                value = yaml.load(text, Loader=strict.STRICT_FAST)
                strict.check_value(value, limits.YAML_NESTING)
                return value
        except yaml.YAMLError as exc:
            if "nesting depth" in str(exc):  # libyaml's own limit, met scanning ahead of our count
                raise limits.LimitError(f"nested more than {limits.YAML_NESTING} levels deep", path) from None
        # libyaml words its faults differently and marks some elsewhere: parse again with PyYAML's own
        # parser, which gives the message and position we always gave (and decides what is an error).
        value = yaml.load(text, Loader=strict.STRICT_PURE)
        strict.check_value(value, limits.YAML_NESTING)
        return value
    except RecursionError:
        raise limits.LimitError(f"nested more than {limits.YAML_NESTING} levels deep", path) from None
    except AtsgError as exc:
        raise exc.with_path(path) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "syntax error"
        raise FileFormatError(f"not valid YAML: {problem}{where}", path) from None


Content = str | bytes | Iterable[bytes | memoryview]  # text (written as UTF-8), bytes, or pieces written in turn


def write_files(folder: Path, contents: Mapping[str, Content]) -> list[str]:
    """Write each ``name -> content`` into ``folder`` (sub-folders made); return the names.

    Meant for the staging folder of an :class:`AtomicDir`, so that the files appear all at once or not at all.
    """
    for name, data in contents.items():
        target = guard.inside(folder, name)
        target.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(data, str):
            target.write_text(data, encoding="utf-8")
        elif isinstance(data, bytes):
            target.write_bytes(data)
        else:
            with target.open("wb") as f:
                f.writelines(data)
    return list(contents)


def write_atomically(out: Path, contents: Mapping[str, Content]) -> list[str]:
    """Write ``contents`` into ``out`` all at once (see :class:`AtomicDir`); return the names written."""
    return write_as_made(out, (contents,))


def write_as_made(out: Path, batches: Iterable[Mapping[str, Content]]) -> list[str]:
    """Write each batch of ``name -> content`` into ``out`` as ``batches`` makes it, all appearing at once
    (see :class:`AtomicDir`); return the names written.

    A background thread writes one batch while the caller's iterator makes the next: the kernel copies a
    large file (atsg.json is 136 MB at 100,000 parts) without holding the GIL, so report.md is made
    meanwhile; content in pieces is made by that thread too, piece by piece as it is written. A fault
    in making or writing leaves ``out`` untouched, as with :func:`write_atomically`.
    """
    names: list[str] = []
    with AtomicDir(out) as stage, ThreadPoolExecutor(max_workers=1, thread_name_prefix="atsg-write") as pool:
        pending = [pool.submit(write_files, stage, batch) for batch in batches]
        for done in pending:
            names.extend(done.result())
    return names


class AtomicDir:
    """Stage files for ``target``; on a clean exit move them in, on an error leave ``target`` untouched.

    Use as ``with AtomicDir(out) as stage: (stage / "atsg.json").write_text(...)``.
    """

    def __init__(self, target: str | Path) -> None:
        self.target = Path(target)
        self.stage: Path | None = None

    def __enter__(self) -> Path:
        self.stage = guard.open_stage(self.target)  # refuses a --out that is not ours to write
        return self.stage

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        assert self.stage is not None
        try:
            if kind is None:
                guard.commit_folder(self.target, self.stage)  # refuses to replace an input
                self.target.mkdir(parents=True, exist_ok=True)
                for item in sorted(self.stage.iterdir()):
                    dest = self.target / item.name
                    if dest.is_dir() and not dest.is_symlink():
                        shutil.rmtree(dest)
                    os.replace(item, dest)
        finally:
            shutil.rmtree(self.stage, ignore_errors=True)
