"""Kinematic cable planning of section 6.2.5.

All six pitch angles are taken equal to phi_des and all six yaw angles to
theta_des; the planned cable displacements are Eq. 6.59 evaluated there, and
their rates the Jacobian of Eq. 6.59 times the planned joint rates.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .dynamics import dynamics_terms
from .params import N_JOINTS, UsrtModel


class CablePlan(NamedTuple):
    """Planned joint states and cable displacements, one row per sample."""

    q: np.ndarray          #: (N,12) planned joint angles
    qd: np.ndarray         #: (N,12) planned joint rates
    delta: np.ndarray      #: (N,6) planned cable displacements delta_k,des (m)
    delta_dot: np.ndarray  #: (N,6) their rates (m/s)


def uniform_joint_plan(model: UsrtModel, phi_des, theta_des, phi_dot_des, theta_dot_des) -> CablePlan:
    """Cable plan for every joint at (phi_des, theta_des) with rates (Eq. 6.59)."""
    cols = [np.atleast_1d(np.asarray(x, dtype=float)) for x in
            (phi_des, theta_des, phi_dot_des, theta_dot_des)]
    phi, theta, phid, thetad = np.broadcast_arrays(*cols)
    ones = np.ones(N_JOINTS)
    q = np.hstack([np.outer(phi, ones), np.outer(theta, ones)])
    qd = np.hstack([np.outer(phid, ones), np.outer(thetad, ones)])
    delta = np.empty((len(q), 6))
    delta_dot = np.empty((len(q), 6))
    for i in range(len(q)):
        terms = dynamics_terms(model, q[i], qd[i])
        delta[i] = terms.delta
        delta_dot[i] = terms.J_delta @ qd[i]
    return CablePlan(q, qd, delta, delta_dot)
