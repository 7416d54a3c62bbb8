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


def paired_medians_us(ours: Callable[[], object], reference: Callable[[], object],
                      blocks: int = 10, repeats: int = 500) -> tuple[float, float]:
    """Median times [us] of ``ours`` and ``reference``, sampled in alternating blocks.

    Alternating keeps a load change on the machine from falling on one side only,
    so the ratio of the two is comparable between runs.
    """
    ours_t, ref_t = [], []
    for _ in range(blocks):
        ours_t.append(sample_times(ours, repeats, warmup=20))
        ref_t.append(sample_times(reference, repeats, warmup=20))
    return (float(np.median(np.concatenate(ours_t)) * 1e6),
            float(np.median(np.concatenate(ref_t)) * 1e6))
