"""Hostile inputs for the CLI: a tiny manual (one page, a manifest, labels) whose names and files can be
made hostile one at a time, and the CLI run in a child process under a memory limit and a timeout.

A case passes when atsg either refuses it with one line on stderr (``atsg: error: file: fault``) and exit
code 2, or works (where the input is odd but not bad), and in both cases writes nothing outside
``--out`` (the folder the test watches holds only what it held before, and ``--out``).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from PIL import Image

MEMORY = 1536 * 2**20  # address space of the child: the CLI must stay under this (see MEMORY_NOTE)
MEMORY_NOTE = ("RLIMIT_AS counts reserved address space, which numpy's and OpenCV's thread pools inflate "
               "by a few hundred MB beyond what is used: 1.5 GB of it is well under 1 GB resident")
TIMEOUT_S = 60.0  # a hang fails the case; each takes a few seconds (most of it Python's start-up)
NOISE = ("Fontconfig warning",)  # the Graphviz wheel's fontconfig, older than Debian's config (see README)

CATALOG: dict[str, Any] = {
    "product": "box",
    "parts": {"lid": {"role": "body", "rank": 2, "count": 1, "hand": "gripper"},
              "base": {"role": "body", "rank": 1, "count": 1, "hand": "gripper"}},
    "actions": [{"main": "*", "part": "*", "motion": "place"}],
}


@dataclass(frozen=True)
class Result:
    code: int
    out: str
    err: str
    max_rss_kb: int = 0  # the child's own peak resident size (VmHWM), kB

    @property
    def lines(self) -> list[str]:
        """stderr without the harmless noise and the warnings atsg prints before going on."""
        return [x for x in self.err.splitlines() if x.strip() and not x.startswith(NOISE)
                and not x.startswith("warning:")]


def _limit() -> None:  # in the child, before exec
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def atsg(*args: str | Path, cwd: Path | None = None, preexec: Any = _limit) -> Result:
    """Run ``atsg ARGS`` in a child process, under MEMORY and TIMEOUT_S."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    # The child's own peak is its VmHWM, read while it runs (its memory map's high-water mark, new at exec):
    # neither RUSAGE_CHILDREN (every child the session ever waited for, a training run's among them) nor
    # the child's ru_maxrss (which keeps the pages of the pytest process it was forked from) says it.
    proc = subprocess.Popen([sys.executable, "-c", "from atsg.cli import main; main()", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=preexec, cwd=cwd, env=env)
    got: dict[str, bytes] = {}
    readers = [threading.Thread(target=lambda k=k, f=f: got.__setitem__(k, f.read()))
               for k, f in (("out", proc.stdout), ("err", proc.stderr))]
    for t in readers:
        t.start()
    deadline = time.monotonic() + TIMEOUT_S
    peak = 0
    while True:
        peak = max(peak, _high_water_kb(proc.pid))
        pid, status = os.waitpid(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() > deadline:
            proc.kill()
            os.waitpid(proc.pid, 0)
            raise subprocess.TimeoutExpired(proc.args, TIMEOUT_S)
        time.sleep(0.02)
    proc.returncode = os.waitstatus_to_exitcode(status)
    for t in readers:
        t.join()
    for f in (proc.stdout, proc.stderr):
        if f is not None:
            f.close()
    text = {k: v.decode("utf-8", "replace") for k, v in got.items()}
    return Result(proc.returncode, text["out"], text["err"], peak)


def _high_water_kb(pid: int) -> int:
    """Return the peak resident size (kB) of process ``pid`` since it last exec'd, 0 if unknown."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except (OSError, ValueError):
        pass
    return 0


def refused(r: Result, *words: str) -> bool:
    """Return whether ``r`` is a refusal: exit 2, one line ``atsg: error: ...`` holding ``words``, no traceback."""
    lines = r.lines
    return (r.code == 2 and len(lines) == 1 and lines[0].startswith("atsg: error: ")
            and "internal error" not in lines[0] and all(w in lines[0] for w in words))


def snapshot(folder: Path) -> set[str]:
    """Return every path under ``folder`` (symbolic links not followed), relative to it."""
    out: set[str] = set()
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            out.add(os.path.relpath(os.path.join(root, name), folder))
    return out


def write_yaml(path: Path, value: Any) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(value, sort_keys=False, allow_unicode=True), encoding="utf-8")
    return path


def mini_run(folder: Path, name: str = "step-1", part: str = "lid") -> dict[str, Path]:
    """Write a one-step manual into ``folder``: a page image, a manifest naming its region ``name``, a
    catalog whose first type is ``part``, and labels; return the paths (``manifest``, ``catalog``, ``labels``)."""
    folder.mkdir(parents=True, exist_ok=True)
    page = Image.new("RGB", (240, 160), "white")
    for x in range(20, 100):
        for y in (20, 60):
            page.putpixel((x, y), (0, 0, 0))
    page.save(folder / "page.png")
    cat = json.loads(json.dumps(CATALOG))
    cat["parts"] = {part: cat["parts"]["lid"], "base": cat["parts"]["base"]}
    manifest = write_yaml(folder / "manifest.yaml",
                          {"pages": [{"file": "page.png", "regions": [{"box": [0, 0, 240, 160], "name": name}]}]})
    catalog = write_yaml(folder / "catalog.yaml", cat)
    labels = folder / "labels.json"
    labels.write_text(json.dumps({"images": [{"image": name, "detections": [part, "base"]}]}, ensure_ascii=False),
                      encoding="utf-8")
    return {"manifest": manifest, "catalog": catalog, "labels": labels}


def run_args(paths: dict[str, Path], out: Path, *extra: str) -> list[str | Path]:
    return ["run", paths["manifest"], "--catalog", paths["catalog"], "--detector", "labels", "--labels",
            paths["labels"], "--cell", "none", "--out", out, *extra]


def tiny_pdf(width_pt: float, height_pt: float, pages: int = 1) -> bytes:
    """Return a valid PDF of blank pages of the given size (a few hundred bytes, whatever the size)."""
    objs = ["<< /Type /Catalog /Pages 2 0 R >>",
            "<< /Type /Pages /Kids [" + " ".join(f"{3 + i} 0 R" for i in range(pages)) + f"] /Count {pages} >>"]
    objs += [f"<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {width_pt} {height_pt}] >>"] * pages
    body, offsets = b"%PDF-1.4\n", []
    for i, o in enumerate(objs, start=1):
        offsets.append(len(body))
        body += f"{i} 0 obj\n{o}\nendobj\n".encode()
    xref = len(body)
    body += f"xref\n0 {len(objs) + 1}\n0000000000 65535 f \n".encode()
    body += b"".join(f"{off:010d} 00000 n \n".encode() for off in offsets)
    body += f"trailer\n<< /Size {len(objs) + 1} /Root 1 0 R >>\nstartxref\n{xref}\n%%EOF\n".encode()
    return body
