"""The single-call fast path: a compiled entry point restricted to one signature.

A single call of a small kernel costs mostly Python overhead: argument checks and numba's
per-argument dispatch.  A lean entry takes the model as one array (``CompiledModel.array``)
and is allowed exactly one signature -- the read-only model, then C-contiguous writable
float64 arrays, then flags.  Two ways in:

``call``, the dispatcher: numba checks the types in C and raises TypeError for anything else
(other dtypes, strided or read-only arrays, batches); it explains a refused call at length
(~80 us), so it serves callers that expect the right types (:func:`nedyn.prepare`).

``entry``, the compiled overload's own entry point (``Dispatcher.get_overload``): no type
resolution, but its unboxing of an array checks no more than the item size, so the caller must
have checked the rest -- exact ``numpy.ndarray`` (not a subclass such as a masked array, whose
mask would be lost), float64, strides ``(8,)``::

    if type(q) is np.ndarray and q.dtype is F64 and q.strides == (8,) ...:
        status = TAU.entry(model, q, qd, qdd, tau)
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

    ``call`` is the dispatcher and ``entry`` its compiled overload once the signature is compiled
    (or loaded from the disk cache) on the first call of either; importing compiles nothing.
    """

    def __init__(self, kernel: Any, ndims: Sequence[int], flags: Sequence[str] = ()) -> None:
        self.kernel = kernel
        self.ndims = tuple(ndims)
        self.flags = tuple(flags)
        self.call: Any = self._first_call
        self.entry: Any = self._first_entry

    def compiled(self) -> Any:
        """The dispatcher, its signature compiled (or loaded) now if it is not yet: ``call`` from then on."""
        if self.call == self._first_call:
            self._compile()
        return self.kernel

    def _first_call(self, *args: Any) -> Any:
        self._compile()
        return self.kernel(*args)

    def _first_entry(self, *args: Any) -> Any:
        self._compile()
        return self.entry(*args)

    def _compile(self) -> None:
        import numba

        from nedyn.kernels.cache import recovering
        from nedyn.kernels.notice import compiling

        model = numba.types.Array(numba.float64, 2, "C", readonly=True)
        arrays = tuple(numba.types.Array(numba.float64, ndim, "C") for ndim in self.ndims)
        flags = tuple(getattr(numba.types, name) for name in self.flags)
        signature = (model,) + arrays + flags
        with compiling():
            recovering(lambda: self.kernel.compile(signature))
        self.kernel.disable_compile()
        self.call = self.kernel
        self.entry = self.kernel.get_overload(signature)
