"""Small timing helpers for the benchmarks: medians over repeats, never assertions."""
from __future__ import annotations

import statistics
import time


def median_time(fn, repeat: int = 21, warmup: int = 2) -> float:
    """Median wall time [s] of fn() over ``repeat`` runs after ``warmup`` runs."""
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)
