"""Allocation-free 3-vector and 3x3 helpers for the numba kernels.

Vectors are tuples and 3x3 matrices tuples of rows: they live in registers, so the per-body
loops allocate nothing and create no array views (whose reference counting would cost as
much as the arithmetic).  ``load``/``store`` move them to and from scratch arrays.
"""

from numba import njit

# Fast-math without no-NaN/no-Inf (see kernels.rne.FASTMATH).
_opts = dict(cache=True, nogil=True, inline="always", fastmath={"contract", "reassoc", "nsz", "arcp", "afn"})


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
