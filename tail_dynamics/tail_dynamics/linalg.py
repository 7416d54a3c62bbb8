"""Small dense Cholesky factor/solve for the models' numba kernels (no LAPACK call overhead).

Used by the USRT (Eq. 6.41) and continuum (Eqs. 4.1-4.4, 4.49-4.58) kernels.
fastmath lets the inner products vectorize; these loops hold no NaN/inf logic.
"""
from __future__ import annotations

import numpy as np

from ._jit import jit


@jit(fastmath=True)
def cholesky(M):
    """Lower factor L of a symmetric positive definite M = L L^T."""
    n = M.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        L[j, j] = np.sqrt(s)
        inv = 1.0 / L[j, j]
        for i in range(j + 1, n):
            t = M[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t * inv
    return L


@jit(fastmath=True)
def cho_solve(L, b):
    """x with L L^T x = b."""
    n = L.shape[0]
    y = np.empty(n)
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= L[i, k] * y[k]
        y[i] = t / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        t = y[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]
    return x


@jit(fastmath=True)
def solve_spd(M, b):
    """x with M x = b for a symmetric positive definite M."""
    return cho_solve(cholesky(M), b)
