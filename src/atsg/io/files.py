"""Reading structured files with one-line errors, and writing outputs atomically.

A failed run must leave no half-written file: :class:`AtomicDir` stages every output in a folder beside
the target and swaps the whole folder in only when all of them were written.
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import re
import secrets
import shutil
import sys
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


# A staging folder is named after its target and the process that writes it (".out.atsg-1234-9f2c"), so
# that the staging folders a killed process left behind can be told from those of a live one.
_STAGING = re.compile(r"\.(?P<name>.+)\.atsg-(?P<pid>\d+)-[0-9a-f]{8}(-old)?")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def clean_stale(parent: Path, name: str) -> list[Path]:
    """Remove the staging folders for ``parent/name`` whose process is gone; return what was removed.

    A process killed while writing (or between swapping a folder in and removing the old one) leaves its
    staging folder; the next writer of the same target clears it. One whose process lives is left alone.
    """
    removed: list[Path] = []
    try:
        entries = list(parent.iterdir())
    except OSError:
        return removed
    for entry in entries:
        m = _STAGING.fullmatch(entry.name)
        if m is None or m["name"] != name or int(m["pid"]) == os.getpid() or _alive(int(m["pid"])):
            continue
        if m[3] and not (parent / name).exists():  # killed between the two renames: the old folder is all there is
            os.rename(entry, parent / name)
            continue
        shutil.rmtree(entry, ignore_errors=True)
        removed.append(entry)
    return removed


def _exchange(a: Path, b: Path) -> bool:
    """Swap the folders ``a`` and ``b`` in one step (Linux ``renameat2(RENAME_EXCHANGE)``); return False
    where the system or the file system cannot, so that the caller falls back to two renames."""
    if not sys.platform.startswith("linux"):
        return False
    libc = ctypes.CDLL(None, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EPERM):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _link(item: Path, dest: Path) -> None:
    """Make ``dest`` hold what ``item`` holds: a folder anew, its files as hard links (no copy of their bytes)."""
    if item.is_dir() and not item.is_symlink():
        dest.mkdir()
        shutil.copymode(item, dest)
        for sub in item.iterdir():
            _link(sub, dest / sub.name)
        return
    try:
        os.link(item, dest, follow_symlinks=False)
    except OSError:  # a file system without hard links: copy it (a symlink as a symlink)
        shutil.copy2(item, dest, follow_symlinks=False)


def _holds(folder: Path, path: Path) -> bool:
    try:
        return path.resolve().is_relative_to(folder.resolve())
    except OSError:
        return False


class AtomicDir:
    """Stage files for ``target``; on a clean exit the whole folder appears at once, on an error ``target``
    is left untouched.

    Use as ``with AtomicDir(out) as stage: (stage / "atsg.json").write_text(...)``. The staging folder
    beside ``target`` is completed with what ``target`` already holds (hard links; a top-level file or
    folder written to the stage replaces the old one whole) and then swapped with ``target`` in one
    rename, so a reader sees the old folder or the new one, never a mix of the two (where the system
    cannot swap folders in one step, ``target`` is missing for the moment between two renames instead).
    The working folder (or one holding it) is not swapped: its items are moved in one by one.
    Staging folders of processes that died are cleared (:func:`clean_stale`).
    """

    def __init__(self, target: str | Path) -> None:
        self.target = Path(target)
        self.stage: Path | None = None

    def __enter__(self) -> Path:
        guard.claim_folder(self.target)  # refuses a --out that is not ours to write (a dangling link too)
        # Absolute, and the folder a link names rather than the link: "." has a name to stage beside.
        self.target = self.target.resolve() if self.target.is_symlink() else Path(os.path.abspath(self.target))
        parent = self.target.parent
        parent.mkdir(parents=True, exist_ok=True)
        clean_stale(parent, self.target.name)
        while True:
            stage = parent / f".{self.target.name}.atsg-{os.getpid()}-{secrets.token_hex(4)}"
            try:
                stage.mkdir()  # mode 0o777 less the umask, as the target would be made
            except FileExistsError:
                continue
            # The marker makes the stage (and the folder it becomes) ours: a writer may stage into it.
            (stage / guard.MARKER).write_text(guard.MARKER_TEXT, encoding="utf-8")
            self.stage = stage
            return stage

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        assert self.stage is not None
        try:
            if kind is None:
                guard.commit_folder(self.target, self.stage)  # refuses to replace an input
                self._publish(self.stage)
        finally:
            shutil.rmtree(self.stage, ignore_errors=True)  # after a swap it holds the old folder

    def _publish(self, stage: Path) -> None:
        target = self.target
        try:
            os.rename(stage, target)  # a new target (or an empty one): one rename
            return
        except OSError as exc:
            if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                raise
        if not target.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(target))
        if _holds(target, Path.cwd()):
            # A working folder swapped away would leave this process (and the user's shell) in the old
            # one: move the items in one by one instead.
            for item in sorted(stage.iterdir()):
                dest = target / item.name
                if dest.is_dir() and not dest.is_symlink():
                    shutil.rmtree(dest)
                os.replace(item, dest)
            return
        for item in target.iterdir():
            dest = stage / item.name
            if not (dest.exists() or dest.is_symlink()):  # one written anew replaces the old one whole
                _link(item, dest)
        shutil.copymode(target, stage)
        if not _exchange(stage, target):
            old = stage.with_name(stage.name + "-old")
            os.rename(target, old)
            os.rename(stage, target)
            os.rename(old, stage)  # removed with the stage

