"""Checking and broadcasting of user arrays before they reach compiled code.

The batch rule everywhere: per-joint arrays are ``(n,)`` or ``(..., n)``; their leading
shapes broadcast against each other; results have the broadcast leading shape.  What is not
an array of real numbers -- complex, boolean, text, object or masked arrays -- is refused by
name before anything is computed (numpy would drop an imaginary part or a mask with at most
a warning), and a broadcast that would need more memory than the machine has is refused up
front instead of dying in ``MemoryError``.  Finiteness is checked inside the kernels (a
status comes back), because a numpy ``isfinite`` per argument costs as much as a whole
inverse dynamics.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from typing import NoReturn

import numpy as np
from numpy.typing import ArrayLike, NDArray

_F64 = np.dtype(np.float64)
MAX_DIMS = 32       # numpy broadcasts and iterates over at most 32 dimensions (a RuntimeError beyond)
_KINDS = {"b": "booleans", "c": "complex numbers", "O": "Python objects", "U": "text", "S": "bytes",
          "M": "dates", "m": "time differences", "V": "records"}


def _memory_bytes() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):      # not POSIX
        return 1 << 34


MEMORY_BYTES = _memory_bytes()


def real_array(x: ArrayLike, name: str) -> NDArray[np.float64]:
    """``x`` as a float64 ndarray (no copy when it already is one); ValueError naming ``name`` for
    anything that is not real numbers: complex, boolean, text, object or masked arrays, ragged lists."""
    if type(x) is not np.ndarray:
        if isinstance(x, np.ndarray) and isinstance(x, np.ma.MaskedArray):
            raise ValueError(f"{name}: masked arrays are not accepted (the mask would be lost); "
                             "fill or drop the masked entries first")
        try:
            x = np.asarray(x)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name}: expected an array of numbers, got {type(x).__name__} ({exc})") from None
    kind = x.dtype.kind
    if kind not in "fiu":
        raise ValueError(f"{name}: expected real numbers, got an array of {_KINDS.get(kind, x.dtype.name)}")
    return x if x.dtype is _F64 else x.astype(np.float64)


def as_joint_array(x: ArrayLike, name: str, n: int) -> NDArray[np.float64]:
    """``x`` as a float64 array whose last axis has length ``n``; ValueError naming ``name`` otherwise."""
    arr = real_array(x, name)
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise ValueError(f"{name}: expected shape (..., {n}) for a robot with {n} joints, got {arr.shape}")
    check_dims(arr, name)
    return arr


def check_dims(arr: np.ndarray, name: str) -> None:
    """ValueError naming ``name`` when ``arr`` has more dimensions than numpy can broadcast (32)."""
    if arr.ndim > MAX_DIMS:
        raise ValueError(f"{name}: has {arr.ndim} dimensions; at most {MAX_DIMS} (numpy's limit for "
                         "broadcasting), the batch dimensions included")


def single_vectors(states: Iterable[tuple[ArrayLike, str]],
                   n: int) -> tuple[list[NDArray[np.float64]], tuple[int, ...]] | None:
    """The states as C-contiguous float64 ``(n,)`` vectors when every one is a single sample
    (``(n,)`` or ``(1, n)``): ``(vectors, batch)`` with ``batch`` () or (1,); None otherwise.

    The small-call path: lists, tuples, integers, float32, strided or Fortran arrays and
    ``(1, n)`` batches cost a conversion of each argument, not the general broadcast (written
    for speed: a few hundred nanoseconds an argument)."""
    vectors: list[NDArray[np.float64]] = []
    batch: tuple[int, ...] = ()
    for x, name in states:
        kind = type(x)
        fresh = kind is list or kind is tuple         # a new array: contiguous and writable
        try:
            arr = np.asarray(x) if fresh else real_array(x, name)
        except ValueError:                          # ragged lists: the full check names them
            arr = real_array(x, name)
        if arr.dtype is not _F64:
            arr = real_array(arr, name)
            fresh = fresh or arr is not x
        if arr.ndim == 2 and arr.shape[0] == 1:
            arr, batch = arr[0], (1,)
        elif arr.ndim != 1:
            return None
        if arr.shape[0] != n:
            return None
        if not fresh:
            flags = arr.flags
            if not (flags.c_contiguous and flags.writeable):
                arr = np.array(arr)
        vectors.append(arr)
    return vectors, batch


def broadcast_batch(arrays: Sequence[np.ndarray], names: Sequence[str], trailing: Sequence[tuple[int, ...]],
                    out_size: int = 0) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """Broadcast the leading shapes of ``arrays``; return the batch shape and C-contiguous (N, *trailing_k) views.

    ``trailing[k]`` is the per-sample shape of array k (``(n,)`` for states, ``(n, 6)`` for wrenches);
    ``out_size`` the number of floats the caller will write per sample (for the memory check).
    """
    if all(a.ndim == len(t) for a, t in zip(arrays, trailing, strict=True)):   # one sample: no broadcasting to do
        return (), [_read_only(np.ascontiguousarray(a)[None]) for a in arrays]
    leads = [a.shape[: a.ndim - len(t)] for a, t in zip(arrays, trailing, strict=True)]
    try:
        batch = np.broadcast_shapes(*leads)
    except ValueError:
        desc = ", ".join(f"{nm} {a.shape}" for nm, a in zip(names, arrays, strict=False))  # names may end in f_ext
        raise ValueError(f"batch shapes do not broadcast: {desc}") from None
    count = math.prod(batch)
    need = 8 * count * (sum(math.prod(t) for t in trailing) + out_size)
    if need > MEMORY_BYTES:
        desc = ", ".join(f"{nm} {a.shape}" for nm, a in zip(names, arrays, strict=False))  # names may end in f_ext
        raise ValueError(f"batch shapes {desc} broadcast to {batch} = {count:,} samples: about "
                         f"{need / 2**30:,.0f} GiB of arrays, more than this machine's "
                         f"{MEMORY_BYTES / 2**30:,.0f} GiB; split the batch")
    flat = [_read_only(np.ascontiguousarray(np.broadcast_to(a, batch + tuple(t)).reshape((count,) + tuple(t))))
            for a, t in zip(arrays, trailing, strict=True)]
    return batch, flat


def _read_only(arr: np.ndarray) -> np.ndarray:
    """A read-only view of ``arr``.  The batch inputs always reach the compiled blocks read-only (a broadcast
    is; a copy or a single sample would not be): numba compiles a function once per signature, and a
    writable and a read-only array are two signatures, so mixing them compiled each block twice (3-7 s)."""
    view = arr.view()
    view.flags.writeable = False
    return view


def states_and_wrenches(states: Sequence[ArrayLike], names: Sequence[str], n: int, f_ext: ArrayLike | None,
                        out_size: int = 0) -> tuple[tuple[int, ...], list[np.ndarray], np.ndarray]:
    """Check per-joint ``states`` (each ``(..., n)``) and an optional ``f_ext`` ``(..., n, 6)``; broadcast them.

    ``names`` names the states then ``f_ext``.  Returns ``(batch, flat, fext)``: the batch
    shape, the states as C-contiguous ``(count, n)`` arrays, and ``fext`` as ``(count, n, 6)``
    (``(0, n, 6)`` without wrenches).
    """
    arrays = [as_joint_array(x, nm, n) for x, nm in zip(states, names, strict=False)]   # names end in f_ext
    trailing: list[tuple[int, ...]] = [(n,)] * len(arrays)
    if f_ext is not None:
        fe = real_array(f_ext, "f_ext")
        if fe.ndim < 2 or fe.shape[-2:] != (n, 6):
            raise ValueError(f"f_ext: expected shape (..., {n}, 6) (one wrench [force, moment] per body), "
                             f"got {fe.shape}")
        check_dims(fe, "f_ext")
        arrays.append(fe)
        trailing.append((n, 6))
    batch, flat = broadcast_batch(arrays, names, trailing, out_size)
    fext = flat.pop() if f_ext is not None else _read_only(np.zeros((0, n, 6)))
    return batch, flat, fext


def where(sample: int, batch: tuple[int, ...]) -> str:
    """`` at batch index (i, j)`` for a flat sample index, or nothing for a single call."""
    if not batch:
        return ""
    return f" at batch index {tuple(int(i) for i in np.unravel_index(sample, batch))}"


def raise_bad_result(names: Sequence[str], flat: Sequence[np.ndarray], sample: int, batch: tuple[int, ...],
                     what: str) -> NoReturn:
    """A kernel's result came out non-finite at ``sample``: name the non-finite input, or report overflow.

    ``flat`` holds the inputs in the order of ``names`` (each with samples along axis 0);
    ``what`` names the result for the overflow message, e.g. "inverse dynamics ... torque".
    """
    for name, arr in zip(names, flat, strict=False):    # names end in f_ext, flat only with wrenches
        if arr.shape[0] and not np.all(np.isfinite(arr[sample])):
            first = f" (first{where(sample, batch)})" if batch else ""
            raise ValueError(f"{name} contains NaN or infinite values{first}")
    raise ValueError(f"{what}{where(sample, batch)}: inputs too large for double precision")
