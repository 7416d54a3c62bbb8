"""The state estimate handed to the inner loop, with validity flags and last-good hold.

Bad readings never raise: each coordinate whose reading is unusable keeps the
last good value and is marked invalid, and the reason is recorded in
``flags``.  The inner loop treats any flag as "estimate invalid"
(``ControllerStatus.STATUS_ESTIMATE_INVALID``).
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntFlag

import numpy as np
from numba import njit


class EstimateFlag(IntFlag):
    """Why (part of) an estimate is not from the current frame."""

    NONE = 0
    NAN = 1            # a reading was NaN or infinite
    OUT_OF_RANGE = 2   # a reading no state can produce (count beyond range, unreachable distance, saturated speed)
    STALE = 4          # the frame repeats the last sequence/stamp, or is older than the timeout
    NO_PRIOR = 8       # nothing good has been seen yet; held values are the home configuration


@dataclass(frozen=True)
class StateEstimate:
    """q, q_dot [rad, rad/s] in the tail's state coordinates, with per-coordinate validity."""

    stamp: float
    q: np.ndarray
    qd: np.ndarray
    q_valid: np.ndarray      # bool per coordinate: taken from this frame
    qd_valid: np.ndarray
    flags: EstimateFlag

    @property
    def valid(self) -> bool:
        """True when every coordinate comes from this frame and no flag is raised."""
        return self.flags == EstimateFlag.NONE


@njit(cache=True)
def _merge(held_q, held_qd, seen_q, seen_qd, q, qd, q_ok, qd_ok):
    """In place: held <- new where ok; seen |= ok.  Returns True when every coordinate has been seen."""
    all_seen = True
    for i in range(held_q.size):
        if q_ok[i]:
            held_q[i] = q[i]
            seen_q[i] = True
        if qd_ok[i]:
            held_qd[i] = qd[i]
            seen_qd[i] = True
        all_seen &= seen_q[i] and seen_qd[i]
    return all_seen


class LastGoodHold:
    """Merges a frame's values with the last good ones, coordinate by coordinate."""

    def __init__(self, n: int):
        self.q = np.zeros(n)
        self.qd = np.zeros(n)
        self.seen_q = np.zeros(n, dtype=bool)
        self.seen_qd = np.zeros(n, dtype=bool)

    def merge(self, stamp, q, qd, q_ok, qd_ok, flags) -> StateEstimate:
        """Keep ``q[q_ok]``, ``qd[qd_ok]``; hold the rest; return the estimate (``flags``: int or EstimateFlag)."""
        q_ok = np.array(q_ok, dtype=np.bool_)
        qd_ok = np.array(qd_ok, dtype=np.bool_)
        if not _merge(self.q, self.qd, self.seen_q, self.seen_qd, np.asarray(q, dtype=float),
                      np.asarray(qd, dtype=float), q_ok, qd_ok):
            flags |= EstimateFlag.NO_PRIOR
        return StateEstimate(float(stamp), self.q.copy(), self.qd.copy(), q_ok, qd_ok, EstimateFlag(flags))

    def stale(self, stamp) -> StateEstimate:
        """The held estimate, every coordinate invalid, flagged stale."""
        none = np.zeros(self.q.shape, dtype=bool)
        return self.merge(stamp, self.q, self.qd, none, none, EstimateFlag.STALE)


class FrameClock:
    """Detects stale frames: a repeated sequence number, a stamp that does not advance, or a too-old stamp."""

    def __init__(self, timeout: float):
        self.timeout = timeout
        self.sequence = None
        self.stamp = None

    def is_stale(self, stamp: float, sequence: int, now: float | None) -> bool:
        """Record a frame and tell whether it is stale (``now`` is the caller's clock, optional)."""
        if not np.isfinite(stamp):
            return True
        if self.sequence is not None and (sequence == self.sequence or stamp <= self.stamp):
            return True
        if now is not None and now - stamp > self.timeout:
            return True
        self.sequence, self.stamp = sequence, stamp
        return False
