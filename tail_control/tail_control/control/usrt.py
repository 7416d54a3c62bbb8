"""USRT inner loop (dissertation section 7.3.2): u = u_act + u_ten, every T_k >= T_min.

    a_OL = (1/3) mu^T (z_dd_des - K0 z~ - K1 z~_dot),  z~ = mu q - z_des     (Eq. 7.45)
    V    = M a_OL + C q_dot + d + k + g                                     (Eq. 7.36)
    mu T u_act = mu V, two cables at zero, nine (A, B, C, D) sets           (Eqs. 7.37-7.38)
    mu T u_ten = 0, smallest tension of each segment = T_min                 (Eqs. 7.39-7.42)

M, C q_dot, d, k, g, T come from the controller's USRT model (the estimate
of the plant).  Safe command (any status other than OK): all six cables at
T_min -- the tail relaxes onto its springs, which were set to hold it about
straight (section 5.2.4), and no cable goes slack.
"""
from __future__ import annotations

import numpy as np
from tail_dynamics.usrt import dynamics_terms, reduced_state_matrix

from ..config import UsrtControlParameters
from ..estimation.estimate import StateEstimate
from .cable_sets import actuating_solutions, choose_cable_set, tensioning
from .common import (NO_CABLE_SET, STATUS_ESTIMATE_INVALID, STATUS_FALLBACK_INFEASIBLE,
                     STATUS_FALLBACK_SINGULAR, STATUS_OK, ControlOutput, Reference)

MU = reduced_state_matrix()


def outer_loop_acceleration(K0, K1, z, zd, ref: Reference) -> np.ndarray:
    """a_OL of Eq. 7.45 (12-vector) for diagonal gains K0, K1 (4-vectors)."""
    v = ref.acceleration - K0 * (z - ref.position) - K1 * (zd - ref.velocity)
    return MU.T @ v / 3.0


class UsrtController:
    """Eqs. 7.36-7.45 with cable-set memory (see :func:`choose_cable_set`)."""

    def __init__(self, model, params: UsrtControlParameters):
        self.model = model
        self.K0 = np.asarray(params.K0, dtype=float)
        self.K1 = np.asarray(params.K1, dtype=float)
        self.t_min = float(model.T_min)
        self.t_max = float(params.T_max)
        self.active_set = -1  # index of the last set used, -1 for none
        self._safe_u = np.full(6, self.t_min)

    def _safe(self, status, error) -> ControlOutput:
        self.active_set = -1
        return ControlOutput(self._safe_u.copy(), status, NO_CABLE_SET, error)

    def step(self, estimate: StateEstimate, ref: Reference) -> ControlOutput:
        """One control step on a z-space reference; never raises on a bad estimate or a singular matrix."""
        q, qd = estimate.q, estimate.qd
        z, zd = MU @ q, MU @ qd
        error = np.asarray(ref.position, dtype=float) - z
        if not estimate.valid:
            return self._safe(STATUS_ESTIMATE_INVALID, error)
        try:
            terms = dynamics_terms(self.model, q, qd)
        except ValueError:
            return self._safe(STATUS_FALLBACK_SINGULAR, error)
        a_ol = outer_loop_acceleration(self.K0, self.K1, z, zd, ref)
        mu_v = MU @ (terms.M @ a_ol + terms.Cqd + terms.d + terms.k + terms.g)
        mu_t = np.ascontiguousarray(MU @ terms.T)
        if not (np.all(np.isfinite(mu_v)) and np.all(np.isfinite(mu_t))):
            return self._safe(STATUS_FALLBACK_SINGULAR, error)
        u_sets, regular = actuating_solutions(mu_t, mu_v)
        if not regular.any():
            return self._safe(STATUS_FALLBACK_SINGULAR, error)
        index = choose_cable_set(u_sets, regular, self.active_set, 1e-9 * max(1.0, np.abs(u_sets).max()))
        if index < 0:
            return self._safe(STATUS_FALLBACK_INFEASIBLE, error)
        u_act = np.maximum(u_sets[index], 0.0)  # clears round-off negatives within tol
        ok, u_ten = tensioning(mu_t, u_act, self.t_min)
        if not ok:
            return self._safe(STATUS_FALLBACK_SINGULAR, error)
        u = u_act + u_ten
        if not (np.all(np.isfinite(u)) and u.max() <= self.t_max):
            return self._safe(STATUS_FALLBACK_INFEASIBLE, error)
        self.active_set = int(index)
        return ControlOutput(np.maximum(u, self.t_min), STATUS_OK, int(index), error)
