"""Interleaved CPU and wall-time medians: the timing rule every benchmark here uses.

The machine is shared and noisy, so each benchmark runs its contenders in turn (after one
warm-up call each) and compares medians measured in the same run.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def interleaved_times(
    fns: list[Callable[[], object]], repeats: int
) -> list[tuple[list[float], list[float]]]:
    """(CPU, wall) seconds of every run of each of ``fns``, run ``repeats`` times in turn."""
    cpu: list[list[float]] = [[] for _ in fns]
    wall: list[list[float]] = [[] for _ in fns]
    for fn in fns:
        fn()  # warm-up: imports, caches and first-call allocation are not timed
    for _ in range(repeats):
        for i, fn in enumerate(fns):
            c0, w0 = time.process_time(), time.perf_counter()
            fn()
            cpu[i].append(time.process_time() - c0)
            wall[i].append(time.perf_counter() - w0)
    return list(zip(cpu, wall, strict=True))


def interleaved_medians(fns: list[Callable[[], object]], repeats: int) -> list[tuple[float, float]]:
    """(CPU, wall) medians in s of each of ``fns``, run ``repeats`` times in turn."""
    return [
        (statistics.median(c), statistics.median(w)) for c, w in interleaved_times(fns, repeats)
    ]
