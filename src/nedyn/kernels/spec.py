"""What a compiled computation takes and gives, declared once beside its numba entry points.

A kernel module declares a :class:`KernelSpec` under each pair of entry points; the dynamics
layer (:class:`nedyn.dynamics.batch.Kernel`) builds everything a public function needs from it:
the lean single-call signature, the output arrays, the batch call and the error messages.
Nothing about a kernel's arguments is written anywhere else.

Entry points
------------
``single(model, *states, *outputs, *flags) -> status`` runs one sample (optional);
``block(model, *states[, fext], *outputs, *flags[, fext_world], start, stop) -> (status, sample)``
runs samples ``start..stop-1`` of a batch (``fext`` and ``fext_world`` only for kernels that take
external wrenches).  ``states`` are ``(n,)`` per sample (``(count, n)`` in a block), outputs have
the per-sample shapes of ``outputs``.

The code generator (:mod:`nedyn.unrolled`) reads the same declaration: it traces ``single`` on
placeholders into a program named ``program``, whose outputs are ``output_names`` and whose
``checked`` values must come out finite, and writes entry points of the same signature.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class KernelSpec:
    """The arguments and results of one compiled computation.

    Attributes
    ----------
    single : numba dispatcher or None
        The single-sample entry (None: single samples take the batch path).
    block : numba dispatcher
        The batch entry, run in chunks by :mod:`nedyn.kernels.runner`.
    states : tuple of str
        Names of the per-joint inputs, in argument order (``("q", "qd", "qdd")``); error
        messages name them.
    outputs : tuple of tuple
        Per-sample shape of each output; an entry is an int, ``"n"`` (the number of joints), or a
        function of ``n`` and the flag values, in the flags' order, that returns an int
        (``lambda n, friction: (12 if friction else 10) * n``).
    flags : tuple of (str, str)
        Trailing scalar arguments: (name, numba type name), e.g. ``("world", "boolean")``.
    overflow : str
        The message when a result comes out non-finite from finite inputs
        ("inverse dynamics overflowed to a non-finite torque").
    wrenches : bool
        The block takes external wrenches (``(count, n, 6)`` after the states, and a world-axes
        flag after the other flags).
    output_names : tuple of str
        The outputs' argument names, as in ``single``'s signature (``("tau", "loads")``).
    program : str
        The generated program's name (``"inverse_dynamics"``; empty: not generated).
    summary : str
        What the program computes, for the generated code's docstrings.
    checked : str
        The state or output whose entries the generated code checks for finiteness (the results,
        or the inputs when a result does not depend on all of them).
    """

    single: Any
    block: Any
    states: tuple[str, ...]
    outputs: tuple[tuple[int | str | Callable[..., int], ...], ...]
    flags: tuple[tuple[str, str], ...] = ()
    overflow: str = "the result overflowed"
    wrenches: bool = False
    output_names: tuple[str, ...] = ()
    program: str = ""
    summary: str = ""
    checked: str = ""

    def shapes(self, n: int, flags: tuple[Any, ...] = ()) -> tuple[tuple[int, ...], ...]:
        """The per-sample shape of each output for ``n`` joints and these flag values (:attr:`outputs` read)."""
        return tuple(tuple(_dimension(entry, n, flags) for entry in shape) for shape in self.outputs)

    @property
    def ranks(self) -> tuple[int, ...]:
        """Dimensions of the single entry's array arguments after the model: states, then outputs."""
        return (1,) * len(self.states) + tuple(len(shape) for shape in self.outputs)

    @property
    def flag_names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.flags)

    @property
    def entry(self) -> str:
        """The entry points' common stem: ``tau`` of ``tau_single``."""
        return str(getattr(self.single, "py_func", self.single).__name__).removesuffix("_single")


def _dimension(entry: int | str | Callable[..., int], n: int, flags: tuple[Any, ...]) -> int:
    """One entry of an output's shape (:attr:`KernelSpec.outputs`) for ``n`` joints and these flag values."""
    if isinstance(entry, str):
        if entry != "n":
            raise ValueError(f"a kernel's output dimension is an int, 'n' or a function, got {entry!r}")
        return n
    return entry(n, *flags) if callable(entry) else entry
