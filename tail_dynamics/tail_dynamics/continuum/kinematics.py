"""Continuum robot kinematics, Eqs. 4.5-4.16, shared by the cable and rod robots.

Subsegment i (between disks i-1 and i) has curvatures beta_i, gamma_i and, for
cables, the twist epsilon_i (Eq. 4.5).  With k_i, phi_i, theta_i of Eq. 4.6 the
relative rotation of Eq. 4.8 is

    R_Z(phi) R_Y(theta) R_Z(eps - phi) = Exp(a) R_Z(eps),   a = L_0 [-gamma, beta, 0],

a rotation by theta about the bending-plane normal [-sin phi, cos phi, 0] followed
by the twist.  Written with the rotation vector ``a`` every expression is a power
series in theta^2 = L_0^2 (beta^2 + gamma^2): the k_i -> 0 limit discussed under
Eq. 4.7 is exact and smooth (no atan2, no division by k_i).  Eq. 4.7 is the arc
integral p = L_0 J_l(a) e_z with J_l the left Jacobian of SO(3),

    p = L_0 [c1 L_0 beta, c1 L_0 gamma, sin(theta)/theta]    (c1 = (1 - cos theta)/theta^2),

which is Eq. 4.7 term by term.  The relative angular velocity is the true
angular velocity of Eq. 4.8, omega = J_l(a) a_dot + eps_dot z (z = Exp(a) e_z),
so that Eq. 4.16 (R_dot = omega x R) holds; its components normal to z equal
Eq. 4.12, its component along z differs from Eq. 4.10 by
-(1 - cos theta) phi_dot (see doc/continuum.md).

Chain recursion: Eqs. 4.13-4.15 for R_i, p_i, omega_i; Jacobians of Eq. 4.2 and
the velocity-product accelerations (J_dot q_dot) follow the same recursion.
Index 0 of every per-disk array is the base (disk 0), R_0 = E_3, p_0 = 0.
"""
from __future__ import annotations

from math import cos, factorial, sin, sqrt

import numpy as np
from numba import njit

_NT = 12  # series terms; truncation < 1e-17 for theta <= 1


def _series(offset: int, derivative: int) -> np.ndarray:
    """Taylor coefficients in x = theta^2 of 2^m d^m/dx^m sum (-1)^n x^n/(2n+offset)!."""
    out = np.zeros(_NT)
    for j in range(_NT):
        n = j + derivative
        fall = 1.0
        for r in range(derivative):
            fall *= n - r
        out[j] = (2.0 ** derivative) * fall * (-1.0) ** n / factorial(2 * n + offset)
    return out


_C1, _D1, _E1 = _series(2, 0), _series(2, 1), _series(2, 2)
_C2, _D2, _E2 = _series(3, 0), _series(3, 1), _series(3, 2)


@njit(cache=True)
def _horner(coef, x):
    acc = 0.0
    for j in range(coef.shape[0] - 1, -1, -1):
        acc = acc * x + coef[j]
    return acc


@njit(cache=True)
def arc_coefficients(x):
    """Coefficients of the arc, smooth in x = theta^2 (theta = k_i L_0).

    Returns (s, c1, c2, d1, d2, e1, e2) with s = sin t/t, c1 = (1 - cos t)/t^2,
    c2 = (t - sin t)/t^3, d = (dc/dt)/t, e = (dd/dt)/t.  Series below t = 1,
    closed forms above.
    """
    if x < 1.0:
        c1 = _horner(_C1, x)
        c2 = _horner(_C2, x)
        return (1.0 - x * c2, c1, c2, _horner(_D1, x), _horner(_D2, x),
                _horner(_E1, x), _horner(_E2, x))
    t = sqrt(x)
    st, ct = sin(t), cos(t)
    omc, tms = 1.0 - ct, t - st
    t2 = x
    t3, t4 = t2 * t, t2 * t2
    t5, t6, t7 = t4 * t, t4 * t2, t4 * t3
    return (st / t, omc / t2, tms / t3,
            st / t3 - 2.0 * omc / t4,
            omc / t4 - 3.0 * tms / t5,
            ct / t4 - 5.0 * st / t5 + 8.0 * omc / t6,
            st / t5 - 7.0 * omc / t6 + 15.0 * tms / t7)


