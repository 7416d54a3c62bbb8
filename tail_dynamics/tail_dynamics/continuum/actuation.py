"""Robot-specific actuation loading: cables (Eqs. 4.17-4.21, 4.43-4.47) and rods
(Eqs. 4.22-4.28, 4.48-4.60).

Both return per-disk forces F_i and moments M_i (about the disk COM, base frame,
row 0 = base, unused) for :func:`loading.generalized_from_disk_loads`.  A force
at a routing hole R_i r_k contributes (R_i r_k) x F to the moment (Eq. 4.47 and
section 4.3's "equivalent force and moment at the centre of mass").

``sat_fixed``: NaN selects the dynamic pull-in saturation sigma = sat(-d_dot/d_sat);
a number (+1, -1, 0) fixes it, as in the static model of Fig. 4.14.
"""
from __future__ import annotations

from math import atan2, isnan, sqrt

import numpy as np
from numba import njit

from .friction import cable_tensions, rod_contacts, saturation
from .kinematics import cross, dot


@njit(cache=True)
def _unit(x):
    n = sqrt(dot(x, x))
    return x / n, n


@njit(cache=True)
def cable_loads(R, p, w, v, r_local, T_base, mu, d_sat, n_iter, sat_fixed):
    """Disk loads of the cables tied at disk 8, the tensions (8, K) and their iterates."""
    nd = p.shape[0] - 1
    K = r_local.shape[0]
    hole = np.empty((nd + 1, K, 3))
    hole_v = np.zeros((nd + 1, K, 3))
    off = np.empty((nd + 1, K, 3))
    for i in range(nd + 1):
        for k in range(K):
            off[i, k] = R[i] @ r_local[k]
            hole[i, k] = p[i] + off[i, k]
            if i > 0:
                hole_v[i, k] = v[i] + cross(w[i], off[i, k])
    # cable subsegments (Eq. 4.18), unit vectors and length rates (Eqs. 4.19-4.20)
    u = np.empty((nd, K, 3))
    Ld = np.empty((nd, K))
    for i in range(nd):
        for k in range(K):
            u[i, k], _ = _unit(hole[i + 1, k] - hole[i, k])
            Ld[i, k] = dot(u[i, k], hole_v[i + 1, k] - hole_v[i, k])
    # wrap angles at disks 1..7 (Eq. 4.43) and pull-in saturation from Eq. 4.21
    psi = np.empty((nd - 1, K))
    sigma = np.empty((nd - 1, K))
    for k in range(K):
        d_dot = 0.0
        for i in range(nd - 2, -1, -1):   # disk i+1
            d_dot += Ld[i + 1, k]
            c = cross(u[i, k], u[i + 1, k])
            psi[i, k] = atan2(sqrt(dot(c, c)), dot(u[i, k], u[i + 1, k]))
            sigma[i, k] = saturation(-d_dot / d_sat) if isnan(sat_fixed) else sat_fixed
    T, history = cable_tensions(T_base, psi, sigma, mu, n_iter)
    F = np.zeros((nd + 1, 3))
    M = np.zeros((nd + 1, 3))
    for i in range(1, nd + 1):
        for k in range(K):
            Fk = -T[i - 1, k] * u[i - 1, k]          # Eq. 4.46
            if i < nd:
                Fk = Fk + T[i, k] * u[i, k]
            F[i] += Fk
            M[i] += cross(off[i, k], Fk)            # Eq. 4.47
    return F, M, T, history


@njit(cache=True)
def rod_loads(R, p, q, qd, L0, r_local, ends, T_base, mu, d_sat, n_iter, sat_fixed, rho):
    """Disk loads of the rods, contact magnitudes (K, 8), end forces (K,) and iterates.

    Rod k has contacts at disks 1..N_k-1 and its end force at N_k (Eqs. 4.48,
    4.52-4.53 and 4.59-4.60 read per rod: disk N_k takes rod k's end force,
    whichever segment it closes).  Contact iterates: (K, n_iter + 1, 8), row 0
    the frictionless estimate, column i-1 = disk i.
    """
    nd = p.shape[0] - 1
    K = r_local.shape[0]
    F = np.zeros((nd + 1, 3))
    M = np.zeros((nd + 1, 3))
    contacts = np.zeros((K, nd))
    T_end_all = np.zeros(K)
    # contact directions (Eq. 4.25): R_i [cos phi_i+1, sin phi_i+1, 0]
    fhat = np.zeros((nd, 3))
    for i in range(1, nd):
        b, g = q[2 * i], q[2 * i + 1]
        kk = sqrt(b * b + g * g)
        local = np.array([1.0, 0.0, 0.0]) if kk == 0.0 else np.array([b / kk, g / kk, 0.0])
        fhat[i] = R[i] @ local
    history = np.zeros((K, n_iter + 1, nd))
    for k in range(K):
        N = ends[k]
        m = N - 1
        base_hole = r_local[k]
        off = np.empty((N + 1, 3))
        rel = np.empty((N + 1, 3))
        for i in range(N + 1):
            off[i] = R[i] @ r_local[k]
            rel[i] = p[i] + off[i] - base_hole           # Eq. 4.26
        A = np.empty((6, m))
        G = np.empty((6, m))
        for j in range(m):
            i = j + 1
            A[:3, j] = fhat[i]
            A[3:, j] = cross(rel[i], fhat[i])
            G[:3, j] = R[i][:, 2]
            G[3:, j] = cross(rel[i], R[i][:, 2])
        zN = R[N][:, 2].copy()
        base = np.zeros(6)
        base[2] = 1.0
        end = np.empty(6)
        end[:3] = zN
        end[3:] = cross(rel[N], zN)
        # sliding (Eqs. 4.27-4.28): L_ik = L_0 (1 - k_i delta_ik) is linear in beta, gamma
        sigma = np.empty(m)
        d_dot = 0.0
        for i in range(N - 1, 0, -1):
            lo = 2 * i                                  # subsegment i+1
            d_dot += -L0 * (r_local[k, 0] * qd[lo] + r_local[k, 1] * qd[lo + 1])
            sigma[i - 1] = saturation(-d_dot / d_sat) if isnan(sat_fixed) else sat_fixed
        # regularized least squares of Eq. 4.51: (A^T A + rho^2 E) c = -A^T rhs
        N_reg = A.T @ A + rho * rho * np.eye(m)
        c, f, T_end = rod_contacts(np.linalg.solve(N_reg, A.T), base, end, G, T_base[k], sigma,
                                   mu, n_iter, history[k])
        for j in range(m):
            i = j + 1
            Fi = c[j] * fhat[i] + f[j] * R[i][:, 2]      # Eq. 4.59
            F[i] += Fi
            M[i] += cross(off[i], Fi)                    # Eq. 4.60
            contacts[k, i - 1] = c[j]
        Fe = -T_end * zN                                 # Eq. 4.48
        F[N] += Fe
        M[N] += cross(off[N], Fe)
        T_end_all[k] = T_end
    return F, M, contacts, T_end_all, history
