"""Scalar reference trajectories used by the case studies and the outer loop.

Each generator returns position, velocity and acceleration arrays for an
array of times, so one call serves a whole simulation or a single control
step (pass a 0-d array or a float).
"""
from __future__ import annotations

import numpy as np


def quintic(t, t0: float, tf: float, psi0: float, psif: float):
    """Rest-to-rest quintic of Eqs. 6.36-6.37.

    psi(t) = sum_{n=0..5} a_n (t - t0)^n on [t0, tf] with zero velocity and
    acceleration at both ends; psi0 before t0 and psif after tf.
    Returns (psi, psi_dot, psi_ddot).
    """
    if not tf > t0:
        raise ValueError(f"quintic: tf ({tf}) must be greater than t0 ({t0})")
    t = np.asarray(t, dtype=float)
    T = tf - t0
    s = np.clip((t - t0) / T, 0.0, 1.0)
    d = psif - psi0
    # The boundary conditions of Eq. 6.37 give a_0 = psi0, a_1 = a_2 = 0 and
    # a_3, a_4, a_5 = (10, -15, 6) d / T^n.
    psi = psi0 + d * (10 * s**3 - 15 * s**4 + 6 * s**5)
    psi_d = d / T * (30 * s**2 - 60 * s**3 + 30 * s**4)
    psi_dd = d / T**2 * (60 * s - 180 * s**2 + 120 * s**3)
    return psi, psi_d, psi_dd


def sine_acceleration(t, t0: float, T0f: float, x0: float, xf: float, xdot0: float = 0.0):
    """One-period sine acceleration profile of Eq. 6.92, integrated in closed form.

    x_ddot = x_pk sin(2 pi (t - t0)/T0f) on [t0, t0 + T0f], zero elsewhere, with
    x_pk = 2 pi (xf - x0 - xdot0 T0f) / T0f^2, starting from x0, xdot0 at t0.
    Returns (x, x_dot, x_ddot); before t0 the state is held at x0, xdot0 is
    taken to start at t0.
    """
    if not T0f > 0:
        raise ValueError(f"sine_acceleration: T0f must be positive, got {T0f}")
    t = np.asarray(t, dtype=float)
    w = 2 * np.pi / T0f
    a_pk = 2 * np.pi * (xf - x0 - xdot0 * T0f) / T0f**2
    tau = np.clip(t - t0, 0.0, T0f)
    active = (t >= t0) & (t <= t0 + T0f)
    acc = np.where(active, a_pk * np.sin(w * tau), 0.0)
    vel_in = xdot0 + a_pk / w * (1 - np.cos(w * tau))
    pos_in = x0 + xdot0 * tau + a_pk / w * (tau - np.sin(w * tau) / w)
    after = np.maximum(t - (t0 + T0f), 0.0)
    pos = pos_in + vel_in * after
    vel = vel_in
    before = t < t0
    pos = np.where(before, x0, pos)
    vel = np.where(before, xdot0, vel)
    return pos, vel, acc
