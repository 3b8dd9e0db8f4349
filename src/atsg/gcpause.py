"""Pausing CPython's cyclic garbage collector around work that makes values by the hundred thousand.

The builder, the readers and writers, and the planner each create hundreds of thousands of small values
with no reference cycle among them; left on, the collector walks the growing heap again and again, for
nothing. The pause is applied at the edges only: the public entry points (``atsg.build``, the functions
of ``atsg.plan``, the readers and writers of ``atsg.io``) and every CLI command (``cli.common.handled``).
The domain modules (``method/``, ``plan/``'s own modules) leave the collector alone. What it saves is
measured by ``benchmarks/build_scale.py``.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def collector_paused() -> Iterator[None]:
    """Keep CPython's cyclic garbage collector off while the block makes values by the hundred thousand.

    Parsed JSON and YAML, validated records and the model values made from them hold no reference cycle,
    but each collection the allocations trigger walks every young object again. When the block ends,
    what it made is handed straight to the oldest generation (``gc.freeze`` + ``gc.unfreeze``), where a
    value that is kept ends up anyway, instead of being walked once more by each younger generation.
    Nested blocks, a collector already off, and a caller's own frozen objects are left as they are.
    Also usable as a decorator (``@collector_paused()``).
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        if gc.get_freeze_count() == 0:
            gc.freeze()
            gc.unfreeze()
        gc.enable()
