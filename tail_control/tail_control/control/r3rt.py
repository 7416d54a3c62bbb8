"""R3RT inner loop: feedback linearization, Eq. 7.34, giving the closed loop of Eq. 7.35.

    u = T^-1 ( M v + C q_dot + g ),   v = q_dd_des - K0 q~ - K1 q~_dot [- K0 lambda int q~ dt],

q~ = q - q_des, with M, C q_dot, g and T from the R3RT model (Eq. 6.4).  With a
matching model q_dd = v, so the error obeys q~_dd + K1 q~_dot + K0 q~ = 0 (Eq. 7.35);
the integral term (``integral_action``, :class:`~.common.OuterLoop`) removes the
constant offset an unmodelled gravity load leaves.

Actuator inertia (``actuator_mass``, kg m^2 per state coordinate; none for a plant driven by
its inputs directly): motors behind stiff gear trains move with the tail, so M carries their
rotors, diag(eta n_q^2 J_r) (``tail_drivers.transmission.reflected_inertia``: 0.0069, 0.110,
0.110 kg m^2 on the bench, against M's diagonal 0.0062, 1.41, 0.095 at rest); the law then uses
M + diag(actuator_mass), as the emulated R3RT's plant does.

Fallback (status not OK): the last OK command is repeated for up to
``command_hold`` (a dropped or corrupt frame mid-motion), then the safe command:
gravity hold u = T^-1 g(q) at the (held) estimate, no feedback; zeros if even
that is not finite.
"""
from __future__ import annotations

import math

import numpy as np
from tail_dynamics.jit import jit
from tail_dynamics.r3rt import dynamics_terms, dynamics_terms_into, gravity_vector, transmission_matrix
from tail_dynamics.r3rt.chain import shaped_vector

from ..config import R3rtControlParameters
from ..estimation.estimate import StateEstimate
from .common import (
    NO_CABLE_SET,
    STATUS_ESTIMATE_INVALID,
    STATUS_FALLBACK_SINGULAR,
    STATUS_OK,
    CommandHold,
    ControlOutput,
    OuterLoop,
    Reference,
)


@jit
def _linearizing_input(M, Cqd, g, T_inv, v, m_r, u):
    """u = T^-1 ((M + diag m_r) v + C q_d + g) (Eq. 7.34; m_r the actuators' inertia), written into ``u``.

    Plain loops: numba's ``@`` calls BLAS, whose per-call overhead dwarfs a 3x3 product; M v + C q_d + g
    in scalars (no array created).
    """
    t0 = (M[0, 0] + m_r[0]) * v[0] + M[0, 1] * v[1] + M[0, 2] * v[2] + Cqd[0] + g[0]
    t1 = M[1, 0] * v[0] + (M[1, 1] + m_r[1]) * v[1] + M[1, 2] * v[2] + Cqd[1] + g[1]
    t2 = M[2, 0] * v[0] + M[2, 1] * v[1] + (M[2, 2] + m_r[2]) * v[2] + Cqd[2] + g[2]
    for r in range(3):
        u[r] = T_inv[r, 0] * t0 + T_inv[r, 1] * t1 + T_inv[r, 2] * t2


def feedback_linearization(model, K0, K1, q, qd, q_des, qd_des, qdd_des, T_inv=None) -> np.ndarray:
    """u of Eq. 7.34 for diagonal gains K0, K1 (3-vectors).

    ``T_inv``: T^-1 when already known (T of Eq. 6.32 does not depend on q);
    otherwise T is inverted here.
    """
    M, Cqd, g = dynamics_terms(model, q, qd)
    if T_inv is None:
        T_inv = np.linalg.inv(transmission_matrix(model))
    def f(a):
        return np.asarray(a, dtype=float)
    v = f(qdd_des) - f(K0) * (f(q) - f(q_des)) - f(K1) * (f(qd) - f(qd_des))
    u = np.empty(3)
    _linearizing_input(M, Cqd, g, T_inv, v, np.zeros(3), u)
    return u


