"""What a generated batch kernel does around its program: samples in and out of the lane rows.

A generated block function (:mod:`nedyn.unrolled.generated`) runs its chunk ``BLOCK_SAMPLES`` samples at a
time through one scratch array ``x`` laid out by :mod:`nedyn.unrolled.layout`: :func:`gather` copies
the states into their rows (a short last block repeats sample ``stop - 1``), the program runs,
:func:`lane_status` finds the first failing sample, and :func:`scatter` (or, for the workspace
envelope, :func:`reduce_worst`) takes the results out.  These are the same for every robot, so they
are compiled once, in nedyn's own cache.
"""

from numba import njit

from nedyn.kernels.common import HELPER, OK
from nedyn.kernels.worst_loads import enter_best, enters

# Samples per block of the generated batch kernels (four AVX2 vectors of doubles per row; the generic
# eight-lane kernel's width is rne_lanes.LANES).  Defined here, in the module whose compiled
# helpers use it, so that numba's cache (keyed by this file) cannot keep a helper built for another value.
BLOCK_SAMPLES = 16


@njit(**HELPER)
def gather(x, states, row, first, stop):
    """Rows row..row+n-1 of ``x`` = ``states[first..first+BLOCK_SAMPLES-1, :]`` (the last sample repeated past stop)."""
    for i in range(states.shape[1]):
        base = (row + i) * BLOCK_SAMPLES
        for lane in range(BLOCK_SAMPLES):
            x[base + lane] = states[min(first + lane, stop - 1), i]


@njit(**HELPER)
def scatter(x, out, row, first, stop):
    """``out[first + lane, j]`` = row ``row + j`` of ``x``, for the lanes before stop (``out`` (N, m))."""
    for lane in range(min(BLOCK_SAMPLES, stop - first)):
        for j in range(out.shape[1]):
            out[first + lane, j] = x[(row + j) * BLOCK_SAMPLES + lane]


@njit(**HELPER)
def lane_status(x, row, first, stop):
    """(status, sample) of the first lane before stop whose status (row ``row``) is not OK, else (OK, 0)."""
    for lane in range(min(BLOCK_SAMPLES, stop - first)):
        code = x[row * BLOCK_SAMPLES + lane]
        if code != 0.0:
            return int(code), first + lane
    return OK, 0


@njit(**HELPER)
def reduce_worst(x, row, best, where, first, stop):
    """best (Q, n, K) and where (Q, n, K), each list descending, updated with the lanes' values, ``x`` rows
    row + Q i + k (joint i, quantity k), by the rule the generic block keeps them by
    (:func:`nedyn.kernels.worst_loads.enters`, :func:`~nedyn.kernels.worst_loads.enter_best`)."""
    quantities, n, last = best.shape[0], best.shape[1], best.shape[2] - 1
    for lane in range(min(BLOCK_SAMPLES, stop - first)):
        for i in range(n):
            for k in range(quantities):
                v = x[(row + quantities * i + k) * BLOCK_SAMPLES + lane]
                if enters(v, best[k, i, last]):
                    enter_best(best, where, k, i, v, first + lane)
