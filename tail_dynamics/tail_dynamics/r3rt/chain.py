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
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from .params import R3rtModel

# Row indices of K (and of the Gram matrix S).
ONE, Z, XD, ZDD, JX1, JX2, X, ZD, XDD, JZ1, JZ2 = range(11)


@dataclass(frozen=True, eq=False)
class ChainConstants:
    """Configuration-independent arrays of :func:`chain_sums`, built once per model.

    Rows of W [c, c a_d, c a_d^2, c D_1, c D_2, s, s a_d, s a_d^2, s D_1, s D_2] are
    [z, x_d, -z_dd, dx/db_1, dx/db_2, x, -z_d, -x_dd, -dz/db_1, -dz/db_2] less the base
    offsets: ``row_signs`` and ``row_base`` fix that, and ``weights_T`` = (W diag(sqrt m))^T
    scales link i by sqrt(m_i) so that K K^T is mass weighted.
    """

    D_rows: np.ndarray               # (2,13) D^T
    weights_T: np.ndarray            # (13,13)
    row_signs: np.ndarray            # (10,1)
    row_base: np.ndarray             # (10,13)
    sqrt_masses: np.ndarray          # (13,)
    sin_cos_phase: np.ndarray        # (2,1): sin(alpha + [0, pi/2]) = [sin, cos]
    ones: np.ndarray                 # (13,)
    inertia_xx_minus_zz: np.ndarray  # (13,) dI
    ones_and_D: np.ndarray           # (13,3) [1, D_1, D_2]
    bend_rotor_inertia: tuple        # sum_i I_yy,i D_i D_i^T (2x2)
    iyy_D: tuple                     # sum_i I_yy,i D_i
    gyro_D: tuple                    # sum_i (I_zz - I_xx - I_yy)_i D_i
    izz_sum: float                   # sum_i I_zz,i


def chain_constants(model: R3rtModel) -> ChainConstants:
    """The fast-path constants of ``model`` (see :class:`ChainConstants` and the module doc)."""
    n = model.masses.shape[0]
    D = model.dalpha_dbeta
    W = np.tril(np.full((n, n), float(model.L_JJ)), -1)      # W_ik = L_JJ (0 < k < i), L_JC (k = i)
    np.fill_diagonal(W, model.L_JC)
    W[0, :] = 0.0
    W[:, 0] = 0.0
    sqrt_m = np.sqrt(model.masses)
    base = np.zeros((10, n))
    base[0], base[5] = model.p_01_jnt[2], model.p_01_jnt[0]   # z, x of joint 1 (links 1..12)
    base[0, 0], base[5, 0] = model.p_0_JC[2], model.p_0_JC[0]  # link 0 COM
    Ixx, Iyy, Izz = model.inertias.T
    arrays = dict(
        D_rows=np.ascontiguousarray(D.T), weights_T=np.ascontiguousarray((W * sqrt_m[:, None]).T),
        row_signs=np.array([1.0, 1.0, -1.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0])[:, None],
        row_base=base * sqrt_m, sqrt_masses=sqrt_m, sin_cos_phase=np.array([[0.0], [np.pi / 2]]),
        ones=np.ones(n), inertia_xx_minus_zz=Ixx - Izz, ones_and_D=np.column_stack([np.ones(n), D]))
    for arr in arrays.values():
        arr.setflags(write=False)
    return ChainConstants(**arrays,
                          bend_rotor_inertia=tuple(map(tuple, ((D.T * Iyy) @ D).tolist())),
                          iyy_D=tuple((Iyy @ D).tolist()), gyro_D=tuple(((Izz - Ixx - Iyy) @ D).tolist()),
                          izz_sum=float(Izz.sum()))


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
    k = model.chain
    D1, D2 = k.D_rows
    alpha, da = np.dot(((b1, b2), (db1, db2)), k.D_rows)
    sc = np.sin(alpha + k.sin_cos_phase)                     # rows sin(alpha), cos(alpha)
    # W [c, s] x [1, a_d, a_d^2, D_1, D_2]: rows Z..JZ2 of K up to signs and base offsets.
    V = (sc[::-1, None, :] * np.array([k.ones, da, da * da, D1, D2])).reshape(10, -1)
    # K is stored scaled by sqrt(m_i) per link, so S = K K^T is the mass-weighted Gram matrix.
    K = np.empty((11, alpha.shape[0]))
    K[ONE] = k.sqrt_masses
    K[Z:] = np.dot(V, k.weights_T) * k.row_signs + k.row_base
    S = np.dot(K, K.T).tolist()
    rot = np.dot(k.inertia_xx_minus_zz * sc[0] * sc, k.ones_and_D).tolist()
    return ChainSums(S, rot[0], rot[1], math.cos(phi), math.sin(phi), dphi, db1, db2)