@njit(cache=True)
def cross(a, b):
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True)
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _exp_rotation(a, s, c1):
    """Rodrigues: Exp(a) = E_3 + s [a]x + c1 [a]x^2."""
    R = np.empty((3, 3))
    x, y, z = a[0], a[1], a[2]
    xx, yy, zz, xy, xz, yz = x * x, y * y, z * z, x * y, x * z, y * z
    R[0, 0] = 1.0 - c1 * (yy + zz)
    R[1, 1] = 1.0 - c1 * (xx + zz)
    R[2, 2] = 1.0 - c1 * (xx + yy)
    R[0, 1] = -s * z + c1 * xy
    R[1, 0] = s * z + c1 * xy
    R[0, 2] = s * y + c1 * xz
    R[2, 0] = -s * y + c1 * xz
    R[1, 2] = -s * x + c1 * yz
    R[2, 1] = s * x + c1 * yz
    return R


@njit(cache=True)
def _arc_rates(a, ad, L0, c1, c2, d1, d2):
    """Relative angular velocity J_l(a) a_dot and position rate for one arc."""
    ez = np.array([0.0, 0.0, 1.0])
    adad = dot(a, ad)
    axad = cross(a, ad)
    w = ad + c1 * axad + c2 * cross(a, axad)
    axez = cross(a, ez)
    adxez = cross(ad, ez)
    pd = L0 * (d1 * adad * axez + c1 * adxez + d2 * adad * cross(a, axez)
               + c2 * (cross(ad, axez) + cross(a, adxez)))
    return w, pd


@njit(cache=True)
def subsegment(qi, qdi, L0, dofs):
    """Relative kinematics of one subsegment in the frame of disk i-1.

    qi = (beta, gamma[, eps]) and their rates.  Returns R_rel (Eq. 4.8), p_rel
    (Eq. 4.7), S (omega_rel = S q_dot_i), P (p_rel_dot = P q_dot_i) and the
    velocity-product terms S_dot q_dot_i, P_dot q_dot_i.
    """
    beta, gamma = qi[0], qi[1]
    a = np.array([-L0 * gamma, L0 * beta, 0.0])
    ad = np.array([-L0 * qdi[1], L0 * qdi[0], 0.0])
    x = dot(a, a)
    s, c1, c2, d1, d2, e1, e2 = arc_coefficients(x)
    ez = np.array([0.0, 0.0, 1.0])
    E = _exp_rotation(a, s, c1)
    axez = cross(a, ez)
    p = L0 * (ez + c1 * axez + c2 * cross(a, axez))
    S = np.zeros((3, dofs))
    P = np.zeros((3, dofs))
    for col in range(2):
        unit = np.array([0.0, L0, 0.0]) if col == 0 else np.array([-L0, 0.0, 0.0])
        w, pd = _arc_rates(a, unit, L0, c1, c2, d1, d2)
        S[:, col] = w
        P[:, col] = pd
    # velocity-product (bias) terms with q_ddot = 0
    adad = dot(a, ad)
    adsq = dot(ad, ad)
    axad = cross(a, ad)
    w_bend = ad + c1 * axad + c2 * cross(a, axad)
    sig = d1 * adad * axad + d2 * adad * cross(a, axad) + c2 * cross(ad, axad)
    adxez = cross(ad, ez)
    pi = L0 * ((e1 * adad * adad + d1 * adsq) * axez + 2.0 * d1 * adad * adxez
               + (e2 * adad * adad + d2 * adsq) * cross(a, axez)
               + 2.0 * d2 * adad * (cross(ad, axez) + cross(a, adxez))
               + 2.0 * c2 * cross(ad, adxez))
    if dofs == 3:
        eps, epsd = qi[2], qdi[2]
        ce, se = cos(eps), sin(eps)
        Rz = np.array([[ce, -se, 0.0], [se, ce, 0.0], [0.0, 0.0, 1.0]])
        R = E @ Rz
        z = E[:, 2].copy()
        S[:, 2] = z
        sig = sig + epsd * cross(w_bend, z)
    else:
        R = E
    return R, p, S, P, sig, pi


