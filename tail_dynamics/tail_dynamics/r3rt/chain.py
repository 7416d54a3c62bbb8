"""Vectorized hot path shared by the dynamics and the base loading.

Every bending joint axis is R_Z(phi) y (Eq. 6.7), so in link 0's frame the
chain is planar: link i is turned by the cumulative bend alpha_i = D_i . beta
(R_i = R_Z(phi) R_Y(alpha_i), Eq. 6.6, with D_i the number of segment-1 and
segment-2 joints at or before link i) and its COM is (Eqs. 6.8-6.9)

    x_i = x_base,i + sum_k W_ik sin(alpha_k),  z_i = z_base,i + sum_k W_ik cos(alpha_k),

W_ik = L_JJ for 0 < k < i, L_JC for k = i (link 0: the constant p_0,JC).  The
time and beta derivatives keep the weights W, so the rows

    K = [1, z, x_d, z_dd,bias, dx/dbeta_1, dx/dbeta_2, x, z_d, x_dd,bias, dz/dbeta_1, dz/dbeta_2]

over the 13 links come from one (10,13)x(13,13) product of W with
[sin, cos](alpha) x [1, alpha_d, alpha_d^2, D_1, D_2] (x_d, ..._bias: from
bending, at beta_dd = 0).  Every mass-weighted sum the equations of motion and
the base wrench need (M, C q_d, g of Eqs. 6.22-6.26 and the link force and
moment sums of Eqs. 6.33-6.34) is an entry of the mass-weighted Gram matrix
S = K diag(m) K^T, one more product.  The rotational terms need only
sum_i dI_i s_i c_i [1, D_i] and sum_i dI_i s_i^2 [1, D_i] with dI = I_xx - I_zz
(the link inertia in link 0's frame is R_Y(alpha) diag(I) R_Y(alpha)^T, Eq. 6.16).
The remaining algebra is on a handful of Python floats.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .params import R3rtModel

# Row indices of K (and of the Gram matrix S).
ONE, Z, XD, ZDD, JX1, JX2, X, ZD, XDD, JZ1, JZ2 = range(11)


class ChainSums(NamedTuple):
    """Mass-weighted sums over links 0..12 at (q, q_d); see module doc.

    S: 11x11 nested list, S[a][b] = sum_i m_i K_a,i K_b,i (rows named by the constants above).
    ss, sc: sum_i dI_i s_i^2 [1, D_i1, D_i2] and sum_i dI_i s_i c_i [1, D_i1, D_i2].
    """

    S: list
    ss: list
    sc: list
    cphi: float
    sphi: float
    dphi: float
    db1: float
    db2: float


def as_floats(v) -> tuple:
    """Three Python floats from a 3-vector (list, tuple or array), cheap on the hot path."""
    try:
        return tuple(v.tolist())
    except AttributeError:
        return tuple(map(float, v))


def chain_sums(model: R3rtModel, q, qd) -> ChainSums:
    """The sums of the module doc for state (q, q_d): two small matrix products, no link loop."""
    phi, b1, b2 = as_floats(q)
    dphi, db1, db2 = as_floats(qd)
    D1, D2 = model.dalpha_dbeta_rows
    alpha, da = np.dot(((b1, b2), (db1, db2)), model.dalpha_dbeta_rows)
    sc = np.sin(alpha + model.sin_cos_phase)                 # rows sin(alpha), cos(alpha)
    # [s, c] x [1, a_d, a_d^2, D_1, D_2] -> W times these ten rows gives, up to the signs
    # and base offsets in chain_row_signs / chain_row_base, rows Z..JZ2 of K.
    V = (sc[::-1, None, :] * np.array([model.ones, da, da * da, D1, D2])).reshape(10, -1)
    # K is stored scaled by sqrt(m_i) per link, so S = K K^T is the mass-weighted Gram matrix.
    K = np.empty((11, alpha.shape[0]))
    K[ONE] = model.sqrt_masses
    K[Z:] = np.dot(V, model.chain_weights_T) * model.chain_row_signs + model.chain_row_base
    S = np.dot(K, K.T).tolist()
    rot = np.dot(model.inertia_xx_minus_zz * sc[0] * sc, model.ones_and_dalpha_dbeta).tolist()
    return ChainSums(S, rot[0], rot[1], math.cos(phi), math.sin(phi), dphi, db1, db2)
