"""Allocation-free 3-vector and 3x3 helpers for the numba kernels.

Each writes into an output array the caller owns (a row of a scratch array), so the
per-body loops allocate nothing.  ``out`` may not alias an input unless stated.
"""

from numba import njit

_opts = dict(cache=True, nogil=True, inline="always")


@njit(**_opts)
def cross(a, b, out):
    """out = a x b."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(**_opts)
def add_cross(a, b, out):
    """out += a x b (out may not alias a or b)."""
    out[0] += a[1] * b[2] - a[2] * b[1]
    out[1] += a[2] * b[0] - a[0] * b[2]
    out[2] += a[0] * b[1] - a[1] * b[0]


@njit(**_opts)
def matvec(m, v, out):
    """out = m v for a 3x3 ``m``."""
    for r in range(3):
        out[r] = m[r, 0] * v[0] + m[r, 1] * v[1] + m[r, 2] * v[2]


@njit(**_opts)
def add_matvec(m, v, out):
    """out += m v."""
    for r in range(3):
        out[r] += m[r, 0] * v[0] + m[r, 1] * v[1] + m[r, 2] * v[2]


@njit(**_opts)
def add_mat_t_vec(m, v, out):
    """out += m^T v."""
    for r in range(3):
        out[r] += m[0, r] * v[0] + m[1, r] * v[1] + m[2, r] * v[2]


@njit(**_opts)
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(**_opts)
def matmul(a, b, out):
    """out = a b for 3x3 matrices."""
    for r in range(3):
        for c in range(3):
            out[r, c] = a[r, 0] * b[0, c] + a[r, 1] * b[1, c] + a[r, 2] * b[2, c]


@njit(**_opts)
def axpy(alpha, x, out):
    """out += alpha x."""
    for r in range(3):
        out[r] += alpha * x[r]


@njit(**_opts)
def scaled(alpha, x, out):
    """out = alpha x."""
    for r in range(3):
        out[r] = alpha * x[r]


@njit(**_opts)
def add(x, y, out):
    """out = x + y (out may alias x or y)."""
    for r in range(3):
        out[r] = x[r] + y[r]
