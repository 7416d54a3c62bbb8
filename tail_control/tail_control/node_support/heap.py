"""Keep the garbage collector's full passes out of the real-time loops.

CPython's cyclic collector runs in whichever thread allocates when a generation's threshold is
crossed, and holds the interpreter while it walks the generation.  A full (generation 2) pass walks
every tracked object the process holds: with numpy, numba, rclpy and the message types loaded that is
about 110 000 objects, and such passes took 12-58 ms in the emulator and in the driver benchmark's
process here (measured with ``gc.callbacks``, three per 25 s run in each).  Under SCHED_FIFO such a
pause is a gap of tens of control periods: a late reply, a missed deadline, a watchdog close to
tripping.

:func:`freeze_long_lived` is called once a process is warm (nodes built, kernels compiled, a lifecycle
node configured): it collects what is already garbage, then moves every object still alive into the
permanent generation (``gc.freeze``), which later passes never walk.  The collector stays on for what
the loops allocate, and those passes only walk objects created since.  Calling it again (after a
later configure) freezes what that step built.  A frozen object that is dropped later is still freed by
reference counting; only reference cycles among frozen objects are never collected (what a cleanup and
reconfigure drop of the old controller, once per transition, not per step).
"""
from __future__ import annotations

import gc


def freeze_long_lived() -> int:
    """Collect, then exempt every object alive now from later collections; returns how many are frozen."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()