def gravity_hold(model, q) -> np.ndarray:
    """u = T^-1 g(q): holds the tail against gravity with no feedback (the safe command)."""
    return np.linalg.solve(transmission_matrix(model), gravity_vector(model, q))


class R3rtController:
    """Eq. 7.34 with the model ``model`` (the controller's estimate of the plant) and gains from control.yaml,
    plus integral action with anti-windup when ``params.integral_action``; ``actuator_mass``: the rotors'
    inertia on the state coordinates [kg m^2], 3 values or None for none (module doc)."""

    def __init__(self, model, params: R3rtControlParameters, actuator_mass=None):
        self.model = model
        m_r = np.zeros(3) if actuator_mass is None else np.asarray(actuator_mass, dtype=float)
        if m_r.shape != (3,) or not np.all(np.isfinite(m_r)) or np.any(m_r < 0):
            raise ValueError(f"R3rtController: actuator_mass must be 3 finite values >= 0 [kg m^2], "
                             f"got {actuator_mass}")
        self.actuator_mass = m_r
        self.K0 = np.asarray(params.K0, dtype=float)
        self.K1 = np.asarray(params.K1, dtype=float)
        self.outer = OuterLoop(self.K0, self.K1, params, params.integral_action)
        # T of Eq. 6.32 is diag(1, 6 r_cbl, 6 r_cbl), independent of q: invert it once.  A singular
        # (or non-finite) T leaves no law: every step is then the singular fallback.
        T = transmission_matrix(model)
        self.T_inv = np.linalg.inv(T) if np.isfinite(np.linalg.cond(T)) and np.linalg.cond(T) < 1e12 else None
        self.hold = CommandHold(int(params.command_hold / params.control_period + 1e-9))
        self._data = model.create_data()     # working memory of the model terms (dynamics_terms_into)

    def _safe(self, q, status, error) -> ControlOutput:
        held = self.hold.fallback()
        if held is not None:
            return ControlOutput(held, status, NO_CABLE_SET, error)
        try:
            u = gravity_hold(self.model, q)
        except (np.linalg.LinAlgError, ValueError):
            u = np.zeros(3)
        if not np.all(np.isfinite(u)):
            u = np.zeros(3)
        return ControlOutput(u, status, NO_CABLE_SET, error)

    def step(self, estimate: StateEstimate, ref: Reference) -> ControlOutput:
        """One control step; never raises on a bad estimate or a singular matrix."""
        self.outer.tick(estimate.stamp)
        try:
            if any(np.shape(a) != (3,) for a in ref):
                raise ValueError("reference must hold 3-vectors")
            error = np.asarray(ref.position, float) - estimate.q
        except ValueError:  # a reference of the wrong shape: no law, safe command
            return self._safe(estimate.q, STATUS_FALLBACK_SINGULAR, np.zeros(3))
        if not estimate.valid:
            return self._safe(estimate.q, STATUS_ESTIMATE_INVALID, error)
        if self.T_inv is None:
            return self._safe(estimate.q, STATUS_FALLBACK_SINGULAR, error)
        q, qd = estimate.q, estimate.qd
        v, clipped = self.outer.acceleration(-error, qd - ref.velocity, np.asarray(ref.acceleration, float))
        try:
            data = dynamics_terms_into(self.model, self._data, shaped_vector(q, "q"), shaped_vector(qd, "qd"))
        except (np.linalg.LinAlgError, ValueError):
            return self._safe(q, STATUS_FALLBACK_SINGULAR, error)
        u = np.empty(3)
        _linearizing_input(data.M, data.Cqd, data.g, self.T_inv, v, self.actuator_mass, u)
        if not math.isfinite(sum(u.tolist())):
            return self._safe(q, STATUS_FALLBACK_SINGULAR, error)
        self.outer.integrate(-error, clipped)
        self.hold.ok(u)
        return ControlOutput(u, STATUS_OK, NO_CABLE_SET, error)
