"""R3RT tail base loading F_T, M_T (section 6.1.4, Eqs. 6.33-6.35).

F_T = -F_RH,grv + sum_i (F_i,inr - F_i,grv)
M_T = -p_RH,COM x F_RH,grv + sum_i (M_i,inr + p_i,COM x (F_i,inr - F_i,grv))

with F_i,inr = m_i p_dd_i,COM (Eq. 6.14), M_i,inr = I_i w_d_i + w_i x I_i w_i
(Eq. 6.15), F_grv = -m g x_T (Eqs. 6.25, 6.35), all in the tail frame about its
origin.  Gear and actuation loads are internal and do not appear.  The link sums
are read off :func:`~.chain.chain_sums` in link 0's frame and rotated into the
tail frame once.
"""
from __future__ import annotations

import numpy as np

from .chain import JX1, JX2, JZ1, JZ2, ONE, XD, XDD, ZDD, ChainSums, X, Z, as_floats, chain_sums
from .dynamics import _terms, transmission_matrix
from .params import R3rtModel


def _base_wrench(model: R3rtModel, cs: ChainSums, qdd):
    """(F_T, M_T) from the chain sums and q_dd; see the module doc."""
    S, sc, ss = cs.S, cs.sc, cs.ss
    ddphi, ddb1, ddb2 = as_floats(qdd)
    cphi, sphi, dphi = cs.cphi, cs.sphi, cs.dphi
    w2 = dphi * dphi
    g = model.gravity
    S1, SX, SZ = S[ONE], S[X], S[Z]
    # Link COM accelerations in link 0's frame (cylindrical about the roll axis, Eq. 6.17):
    # a = (x_dd,bias + J_x beta_dd - x dphi^2,  2 x_d dphi + x ddphi,  z_dd,bias + J_z beta_dd).
    # sum_i w_i a_i for weights w = m, m x, m z are rows ONE, X, Z of S.
    def acc(row):
        return (row[XDD] + ddb1 * row[JX1] + ddb2 * row[JX2] - w2 * row[X],
                2.0 * dphi * row[XD] + ddphi * row[X],
                row[ZDD] + ddb1 * row[JZ1] + ddb2 * row[JZ2])
    (ax, ay, az), (xax, xay, xaz), (zax, zay, zaz) = acc(S1), acc(SX), acc(SZ)
    # f_i = F_i,inr - F_i,grv = m_i (a_i + g x_T), x_T = (cos phi, -sin phi, 0) here (Eq. 6.25).
    gx, gy = g * cphi, -g * sphi
    fx, fy, fz = ax + S1[ONE] * gx, ay + S1[ONE] * gy, az
    # sum p_i x f_i about joint 0 with p_i = (x, 0, z): (-z fy, z fx - x fz, x fy).
    zfx, zfy = zax + S1[Z] * gx, zay + S1[Z] * gy
    xfy, xfz = xay + S1[X] * gy, xaz
    # sum M_i,inr (Eq. 6.15): w = (0, alpha_d, dphi), w_d = (-alpha_d dphi, alpha_dd, ddphi),
    # I = [[A, 0, B], [0, Iyy, 0], [B, 0, C]] (Eq. 6.16), B = -dI s c, C = Izz + dI s^2, A + C = Ixx + Izz.
    db1, db2 = cs.db1, cs.db2
    B_sum = -sc[0]
    B_da = -(sc[1] * db1 + sc[2] * db2)
    k1, k2 = model.chain.gyro_D
    y1, y2 = model.chain.iyy_D
    mx = dphi * (k1 * db1 + k2 * db2 + 2.0 * (ss[1] * db1 + ss[2] * db2)) + ddphi * B_sum - zfy
    my = y1 * ddb1 + y2 * ddb2 + w2 * B_sum + zfx - xfz
    mz = ddphi * (model.chain.izz_sum + ss[0]) - 2.0 * dphi * B_da + xfy
    # Rotate to the tail frame, move the moment to the tail frame origin, add the housing.
    Fx, Fy = cphi * fx - sphi * fy, sphi * fx + cphi * fy
    px, py, pz = model.p_T0_jnt.tolist()
    hx, hy, hz = model.p_RH_COM.tolist()
    w_rh = model.m_RH * g                                  # -F_RH,grv = m_RH g x_T (Eq. 6.35)
    F_T = np.array([Fx + w_rh, Fy, fz])
    M_T = np.array([cphi * mx - sphi * my + py * fz - pz * Fy,
                    sphi * mx + cphi * my + pz * Fx - px * fz + hz * w_rh,
                    mz + px * Fy - py * Fx - hy * w_rh])
    return F_T, M_T


def base_wrench(model: R3rtModel, q, qd, qdd):
    """(F_T [N], M_T [N m]) of Eqs. 6.33-6.35, tail frame, moment about the tail frame origin.

    Held still, F_T = +(total weight) x_T: the load the mount applies to the housing.
    The tail loads the robot (or load cell) with -F_T, -M_T.
    """
    return _base_wrench(model, chain_sums(model, q, qd), qdd)


def static_base_wrench(model: R3rtModel, q):
    """Base wrench of the tail held still at q (gravity only)."""
    return base_wrench(model, q, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def dynamics_and_base_wrench(model: R3rtModel, q, qd, qdd):
    """(M, C q_d, g, F_T, M_T) at (q, q_d, q_dd) from one chain evaluation (the fast path)."""
    cs = chain_sums(model, q, qd)
    return (*_terms(model, cs), *_base_wrench(model, cs, qdd))


def forward_dynamics_and_base_wrench(model: R3rtModel, q, qd, u):
    """(q_dd, F_T, M_T) for input u (Eq. 6.4 then Eqs. 6.33-6.35), one chain evaluation.

    What a simulated tail plant needs per step: the motion and the load it puts on the robot.
    """
    cs = chain_sums(model, q, qd)
    M, Cqd, g = _terms(model, cs)
    qdd = np.linalg.solve(M, transmission_matrix(model) @ np.asarray(u, dtype=float) - Cqd - g)
    return (qdd, *_base_wrench(model, cs, qdd))
