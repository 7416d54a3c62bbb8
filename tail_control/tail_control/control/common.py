"""What every inner-loop step returns, with status values mirroring ``tail_msgs/msg/ControllerStatus``."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

STATUS_OK = 0                   # command computed by the control law
STATUS_FALLBACK_INFEASIBLE = 1  # no cable set gave non-negative tensions (or tensions beyond T_max); safe command
STATUS_FALLBACK_SINGULAR = 2    # a matrix was singular or a result not finite; safe command
STATUS_ESTIMATE_INVALID = 3     # the state estimate carries a flag; safe command
NO_CABLE_SET = 255              # active_cable_set when no (A, B, C, D) combination was used


class Reference(NamedTuple):
    """Desired position, velocity, acceleration in the reference's space (q for the R3RT, z for the USRT)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


class ControlOutput(NamedTuple):
    """One inner-loop step (immutable; a NamedTuple, cheap to build every step).

    u: R3RT (tau [N m], T_1, T_2 [N]) (Eq. 6.2) or USRT T_1..T_6 [N] (Eq. 6.39);
    status: one of the STATUS_* values; active_cable_set: 0..8 or NO_CABLE_SET;
    tracking_error: reference minus estimate, in the reference's space (the
    message's sign; the dissertation's q~ is its negative).
    """

    u: np.ndarray
    status: int
    active_cable_set: int
    tracking_error: np.ndarray


class CommandHold:
    """Rides through short fallbacks: repeats the last OK command for up to ``max_steps`` consecutive
    non-OK steps (a dropped or corrupt frame mid-motion), after which the caller's safe command applies."""

    def __init__(self, max_steps: int):
        self.max_steps = max_steps
        self.u = None
        self.count = 0

    def ok(self, u: np.ndarray) -> None:
        """Record an OK command."""
        self.u = u
        self.count = 0

    def fallback(self):
        """The command to repeat for this non-OK step, or None once the hold has run out."""
        self.count += 1
        if self.u is None or self.count > self.max_steps:
            return None
        return self.u.copy()
