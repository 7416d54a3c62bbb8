"""R3RT kinematics (section 6.1.2, Eqs. 6.5-6.11, 6.17-6.19).

:func:`link_kinematics` follows the text literally in the tail frame: link
orientations R_i (Eq. 6.6), joint axes xi_j (Eq. 6.7), joint centres and COMs
(Eqs. 6.8-6.9), and the geometric Jacobians J_p,i, J_w,i with their time
derivatives.  It is the readable reference and what users inspect; the
dynamics use the planar fast path of :mod:`.chain` instead.
"""
from __future__ import annotations


from dataclasses import dataclass

import numpy as np

from .chain import state_vector
from .params import N_LINKS, R3rtModel, gear_coupling

_G = gear_coupling()
_G.setflags(write=False)
#: _LOWER[i, k] is True when joint k is at or before link i (joint k moves link i).
_LOWER = np.tril(np.ones((N_LINKS, N_LINKS), dtype=bool))


@dataclass(frozen=True)
class LinkKinematics:
    """Kinematics of links / joints 0..12 in the tail frame (arrays indexed by link i or joint j).

    R: (13,3,3) link orientations R_i (Eq. 6.6); xi: (13,3) joint axes (Eq. 6.7);
    p_jnt: (13,3) joint centres (Eq. 6.8); p_com: (13,3) link COMs (Eq. 6.9);
    J_p, J_w: (13,3,3) COM linear and angular velocity Jacobians with respect to
    q = [phi, beta_1, beta_2] (Eqs. 6.17-6.18).  With ``qd`` given also:
    v_com, omega: (13,3) COM velocities and link angular velocities (Eq. 6.11);
    Jd_p, Jd_w: (13,3,3) time derivatives of J_p, J_w (Eqs. 6.17, 6.19).
    """

    R: np.ndarray
    xi: np.ndarray
    p_jnt: np.ndarray
    p_com: np.ndarray
    J_p: np.ndarray
    J_w: np.ndarray
    v_com: np.ndarray | None = None
    omega: np.ndarray | None = None
    Jd_p: np.ndarray | None = None
    Jd_w: np.ndarray | None = None


def _rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_y(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    R[..., 0, 0] = c
    R[..., 0, 2] = s
    R[..., 1, 1] = 1.0
    R[..., 2, 0] = -s
    R[..., 2, 2] = c
    return R


def link_kinematics(model: R3rtModel, q, qd=None) -> LinkKinematics:
    """Link orientations, positions and Jacobians of Eqs. 6.5-6.11 in the tail frame."""
    q = state_vector(q)
    theta = _G @ q                                   # Eq. 6.5 (theta_0 = phi)
    alpha = np.concatenate([[0.0], np.cumsum(theta[1:])])
    R0 = _rot_z(q[0])
    R = R0 @ _rot_y(alpha)                           # Eq. 6.6
    z_axes = R[:, :, 2]
    xi = R[:, :, 1].copy()                           # Eq. 6.7
    xi[0] = R0[:, 2]
    p_jnt = np.empty((N_LINKS, 3))                   # Eq. 6.8
    p_jnt[0] = model.p_T0_jnt
    p_jnt[1] = model.p_T0_jnt + R0 @ model.p_01_jnt
    p_jnt[2:] = p_jnt[1] + model.L_JJ * np.cumsum(z_axes[1:-1], axis=0)
    p_com = p_jnt + model.L_JC * z_axes              # Eq. 6.9
    p_com[0] = p_jnt[0] + R0 @ model.p_0_JC
    # Geometric Jacobians over the 13 joints: column k of link i is xi_k x p_{k,i,JC}
    # (Eq. 6.10) for joints k <= i, then mapped to q by the gear coupling G.
    lever = p_com[:, None, :] - p_jnt[None, :, :]            # (i, k, 3)
    mask = _LOWER[:, :, None]
    J13_p = np.where(mask, np.cross(xi[None, :, :], lever), 0.0)
    J13_w = np.where(mask, xi[None, :, :], 0.0)
    J_p = np.einsum("ikc,kq->icq", J13_p, _G)
    J_w = np.einsum("ikc,kq->icq", J13_w, _G)
    if qd is None:
        return LinkKinematics(R, xi, p_jnt, p_com, J_p, J_w)
    qd = state_vector(qd, "qd")
    omega = J_w @ qd                                  # Eq. 6.11
    v_com = J_p @ qd
    # Joint centre k is carried by link k-1: its velocity from joints m < k.
    jlever = p_jnt[:, None, :] - p_jnt[None, :, :]
    strict = np.tril(np.ones((N_LINKS, N_LINKS), dtype=bool), -1)[:, :, None]
    J13_jnt = np.where(strict, np.cross(xi[None, :, :], jlever), 0.0)
    v_jnt = np.einsum("ikc,k->ic", J13_jnt, _G @ qd)
    xi_dot = np.cross(omega, xi)                      # axes are fixed in their links
    dlever = v_com[:, None, :] - v_jnt[None, :, :]
    J13d_p = np.where(mask, np.cross(xi_dot[None, :, :], lever) + np.cross(xi[None, :, :], dlever), 0.0)
    J13d_w = np.where(mask, xi_dot[None, :, :], 0.0)
    Jd_p = np.einsum("ikc,kq->icq", J13d_p, _G)
    Jd_w = np.einsum("ikc,kq->icq", J13d_w, _G)
    return LinkKinematics(R, xi, p_jnt, p_com, J_p, J_w, v_com, omega, Jd_p, Jd_w)
