"""The numba decorator of the continuum and shared linear-algebra kernels: cached, numpy error model
(no Python-style zero-division checks inside the per-step arithmetic)."""
from functools import partial

from numba import njit

jit = partial(njit, cache=True, error_model="numpy")
