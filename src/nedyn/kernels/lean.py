"""The single-call fast path: a compiled entry point restricted to one signature.

A single call of a small kernel costs mostly Python overhead: argument checks and numba's
per-argument dispatch.  A lean entry takes the model as one array (``CompiledModel.array``)
and is allowed exactly one signature -- the read-only model, then C-contiguous writable
float64 arrays, then flags -- so the dispatcher's own type check (in C) replaces the Python
checks.  Anything else (other dtypes, strided or read-only arrays, batches) raises TypeError,
and the caller converts its arguments (:func:`nedyn.dynamics.inputs.single_vectors`) or takes the
batch path.  numba explains a refused call at length (~80 us), so callers check in Python what
is cheap to check first -- exact ``numpy.ndarray`` arguments (the dispatcher would also accept an
ndarray subclass, such as a masked array whose mask would be lost), float64, one dimension::

    if type(q) is np.ndarray and q.dtype is F64 and q.ndim == 1:
        try:
            status = TAU.call(model, q, qd, qdd, tau)
        except TypeError:
            status = None        # strided or read-only
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


class Lean:
    """A numba entry point compiled for exactly one signature, on its first call.

    Parameters
    ----------
    kernel : numba dispatcher
        Takes ``(model, *arrays, *flags)`` and returns a status code.
    ndims : tuple of int
        Dimensions of the float64 arrays after ``model``.
    flags : tuple of str
        numba type names of trailing scalar arguments (``"boolean"``).

    ``call`` is the kernel itself once its signature is compiled (or loaded from the disk
    cache) on the first call; importing compiles nothing.
    """

    def __init__(self, kernel: Any, ndims: Sequence[int], flags: Sequence[str] = ()) -> None:
        self.kernel = kernel
        self.ndims = tuple(ndims)
        self.flags = tuple(flags)
        self.call: Any = self._first_call

    def compiled(self) -> Any:
        """The dispatcher, its signature compiled (or loaded) now if it is not yet: ``call`` from then on."""
        if self.call == self._first_call:
            self._compile()
        return self.kernel

    def _first_call(self, *args: Any) -> Any:
        self._compile()
        return self.kernel(*args)

    def _compile(self) -> None:
        import numba

        from nedyn.kernels.cache import recovering
        from nedyn.kernels.notice import compiling

        model = numba.types.Array(numba.float64, 2, "C", readonly=True)
        arrays = tuple(numba.types.Array(numba.float64, ndim, "C") for ndim in self.ndims)
        flags = tuple(getattr(numba.types, name) for name in self.flags)
        with compiling():
            recovering(lambda: self.kernel.compile((model,) + arrays + flags))
        self.kernel.disable_compile()
        self.call = self.kernel
