"""QoS profiles of the tail graph, one per use; every publisher and subscriber takes its profile from here.

=============  ===========  =====================  ==========  ==================================
use            reliability  history                durability  deadline
=============  ===========  =====================  ==========  ==================================
sensor         best effort  keep last 1            volatile    ``DEADLINE_PERIODS`` control periods
command        best effort  keep last 1            volatile    ``DEADLINE_PERIODS`` control periods
reference      reliable     keep last 2000         transient   none
status         reliable     keep last 2000         volatile    none
description    reliable     keep last 1            transient   none (latched: late joiners get it)
=============  ===========  =====================  ==========  ==================================

Why: a sensor frame or a command is worth nothing once the next one exists,
so a lost sample is never re-sent (best effort) and a slow reader sees only
the newest one (keep last 1).  The deadline makes DDS itself report a stream
that stopped: a reader that gets no sample within the deadline receives a
"requested deadline missed" event, on which the inner loop puts out its safe
command and reports on ``/diagnostics``.  A publisher offering a deadline
must offer one no longer than its readers request, so both ends call the same
function with the same control period.

References and status are low-rate and each sample matters (a skipped
reference step or a missing fallback report would be wrong), hence reliable, with
the lockstep streams' depth: a reliable keep-last writer overwrites a sample a slow
reader has not acknowledged once its history is full, and at keep-last 10 a recorder
starved for 20 ms of a fast lockstep run lost statuses (399 of 401 recorded).
Descriptions (the tail's link geometry for markers) are published once and
latched.

Lockstep (simulation on ``/clock``): every node waits for the previous one, so
a dropped sample would stall the loop until the plant's timeout.  With
``lockstep=True`` the sensor and command profiles are reliable and keep the
last ``LOCKSTEP_DEPTH`` (2000) samples (a reliable writer drops a sample a slow reader has not
acknowledged once its history is full, and so does a reader's full queue), are transient local
like the references and ``/clock`` (a reader whose match the writer completes only after the first
samples still gets them: graph.py waits for the readers as the graph sees them, and in a loaded test
run the inner loop once missed the t = 0 sample or reference, so the t = 0 step never ran and the
emulator stepped on after its 30 s timeout), and carry no
deadline: DDS deadlines run on the wall clock, while lockstep time is simulated (the plant
reports its own step timeouts instead).  The depth is how far a reader off the control chain
(the recorder, ``tail_markers``, the load-cell emulator on ``/emulator/base_wrench``) may fall
behind before it loses a sample and the run stops being deterministic: 2000 samples are 2 s of a
1 kHz stream, which a starved process on a loaded machine can lag (at 100, a run through the
emulated hardware once differed from its twin in the load cell's wrench alone, and a starved
``tail_markers`` lost joint states 1-36 ms of an R3RT run at load 35).

Readers that must see every sample of any stream (the recorder) use
:data:`RECORDER` (best effort, deep queue, no deadline): a best-effort reader
matches reliable and best-effort writers alike, and requests no deadline, so
it is compatible with every profile above.
"""
from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

DEADLINE_PERIODS = 5       # deadline of the sensor/command streams, in control periods
LOCKSTEP_DEPTH = 2000      # queue of the reliable lockstep streams: how far a reader (recorder) may lag


def _fast_stream(control_period: float, lockstep: bool, periods: int) -> QoSProfile:
    if control_period <= 0:
        raise ValueError(f"control_period must be positive, got {control_period}")
    if lockstep:
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
                          reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE,
                      deadline=Duration(nanoseconds=round(periods * control_period * 1e9)))


def sensor(control_period: float, lockstep: bool = False, periods: int = DEADLINE_PERIODS) -> QoSProfile:
    """Raw sensor frames and joint states: best effort, keep last 1, deadline ``periods`` control periods."""
    return _fast_stream(control_period, lockstep, periods)


def command(control_period: float, lockstep: bool = False, periods: int = DEADLINE_PERIODS) -> QoSProfile:
    """Actuator commands (and the base wrench that answers them): as :func:`sensor`."""
    return _fast_stream(control_period, lockstep, periods)


REFERENCE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Tail references from the outer loop: reliable, keep last ``LOCKSTEP_DEPTH``, transient local (a late
reader gets what it missed; in real time the inner loop keeps only the newest, and an old one is refused by
its ``reference_timeout``)."""

STATUS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
"""Controller status and ``/diagnostics``: reliable, keep last ``LOCKSTEP_DEPTH``."""

DESCRIPTION = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Descriptions published once (tail geometry, markers of the fixed links): latched."""

CLOCK = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""``/clock`` from a lockstep plant: reliable, keep last ``LOCKSTEP_DEPTH`` (the recorder may lag that far),
transient local: a reader whose match the plant's writer completes only after the first tick still gets it
(graph.py waits for the readers as the graph sees them; in a loaded CI run the outer loop missed the t = 0
tick once, so the whole t = 0 step was lost).  rclpy's time source reads it best effort and volatile,
which matches."""

RECORDER = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)
"""The recorder's readers: best effort, deep queue, no deadline (matches every writer above)."""
