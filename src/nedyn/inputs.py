"""Checking and broadcasting of user arrays before they reach compiled code.

The batch rule everywhere: per-joint arrays are ``(n,)`` or ``(..., n)``; their leading
shapes broadcast against each other; results have the broadcast leading shape.
Finiteness is checked inside the kernels (a status code comes back) because a numpy
``isfinite`` call per argument costs about as much as a whole inverse dynamics.
"""

from __future__ import annotations

import numpy as np

_F64 = np.dtype(np.float64)


def fast_vector(x, n):
    """Return ``x`` itself when it is already a C-contiguous float64 ``(n,)`` array, else None."""
    if type(x) is np.ndarray and x.dtype is _F64 and x.ndim == 1 and x.shape[0] == n and x.flags.c_contiguous:
        return x
    return None


def as_joint_array(x, name, n):
    """``x`` as a float64 array whose last axis has length ``n``; ValueError naming ``name`` otherwise."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected an array of numbers with shape (..., {n}), got {type(x).__name__}") from exc
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise ValueError(f"{name}: expected shape (..., {n}) for a robot with {n} joints, got {arr.shape}")
    return arr


def broadcast_batch(arrays, names, trailing):
    """Broadcast the leading shapes of ``arrays``; return the batch shape and C-contiguous (N, *trailing_k) views.

    ``trailing[k]`` is the per-sample shape of array k (``(n,)`` for states, ``(n, 6)`` for wrenches).
    """
    if all(a.ndim == len(t) for a, t in zip(arrays, trailing)):   # one sample: no broadcasting to do
        return (), [np.ascontiguousarray(a)[None] for a in arrays]
    leads = [a.shape[: a.ndim - len(t)] for a, t in zip(arrays, trailing)]
    try:
        batch = np.broadcast_shapes(*leads)
    except ValueError:
        desc = ", ".join(f"{nm} {a.shape}" for nm, a in zip(names, arrays))
        raise ValueError(f"batch shapes do not broadcast: {desc}") from None
    count = int(np.prod(batch, dtype=np.int64))
    flat = [np.ascontiguousarray(np.broadcast_to(a, batch + tuple(t)).reshape((count,) + tuple(t)))
            for a, t in zip(arrays, trailing)]
    return batch, flat


def raise_nonfinite(status, names, sample=None, batch=None):
    """Turn a kernel status code (1-based index into ``names``) into a ValueError."""
    name = names[status - 1]
    where = ""
    if batch:
        where = f" (first at batch index {tuple(int(i) for i in np.unravel_index(sample, batch))})"
    raise ValueError(f"{name} contains NaN or infinite values{where}")


def states_and_wrenches(states, names, n, f_ext):
    """Check per-joint ``states`` (each ``(..., n)``) and an optional ``f_ext`` ``(..., n, 6)``; broadcast them.

    ``names`` names the states then ``f_ext``.  Returns ``(batch, flat, fext)``: the batch
    shape, the states as C-contiguous ``(count, n)`` arrays, and ``fext`` as ``(count, n, 6)``
    (``(0, n, 6)`` without wrenches).
    """
    arrays = [as_joint_array(x, nm, n) for x, nm in zip(states, names)]
    trailing = [(n,)] * len(arrays)
    if f_ext is not None:
        fe = np.asarray(f_ext, dtype=float)
        if fe.ndim < 2 or fe.shape[-2:] != (n, 6):
            raise ValueError(f"f_ext: expected shape (..., {n}, 6) (one wrench [force, moment] per body), got {fe.shape}")
        arrays.append(fe)
        trailing.append((n, 6))
    batch, flat = broadcast_batch(arrays, names, trailing)
    fext = flat.pop() if f_ext is not None else np.zeros((0, n, 6))
    return batch, flat, fext


def raise_bad_result(names, flat, sample, batch, what):
    """A kernel's result came out non-finite at ``sample``: name the non-finite input, or report overflow.

    ``flat`` holds the inputs in the order of ``names`` (each with samples along axis 0);
    ``what`` names the result for the overflow message, e.g. "inverse dynamics ... torque".
    """
    for index, arr in enumerate(flat):
        if not np.all(np.isfinite(arr[sample])):
            raise_nonfinite(index + 1, names, sample, batch)
    where = f" at batch index {tuple(int(i) for i in np.unravel_index(sample, batch))}" if batch else ""
    raise ValueError(f"{what}{where}: inputs too large for double precision")
