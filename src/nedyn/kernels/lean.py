"""Lean single-sample entry points: one compiled signature each, type-checked by numba's dispatcher.

A single call of a small kernel costs mostly Python overhead: argument checks and numba's
per-argument dispatch.  A lean kernel takes the model as one packed array
(``CompiledModel.packed``) and is allowed exactly one signature -- the read-only packed model,
then C-contiguous writable float64 arrays -- so the dispatcher's own type check (in C)
replaces the Python checks.  Anything else (lists, other dtypes, strided or read-only arrays,
batches) raises TypeError and takes the caller's full path, which converts and checks in Python::

    try:
        status = RNE_TAU.call(packed, q, qd, qdd, tau)
    except TypeError:
        status = None        # not a plain float64 vector: the full path
"""


from .status import BAD_SHAPE, OK


class Lean:
    """A numba kernel restricted to one signature.

    Parameters
    ----------
    kernel : numba dispatcher
        Takes ``(packed, *arrays)``.
    ndims : tuple of int
        Dimensions of the float64 arrays after ``packed``.

    ``call`` is the kernel itself once its signature is compiled (or loaded from the disk
    cache) on the first call; importing compiles nothing.
    """

    def __init__(self, kernel, ndims):
        self.kernel = kernel
        self.ndims = tuple(ndims)
        self.call = self._first_call

    def run(self, on_error, packed, *arrays):
        """True when the kernel produced its result in ``arrays``; False when the caller must take its
        full path (arguments that are not plain float64 arrays, or wrong lengths); a failure status
        (non-finite input, ...) goes to ``on_error(status)``, which raises.

        The hottest callers (inverse dynamics, the mass matrix) write this out inline, as a Python
        call costs a tenth of a microsecond there."""
        try:
            status = self.call(packed, *arrays)
        except TypeError:
            return False
        if status == OK:
            return True
        if status != BAD_SHAPE:
            on_error(status)
        return False

    def _first_call(self, *args):
        import numba

        model = numba.types.Array(numba.float64, 2, "C", readonly=True)
        kinds = tuple(numba.types.Array(numba.float64, ndim, "C") for ndim in self.ndims)
        self.kernel.compile((model,) + kinds)
        self.kernel.disable_compile()
        self.call = self.kernel
        return self.kernel(*args)
