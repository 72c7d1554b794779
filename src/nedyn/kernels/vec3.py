"""Allocation-free 3-vector and 3x3 helpers for the numba kernels.

Each writes into an output array the caller owns (a row of a scratch array), so the
per-body loops allocate nothing.  ``out`` may not alias an input unless stated.
"""

from numba import njit

# Fast-math without no-NaN/no-Inf (see kernels.rne.FASTMATH).
_opts = dict(cache=True, nogil=True, inline="always", fastmath={"contract", "reassoc", "nsz", "arcp", "afn"})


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


# --- value-style helpers: 3-vectors as tuples, 3x3 matrices as tuples of rows -------------------
# Tuples live in registers: no array views, so no reference counting in the per-body loops.

@njit(**_opts)
def load(arr, k):
    """Row k of an (m, 3) array as a tuple."""
    return (arr[k, 0], arr[k, 1], arr[k, 2])


@njit(**_opts)
def store(arr, k, v):
    """Row k of an (m, 3) array = v."""
    arr[k, 0] = v[0]
    arr[k, 1] = v[1]
    arr[k, 2] = v[2]


@njit(**_opts)
def load_mat(arr, k):
    """arr[k] of an (m, 3, 3) array as a tuple of rows."""
    return ((arr[k, 0, 0], arr[k, 0, 1], arr[k, 0, 2]),
            (arr[k, 1, 0], arr[k, 1, 1], arr[k, 1, 2]),
            (arr[k, 2, 0], arr[k, 2, 1], arr[k, 2, 2]))


@njit(**_opts)
def store_mat(arr, k, m):
    for r in range(3):
        for c in range(3):
            arr[k, r, c] = m[r][c]


@njit(**_opts)
def vadd(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(**_opts)
def vsub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(**_opts)
def vscale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@njit(**_opts)
def vcross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(**_opts)
def vdot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(**_opts)
def mv(m, v):
    """m v."""
    return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])


@njit(**_opts)
def mtv(m, v):
    """m^T v."""
    return (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])


@njit(**_opts)
def mm(a, b):
    """a b."""
    return ((a[0][0] * b[0][0] + a[0][1] * b[1][0] + a[0][2] * b[2][0],
             a[0][0] * b[0][1] + a[0][1] * b[1][1] + a[0][2] * b[2][1],
             a[0][0] * b[0][2] + a[0][1] * b[1][2] + a[0][2] * b[2][2]),
            (a[1][0] * b[0][0] + a[1][1] * b[1][0] + a[1][2] * b[2][0],
             a[1][0] * b[0][1] + a[1][1] * b[1][1] + a[1][2] * b[2][1],
             a[1][0] * b[0][2] + a[1][1] * b[1][2] + a[1][2] * b[2][2]),
            (a[2][0] * b[0][0] + a[2][1] * b[1][0] + a[2][2] * b[2][0],
             a[2][0] * b[0][1] + a[2][1] * b[1][1] + a[2][2] * b[2][1],
             a[2][0] * b[0][2] + a[2][1] * b[1][2] + a[2][2] * b[2][2]))


@njit(**_opts)
def mt(a):
    """a^T."""
    return ((a[0][0], a[1][0], a[2][0]), (a[0][1], a[1][1], a[2][1]), (a[0][2], a[1][2], a[2][2]))
