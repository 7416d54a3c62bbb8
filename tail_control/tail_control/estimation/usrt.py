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

ANGLE_METHODS = ("exact", "analytic", "linear")
RATE_METHODS = ("full", "simplified")


class UsrtEstimator:
    """Stateful USRT estimator (holds the last good value of every coordinate)."""

    def __init__(self, geometry: us.UsrtSensorGeometry, stale_timeout: float,
                 method: str = "exact", rates: str = "full"):
        if method not in ANGLE_METHODS:
            raise ValueError(f"UsrtEstimator: method must be one of {ANGLE_METHODS}, got {method!r}")
        if rates not in RATE_METHODS:
            raise ValueError(f"UsrtEstimator: rates must be one of {RATE_METHODS}, got {rates!r}")
        self.geometry = geometry
        self.method = method
        self._rates = us.joint_rates_full if rates == "full" else us.joint_rates_simplified
        self._side = us.joint_side(np.arange(1, us.N_JOINTS + 1))
        self._hold = LastGoodHold(2 * us.N_JOINTS)
        self._clock = FrameClock(stale_timeout)

    def joint_angles(self, d1, d2):
        """(phi, theta) per joint by the configured method; NaN where no solution."""
        g = self.geometry
        if self.method == "linear":
            return us.angles_linear(g, d1, d2, self._side)
        if self.method == "analytic":
            return us.angles_analytic(g.radius, g.length, d1, d2, self._side)
        return us.angles_exact(g.radius, g.length, d1, d2, self._side)

    def update(self, frame: UsrtSensorFrame, now: float | None = None) -> StateEstimate:
        """Estimate from one frame; ``now`` [s] enables the age check."""
        if self._clock.is_stale(frame.stamp, frame.sequence, now):
            return self._hold.stale(frame.stamp)
        flags = EstimateFlag.NONE
        d = np.asarray(frame.distances, dtype=float).reshape(us.N_JOINTS, 2)
        gyros = np.asarray(frame.gyros, dtype=float).reshape(us.N_JOINTS + 1, 3)
        finite_d = np.isfinite(d).all(axis=1)
        finite_w = np.isfinite(gyros).all(axis=1)
        if not (finite_d.all() and finite_w.all()):
            flags |= EstimateFlag.NAN
        with np.errstate(invalid="ignore", divide="ignore"):
            phi, theta = self.joint_angles(d[:, 0], d[:, 1])
            solved = np.isfinite(phi) & np.isfinite(theta)
            reachable = solved & (us.joint_bend(np.where(solved, phi, 0.0), np.where(solved, theta, 0.0))
                                  <= self.geometry.beta_lim + self.geometry.margin)
        if (finite_d & ~reachable).any():
            flags |= EstimateFlag.OUT_OF_RANGE
        angle_ok = finite_d & reachable
        # Rates need R_(j-1)j: use this frame's angles where good, else the held ones.
        phi = np.where(angle_ok, phi, self._hold.q[:6])
        theta = np.where(angle_ok, theta, self._hold.q[6:])
        rate_ok = finite_w[:-1] & finite_w[1:]
        w = np.where(finite_w[:, None], gyros, 0.0)
        phi_dot, theta_dot = self._rates(phi, theta, w[:-1], w[1:])
        return self._hold.merge(frame.stamp, np.concatenate([phi, theta]), np.concatenate([phi_dot, theta_dot]),
                                np.concatenate([angle_ok, angle_ok]), np.concatenate([rate_ok, rate_ok]), flags)
