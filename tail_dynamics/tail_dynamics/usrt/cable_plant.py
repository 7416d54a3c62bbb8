"""The USRT as a plant: cable tensions or spool displacements in, joint motion out.

Two ways to drive it, one step function (:func:`plant_step`):

* tension inputs (chapter 7): ``u = [T_1..T_6]`` (N, each >= 0), held over the step;
* spool displacement commands (section 6.2.5): the spools are velocity/position
  controlled and move from ``spool_position`` at ``spool_velocity`` over the step;
  each spool-to-termination cable path is a stiff, damped, tension-only link

      T_k = max(0, T_min + k_cable (delta_k - s_k) + c_cable (delta_dot_k - s_dot_k)),

  where ``delta_k`` is the cable path elongation inside the tail (Eq. 6.59) and
  ``s_k`` the cable the spool has paid out beyond the extended configuration.  A cable
  is stretched, and pulls, when the tail path is longer than the cable paid out;
  ``T_min`` is the preload a spool holds at zero error, so a passive cable does not
  go slack (section 5.2.2).  Chapter 6 plans ``s_k = delta_k,des`` kinematically.

Integration: classical Runge-Kutta 4 over ``dt`` in ``substeps`` equal sub-steps,
all inside one compiled kernel.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from scipy.optimize import root

from ._linalg import matvec
from .dynamics import accelerations, check_tensions, forward_dynamics_kernel, terms_kernel
from .kinematics import OK, as_state, raise_for_status
from .params import P_CC, P_KC, P_TMIN, UsrtModel

@njit(cache=True)
def spool_tensions(P, delta, delta_dot, s, s_dot):
    """Tension-only cable law of the module doc (spool-commanded plant)."""
    u = np.empty(6)
    for k in range(6):
        u[k] = max(0.0, P[P_TMIN] + P[P_KC] * (delta[k] - s[k]) + P[P_CC] * (delta_dot[k] - s_dot[k]))
    return u


@njit(cache=True)
def acceleration(P, q, qd, spool, cmd, cmd_rate):
    """status, qdd and applied tensions at one state (Eq. 6.41 solved for qdd).

    spool=False: cmd are the tensions; spool=True: cmd, cmd_rate are the spool
    positions and velocities and the tensions follow :func:`spool_tensions`.
    """
    status, M, cqd, d, k, g, T, delta, J = terms_kernel(P, q, qd)
    if status != OK:
        return status, np.zeros(12), np.zeros(6)
    u = spool_tensions(P, delta, matvec(J, qd), cmd, cmd_rate) if spool else cmd.copy()
    return status, accelerations(M, cqd, d, k, g, T, u), u


@njit(cache=True)
def rk4(P, q, qd, dt, substeps, spool, cmd, cmd_rate):
    """RK4 over dt with the command moving as cmd + t cmd_rate (the spools' motion).

    Returns status, q, qd and the tensions at the start of the step.
    """
    h = dt / substeps
    u0 = np.zeros(6)
    for n in range(substeps):
        s0 = cmd + (n * h) * cmd_rate
        s1 = s0 + (0.5 * h) * cmd_rate
        s2 = s0 + h * cmd_rate
        st, a1, u = acceleration(P, q, qd, spool, s0, cmd_rate)
        if n == 0:
            u0 = u
        if st != OK:
            return st, q, qd, u0
        v2 = qd + 0.5 * h * a1
        st, a2, _ = acceleration(P, q + 0.5 * h * qd, v2, spool, s1, cmd_rate)
        if st != OK:
            return st, q, qd, u0
        v3 = qd + 0.5 * h * a2
        st, a3, _ = acceleration(P, q + 0.5 * h * v2, v3, spool, s1, cmd_rate)
        if st != OK:
            return st, q, qd, u0
        v4 = qd + h * a3
        st, a4, _ = acceleration(P, q + h * v3, v4, spool, s2, cmd_rate)
        if st != OK:
            return st, q, qd, u0
        q = q + (h / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4)
        qd = qd + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return OK, q, qd, u0


# Entry points called from Python, one per input kind: a kernel taking the kind as
# a bool argument would be specialized on its literal value by numba, whose
# dispatcher then resolves every call in Python (tens of us per call).
@njit(cache=True)
def step_tensions_kernel(P, q, qd, dt, substeps, u):
    return rk4(P, q, qd, dt, substeps, False, u, np.zeros(6))


@njit(cache=True)
def step_spool_kernel(P, q, qd, dt, substeps, s, s_dot):
    return rk4(P, q, qd, dt, substeps, True, s, s_dot)


@njit(cache=True)
def acceleration_spool_kernel(P, q, qd, s, s_dot):
    return acceleration(P, q, qd, True, s, s_dot)


class PlantStep(NamedTuple):
    """State after one plant step and the tensions applied at its start."""

    q: np.ndarray
    qd: np.ndarray
    tensions: np.ndarray


def _command(tensions, spool_position, spool_velocity):
    if (tensions is None) == (spool_position is None):
        raise ValueError("USRT plant_step: give either tensions or spool_position, not both/neither")
    if tensions is not None:
        if spool_velocity is not None:
            raise ValueError("USRT plant_step: spool_velocity only goes with spool_position")
        return False, check_tensions(tensions, "plant_step"), np.zeros(6)
    s = np.ascontiguousarray(spool_position, dtype=float)
    sd = np.zeros(6) if spool_velocity is None else np.ascontiguousarray(spool_velocity, dtype=float)
    if s.shape != (6,) or sd.shape != (6,):
        raise ValueError(f"USRT plant_step: spool_position/velocity must have shape (6,), "
                         f"got {s.shape}, {sd.shape}")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(sd))):
        raise ValueError("USRT plant_step: spool command contains NaN or inf")
    return True, s, sd


def plant_step(model: UsrtModel, q, qd, dt: float, *, tensions=None, spool_position=None,
               spool_velocity=None, substeps: int = 1) -> PlantStep:
    """Advance the tail by dt under cable tensions (N) or spool commands (m, m/s).

    Raises ValueError on a bad command or when the state leaves the model's
    physical range (NaN, bending beyond ``beta_max_state``).
    """
    if not (dt > 0 and substeps >= 1):
        raise ValueError(f"USRT plant_step: need dt > 0 and substeps >= 1, got {dt}, {substeps}")
    spool, cmd, rate = _command(tensions, spool_position, spool_velocity)
    q, qd = as_state(q), as_state(qd, "qd")
    if spool:
        status, q1, qd1, u = step_spool_kernel(model.packed, q, qd, float(dt), int(substeps), cmd, rate)
    else:
        status, q1, qd1, u = step_tensions_kernel(model.packed, q, qd, float(dt), int(substeps), cmd)
    raise_for_status(status, "plant_step", model, q1)
    return PlantStep(q1, qd1, u)


def plant_acceleration(model: UsrtModel, q, qd, *, tensions=None, spool_position=None,
                       spool_velocity=None):
    """(qdd, tensions) of the plant at one state for the same commands as :func:`plant_step`."""
    spool, cmd, rate = _command(tensions, spool_position, spool_velocity)
    q, qd = as_state(q), as_state(qd, "qd")
    if spool:
        status, qdd, u = acceleration_spool_kernel(model.packed, q, qd, cmd, rate)
    else:
        status, qdd = forward_dynamics_kernel(model.packed, q, qd, cmd)
        u = cmd
    raise_for_status(status, "plant_acceleration", model, q)
    return qdd, u


def static_equilibrium(model: UsrtModel, spool_position, q_guess=None) -> np.ndarray:
    """Rest configuration of the tail with the spools held at ``spool_position``."""
    s = np.ascontiguousarray(spool_position, dtype=float)
    q0 = np.zeros(12) if q_guess is None else as_state(q_guess, "q_guess")
    zero = np.zeros(12)

    def residual(q):
        return plant_acceleration(model, q, zero, spool_position=s)[0]

    sol = root(residual, q0, method="hybr", options={"xtol": 1e-13})
    if not sol.success or np.max(np.abs(residual(sol.x))) > 1e-6:
        raise RuntimeError(f"USRT static_equilibrium did not converge: {sol.message}")
    return sol.x
