"""R3RT equations of motion M(q) q_dd + C(q, q_d) q_d + g(q) = T u (Eq. 6.4).

The reduced terms are the gear-coupled projections of the 13 joint equations
(Eqs. 6.22, 6.23, 6.26 with Eq. 6.30 summing joints 1-6 and 7-12), i.e.
M = G^T M_13 G, C q_d = G^T (C_13 G q_d), g = G^T g_13 with G the 13x3 coupling
of Eq. 6.5.  They are read off the sums of :func:`~.chain.chain_sums`, written
in link 0's frame, where the link Jacobians are

* roll:    J_p,i phi-column = (0, x_i, 0),  J_w,i phi-column = (0, 0, 1);
* bending: J_p,i beta-columns = (dx_i/dbeta, 0, dz_i/dbeta),  J_w,i = (0, D_i, 0);

and link i's inertia tensor is I_i = R_Y(alpha_i) diag(Ixx, Iyy, Izz) R_Y(alpha_i)^T
(Eq. 6.16), so e_z . I_i e_z = Izz + (Ixx - Izz) s^2 and e_x . I_i e_z = -(Ixx - Izz) s c.
With principal-axis link inertias and the chain in the bending plane, roll and
bending do not couple in M (row phi of M is [M_phiphi, 0, 0]); they couple
through C q_d and g.
"""
from __future__ import annotations

import numpy as np

from .chain import JX1, JX2, JZ1, JZ2, ONE, XD, XDD, ZDD, ChainSums, X, chain_sums
from .kinematics import link_kinematics
from .params import R3rtModel


def _terms(model: R3rtModel, cs: ChainSums):
    """(M, C q_d, g) from the chain sums (Eqs. 6.22, 6.23, 6.26)."""
    S, sc, ss = cs.S, cs.sc, cs.ss
    dphi = cs.dphi
    w2 = dphi * dphi
    rotor = model.chain.bend_rotor_inertia
    (r11, r12), (_, r22) = rotor
    SJX1, SJX2, SJZ1, SJZ2 = S[JX1], S[JX2], S[JZ1], S[JZ2]
    m12 = SJX1[JX2] + SJZ1[JZ2] + r12
    M = np.array([[S[X][X] + model.chain.izz_sum + ss[0], 0.0, 0.0],
                  [0.0, SJX1[JX1] + SJZ1[JZ1] + r11, m12],
                  [0.0, m12, SJX2[JX2] + SJZ2[JZ2] + r22]])
    # Roll row: d(M_phiphi)/dt dphi; bending rows: J^T m (bias acceleration including
    # the roll centripetal -x dphi^2) plus the gyroscopic sum of B_i D_i dphi^2.
    Cqd = np.array([2.0 * dphi * (S[X][XD] + sc[1] * cs.db1 + sc[2] * cs.db2),
                    SJX1[XDD] - w2 * SJX1[X] + SJZ1[ZDD] - w2 * sc[1],
                    SJX2[XDD] - w2 * SJX2[X] + SJZ2[ZDD] - w2 * sc[2]])
    gc = model.gravity * cs.cphi
    g = np.array([-model.gravity * cs.sphi * S[ONE][X], gc * S[ONE][JX1], gc * S[ONE][JX2]])
    return M, Cqd, g


def dynamics_terms(model: R3rtModel, q, qd):
    """(M(q), C(q, q_d) q_d, g(q)) of Eq. 6.4 in one vectorized pass over the 13 links."""
    return _terms(model, chain_sums(model, q, qd))


def mass_matrix(model: R3rtModel, q) -> np.ndarray:
    """Inertia matrix M(q) of Eq. 6.22 (3x3, symmetric positive definite)."""
    return dynamics_terms(model, q, (0.0, 0.0, 0.0))[0]


def coriolis_vector(model: R3rtModel, q, qd) -> np.ndarray:
    """Centripetal and Coriolis generalized forces C(q, q_d) q_d of Eq. 6.23."""
    return dynamics_terms(model, q, qd)[1]


def gravity_vector(model: R3rtModel, q) -> np.ndarray:
    """Gravitational generalized forces g(q) of Eq. 6.26 (gravity along -x_T, Eq. 6.25)."""
    return dynamics_terms(model, q, (0.0, 0.0, 0.0))[2]


def transmission_matrix(model: R3rtModel, q=None) -> np.ndarray:
    """Actuation transmission T of Eq. 6.32: diag(1, 6 r_cbl, 6 r_cbl), u = [tau, T_1, T_2].

    Independent of q; the S-path routing (Eq. 6.31) cancels T_2 over segment 1.
    """
    return np.diag([1.0, 6.0 * model.r_cbl, 6.0 * model.r_cbl])


def forward_dynamics(model: R3rtModel, q, qd, u) -> np.ndarray:
    """q_dd = M^-1 (T u - C q_d - g) (Eq. 6.4)."""
    M, Cqd, g = dynamics_terms(model, q, qd)
    tau = transmission_matrix(model) @ np.asarray(u, dtype=float)
    return np.linalg.solve(M, tau - Cqd - g)


def inverse_dynamics(model: R3rtModel, q, qd, qdd) -> np.ndarray:
    """u = T^-1 (M q_dd + C q_d + g): roll torque [N m] and cable tensions [N] (Eq. 6.4)."""
    M, Cqd, g = dynamics_terms(model, q, qd)
    tau = M @ np.asarray(qdd, dtype=float) + Cqd + g
    return tau / np.diag(transmission_matrix(model))


def kinetic_energy(model: R3rtModel, q, qd) -> float:
    """Sum over links of 1/2 m |v_COM|^2 + 1/2 w^T I w, from :func:`link_kinematics`."""
    kin = link_kinematics(model, q, qd)
    inertia = np.einsum("iab,ib,icb->iac", kin.R, model.inertias, kin.R)   # Eq. 6.16
    rot = np.einsum("ia,iab,ib->", kin.omega, inertia, kin.omega)
    trans = model.masses @ np.einsum("ia,ia->i", kin.v_com, kin.v_com)
    return 0.5 * float(trans + rot)


def potential_energy(model: R3rtModel, q) -> float:
    """Gravitational potential sum m_i g x_T . p_i,COM of links 0..12 and the housing."""
    kin = link_kinematics(model, q)
    links = model.masses @ kin.p_com[:, 0]
    return float(model.gravity * (links + model.m_RH * model.p_RH_COM[0]))
