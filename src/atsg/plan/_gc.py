"""Pausing Python's cyclic garbage collector around the passes that create values by the hundred thousand.

A 100,000-unit plan creates half a million primitives, none of them in a reference cycle; each full
collection the allocations trigger would walk every object alive, the whole ATSG included, and costs more
than the pass itself. So the big passes run with the collector paused, and restore it after.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def paused_gc() -> Iterator[None]:
    """Pause the cyclic collector for the block (or the decorated function); restore its state after."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
