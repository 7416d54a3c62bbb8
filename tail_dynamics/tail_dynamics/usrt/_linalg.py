"""3-vector algebra for the compiled kernels, on tuples.

Heap-allocating a numpy 3-vector inside a kernel costs about as much as the
arithmetic of a whole joint, and numba maps ``@`` to BLAS calls with large
per-call overhead, so the kernels do their vector algebra on ``(x, y, z)``
tuples, which compile to registers.  ``v3`` reads a row of an array, ``put``
writes one.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def v3(a):
    """The first three entries of an array (e.g. a row) as a tuple."""
    return (a[0], a[1], a[2])


@njit(cache=True)
def put(out, i, v):
    """out[i, :3] = v."""
    out[i, 0] = v[0]
    out[i, 1] = v[1]
    out[i, 2] = v[2]


@njit(cache=True)
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def scl(s, a):
    """s a."""
    return (s * a[0], s * a[1], s * a[2])


@njit(cache=True)
def axpy(s, a, b):
    """s a + b."""
    return (s * a[0] + b[0], s * a[1] + b[1], s * a[2] + b[2])


@njit(cache=True)
def cross(a, b):
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def dot(a, b):
    """a . b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def norm(a):
    return (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) ** 0.5


@njit(cache=True)
def mv(R, v):
    """R v for a 3x3 array R."""
    return (R[0, 0] * v[0] + R[0, 1] * v[1] + R[0, 2] * v[2],
            R[1, 0] * v[0] + R[1, 1] * v[1] + R[1, 2] * v[2],
            R[2, 0] * v[0] + R[2, 1] * v[1] + R[2, 2] * v[2])


@njit(cache=True)
def mtv(R, v):
    """R^T v for a 3x3 array R."""
    return (R[0, 0] * v[0] + R[1, 0] * v[1] + R[2, 0] * v[2],
            R[0, 1] * v[0] + R[1, 1] * v[1] + R[2, 1] * v[2],
            R[0, 2] * v[0] + R[1, 2] * v[1] + R[2, 2] * v[2])


@njit(cache=True)
def matvec(A, x):
    """A x for a general 2-D array A."""
    n, m = A.shape
    y = np.zeros(n)
    for r in range(n):
        s = 0.0
        for c in range(m):
            s += A[r, c] * x[c]
        y[r] = s
    return y
