"""Stand-ins for the pipeline that the engine tests run: each behaves as its manual's name says.

They write what a finished run writes (detections.json, atsg.json) from the manual's bytes, so two
engines that run the same sources must give the same folders. Module-level, so that a worker process
(or a Ray worker, given this module by value) can run them.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import time
from pathlib import Path

from atsg.batch import Settings, Source
from atsg.errors import InputError


def behaving(source: Source, out: Path, settings: Settings) -> int:
    """Run as the name asks: ``bad-*`` bad input, ``crash-*`` an exception, ``segv-*`` a killed process,
    ``slow-*`` past any test's timeout, ``flaky-*`` killed on its first try only, ``odd-*`` inconsistent."""
    name = source.name
    if name.startswith("bad"):
        raise InputError("a fault the manual has", source.manual)
    if name.startswith("crash"):
        raise RuntimeError("a bug")
    if name.startswith("segv"):
        os.kill(os.getpid(), signal.SIGKILL)
    if name.startswith("slow"):
        time.sleep(120)
    if name.startswith("flaky"):
        tried = source.manual.with_name(source.manual.name + ".tried")
        if not tried.exists():
            tried.write_text("once")
            os.kill(os.getpid(), signal.SIGKILL)
    digest = hashlib.sha256(source.manual.read_bytes()).hexdigest()
    out.mkdir(parents=True)
    (out / "detections.json").write_text(json.dumps({"images": [{"image": "step-1", "detections": ["a"] * 3}]}))
    (out / "atsg.json").write_text(json.dumps({"units": [digest[:8]], "corrections": []}))
    with (source.manual.parent.parent / "calls.log").open("a") as log:  # beside the sources: how often each ran
        log.write(f"{name}\n")
    return 1 if name.startswith("odd") else 0
