"""Many manuals at once: each run as ``atsg run`` would run it, isolated, resumable, summarised.

    sources      the manuals: a folder of manual folders, or a YAML/CSV list     -> Source values
    fingerprint  one hash of a manual's inputs and the settings                   -> skip what is done
    job          one manual, staged and swapped into OUT/<name>/ whole             -> an Outcome
    engines/     who runs the jobs: local processes, or Ray tasks (ENGINES)
    runner       the batch: skip, dispatch, record batch.json after every manual
    summary      batch.json, batch.csv; index.html (index.py)
"""

from __future__ import annotations

from .engines import ENGINES
from .job import STATUSES, Outcome
from .runner import BatchResult, check_out, run_batch
from .settings import Settings
from .sources import Source, read_sources

__all__ = ["ENGINES", "STATUSES", "BatchResult", "Outcome", "Settings", "Source", "check_out", "read_sources",
           "run_batch"]
