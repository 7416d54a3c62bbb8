"""Speed of the PyElastica reference rod (doc/continuum_reference.md).

Times :func:`simulate_free_response` of the loaded cable-driven prototype
(Table 4.1) with the reference discretization, after a warm-up run that
absorbs numba's JIT compilation.
"""
from __future__ import annotations

import time

import numpy as np

from ..continuum.reference_rod import (DEFAULT_DISCRETIZATION, TABLE_4_1_CABLE,
                                       reference_model, simulate_free_response)

SIMULATED_SECONDS = 0.5
REPEATS = 3


def run() -> dict[str, float]:
    model = reference_model(TABLE_4_1_CABLE)
    simulate_free_response(model, 0.01)  # warm-up / JIT
    walls = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        simulate_free_response(model, SIMULATED_SECONDS)
        walls.append(time.perf_counter() - t0)
    wall = float(np.median(walls))
    steps = SIMULATED_SECONDS / DEFAULT_DISCRETIZATION.time_step
    return {
        "pyelastica_realtime_factor": SIMULATED_SECONDS / wall,
        "pyelastica_step_us": wall / steps * 1e6,
    }