@njit(cache=True)
def skew_mul(d, J):
    """[d]x J for a 3 x n matrix J."""
    out = np.empty_like(J)
    out[0] = d[1] * J[2] - d[2] * J[1]
    out[1] = d[2] * J[0] - d[0] * J[2]
    out[2] = d[0] * J[1] - d[1] * J[0]
    return out


@njit(cache=True)
def chain(q, qd, L0, dofs):
    """Disk frames, velocities, Jacobians and velocity-product accelerations.

    Returns R (9,3,3), p (9,3), Jw (9,3,n), Jp (9,3,n), w (9,3), v (9,3),
    wd_b (9,3), a_b (9,3), where wd_b and a_b are the angular and linear
    accelerations for q_ddot = 0 (J_dot q_dot).  Eqs. 4.13-4.16 and 4.2.
    """
    n = q.shape[0]
    nd = n // dofs
    R = np.zeros((nd + 1, 3, 3))
    p = np.zeros((nd + 1, 3))
    Jw = np.zeros((nd + 1, 3, n))
    Jp = np.zeros((nd + 1, 3, n))
    w = np.zeros((nd + 1, 3))
    v = np.zeros((nd + 1, 3))
    wd = np.zeros((nd + 1, 3))
    acc = np.zeros((nd + 1, 3))
    R[0] = np.eye(3)
    for i in range(1, nd + 1):
        lo = (i - 1) * dofs
        Rr, pr, S, P, sig, pi = subsegment(q[lo:lo + dofs], qd[lo:lo + dofs], L0, dofs)
        Rp = R[i - 1]
        d = Rp @ pr
        RS = Rp @ S
        RP = Rp @ P
        wrel = RS @ qd[lo:lo + dofs]
        vrel = RP @ qd[lo:lo + dofs]
        R[i] = Rp @ Rr
        p[i] = p[i - 1] + d
        Jw[i] = Jw[i - 1]
        Jw[i, :, lo:lo + dofs] += RS
        Jp[i] = Jp[i - 1] - skew_mul(d, Jw[i - 1])
        Jp[i, :, lo:lo + dofs] += RP
        wp = w[i - 1]
        w[i] = wp + wrel
        v[i] = v[i - 1] + cross(wp, d) + vrel
        wd[i] = wd[i - 1] + cross(wp, wrel) + Rp @ sig
        acc[i] = (acc[i - 1] + cross(wd[i - 1], d) + cross(wp, cross(wp, d))
                  + 2.0 * cross(wp, vrel) + Rp @ pi)
    return R, p, Jw, Jp, w, v, wd, acc


def disk_frames(model, q):
    """Disk orientations R_i and positions p_i, i = 0..8 (Eqs. 4.13-4.14)."""
    q = np.asarray(q, dtype=float)
    R, p, *_ = chain(q, np.zeros_like(q), model.L0, model.dofs)
    return R, p


def disk_positions(model, q):
    """Disk centre positions p_1..p_8 in the base frame, shape (8, 3) (Eq. 4.14)."""
    return disk_frames(model, q)[1][1:]


def curvature_polar(model, q):
    """k_i, phi_i, theta_i of Eq. 4.6 per subsegment (phi_i = 0 where k_i = 0)."""
    qs = np.asarray(q, dtype=float).reshape(-1, model.dofs)
    k = np.hypot(qs[:, 0], qs[:, 1])
    return k, np.arctan2(qs[:, 1], qs[:, 0]), k * model.L0
