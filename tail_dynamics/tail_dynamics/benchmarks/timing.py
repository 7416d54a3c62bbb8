"""Timing helpers shared by the benchmark modules."""
from __future__ import annotations

import time
from typing import Callable

import numpy as np


def sample_times(fn: Callable[[], object], repeats: int = 2000, warmup: int = 50) -> np.ndarray:
    """Wall times in seconds of ``repeats`` calls of ``fn`` after ``warmup`` calls."""
    for _ in range(warmup):
        fn()
    out = np.empty(repeats)
    clock = time.perf_counter
    for i in range(repeats):
        t0 = clock()
        fn()
        out[i] = clock() - t0
    return out


def median_us(fn: Callable[[], object], repeats: int = 2000, warmup: int = 50) -> float:
    """Median wall time of one call of ``fn`` in microseconds."""
    return float(np.median(sample_times(fn, repeats, warmup)) * 1e6)
