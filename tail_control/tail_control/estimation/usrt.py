"""USRT state estimator: q = (phi_1..6, theta_1..6) and q_dot from one sensor frame (section 7.1.2).

Joint angles come from each joint's two distances (method ``"exact"``:
analytic inverse of Eqs. 7.5-7.12 refined to solve Eqs. 7.1-7.4; ``"analytic"``:
Eqs. 7.5-7.12 only; ``"linear"``: the embedded form of Eq. 7.17).  Joint rates
come from the gyros of the two links a joint connects (Eqs. 7.13-7.15, or the
equivalent component form of Eq. 7.20 with ``rates="simplified"``).

Per joint, a reading is rejected when a distance is NaN, when the pair admits
no solution, or when the solved bend exceeds beta_lim + margin (a distance no
joint angle can produce); a joint rate is rejected when a gyro it needs is
NaN.  Rejected coordinates keep their last good value and are flagged; a
repeated or late frame is flagged stale.  Nothing raises.
"""
from __future__ import annotations

import numpy as np

from . import usrt_sensors as us
from .estimate import EstimateFlag, FrameClock, LastGoodHold, StateEstimate
from .frames import UsrtSensorFrame

def _as_shape(values, shape) -> np.ndarray:
    """Float array of the given shape, or all-NaN when the field is malformed (flagged NAN downstream)."""
    try:
        return np.ascontiguousarray(values, dtype=float).reshape(shape)
    except (TypeError, ValueError):
        return np.full(shape, np.nan)


ANGLE_METHODS = {"exact": us.EXACT, "analytic": us.ANALYTIC, "linear": us.LINEAR}
RATE_METHODS = {"full": False, "simplified": True}


class UsrtEstimator:
    """Stateful USRT estimator (holds the last good value of every coordinate)."""

    def __init__(self, geometry: us.UsrtSensorGeometry, stale_timeout: float,
                 method: str = "exact", rates: str = "full"):
        if method not in ANGLE_METHODS:
            raise ValueError(f"UsrtEstimator: method must be one of {sorted(ANGLE_METHODS)}, got {method!r}")
        if rates not in RATE_METHODS:
            raise ValueError(f"UsrtEstimator: rates must be one of {sorted(RATE_METHODS)}, got {rates!r}")
        self.geometry = geometry
        self.method = method
        g = geometry
        self._args = (ANGLE_METHODS[method], RATE_METHODS[rates], g.radius, g.length, g.k_phi, g.k_theta,
                      g.beta_lim + g.margin)
        self._hold = LastGoodHold(2 * us.N_JOINTS)
        self._clock = FrameClock(stale_timeout)

    def update(self, frame: UsrtSensorFrame, now: float | None = None) -> StateEstimate:
        """Estimate from one frame; ``now`` [s] enables the age check."""
        if self._clock.is_stale(frame.stamp, frame.sequence, now):
            return self._hold.stale(frame.stamp)
        distances = _as_shape(frame.distances, (12,))
        gyros = _as_shape(frame.gyros, (us.N_JOINTS + 1, 3))
        q, qd, angle_ok, rate_ok, any_nan, unreachable = us.estimate_joints(
            *self._args, distances, gyros, self._hold.q)
        flags = (int(EstimateFlag.NAN) if any_nan else 0) | (int(EstimateFlag.OUT_OF_RANGE) if unreachable else 0)
        return self._hold.merge(frame.stamp, q, qd, np.concatenate((angle_ok, angle_ok)),
                                np.concatenate((rate_ok, rate_ok)), flags)
