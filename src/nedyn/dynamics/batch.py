"""How a public function runs a kernel: the single-call fast path, the small-call conversion, the
batch through the runner, and errors that name the offending input.

A :class:`Kernel` is built from the :class:`nedyn.kernels.spec.KernelSpec` that a kernel module
declares beside its entry points, and every numeric wrapper calls one:

1. plain float64 ``(n,)`` vectors go straight to the lean entry (:mod:`nedyn.kernels.lean`)
   through :attr:`Kernel.fast`, the hand-written function for the kernel's number of states
   (:func:`_single_path`, which checks what the entry relies on);
2. other single samples (lists, float32, strided arrays, ``(1, n)``) are converted once and
   sent there too (:meth:`Kernel.converted`);
3. anything else is checked, broadcast (``(..., n)`` leading shapes) and run in chunks by the
   batch runner (:meth:`Kernel.batched`, :mod:`nedyn.kernels.runner`).

A specialised robot (:func:`nedyn.specialize`) carries generated kernels (``robot.generated``):
the fast path then hands the call to the :class:`Kernel` of the generated spec that replaces this
one (:meth:`Kernel.specialised`), or runs the generic path where none does.  The wrappers do not
know which kind runs; on a generic robot the lookup is one attribute read.

Results: one output is returned as an array, several as a tuple of arrays.

A failure status becomes an exception: a non-finite result names the first non-finite input
(or reports overflow), a singular mass matrix is a :class:`nedyn.ModelError`.

A robot with mimic joints (:class:`nedyn.Mimic`) takes its own coordinates: the fast path fails
over (its ``compiled.lean`` is None) to :meth:`Kernel.call`, which maps them to the tree's joints
and contracts each joint-space axis of the results with the constraint's G
(:mod:`nedyn.dynamics.reduction`); the kernels run on the tree as for any robot.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, NoReturn

import numpy as np
from numpy.typing import ArrayLike

from nedyn.dynamics.inputs import raise_bad_result, single_vectors, states_and_wrenches, where
from nedyn.dynamics.reduction import reduced_outputs, tree_states
from nedyn.errors import ModelError
from nedyn.kernels.common import NONFINITE, OK, SINGULAR, STATUS_NAMES
from nedyn.kernels.lean import Lean
from nedyn.kernels.runner import run
from nedyn.kernels.spec import KernelSpec
from nedyn.model.robot import Robot

if TYPE_CHECKING:
    from nedyn.model.compiled import CompiledModel
    from nedyn.unrolled.generated import GeneratedKernels

_SLOTS = itertools.count()      # one number per Kernel: its key in a specialised robot's ``calls``
_FLAG_EXAMPLES = {"boolean": False, "int64": 0}     # a value of each flag type, to check the shapes once


def fail(status: int, names: Sequence[str], flat: Sequence[np.ndarray], sample: int, batch: tuple[int, ...],
         what: str) -> NoReturn:
    """Raise the exception for a kernel's failure ``status`` at flat index ``sample``.

    A non-finite input is named whatever the status (a NaN in q also makes the mass matrix
    look singular)."""
    if status == NONFINITE or any(arr.shape[0] and not np.all(np.isfinite(arr[sample])) for arr in flat):
        raise_bad_result(names, flat, sample, batch, what)
    if status == SINGULAR:
        raise ModelError(f"the mass matrix is singular{where(sample, batch)}: some joint moves no mass and no "
                         "armature (a chain ending in massless bodies?); give those bodies mass or the joints armature")
    raise RuntimeError(f"kernel status {status} ({STATUS_NAMES.get(status, 'unknown')})")  # pragma: no cover


class Kernel:
    """A compiled computation as the public functions call it, built from its :class:`KernelSpec`.

    Attributes
    ----------
    spec : nedyn.kernels.spec.KernelSpec
    names : tuple of str
        The per-joint states, then ``f_ext`` (error messages name them).
    single : nedyn.kernels.lean.Lean or None
        The lean single-sample entry.
    fast : callable
        ``fast(robot, *states, *flags)``: the outputs, by the lean entry when the states are plain
        float64 vectors, else by :meth:`converted`; for a specialised robot, by the generated
        kernel's own fast path (:func:`_single_path`).
    generic : callable
        The same without the specialised robot's lookup (``fast`` of a generated kernel is this).
    joint_axes : tuple of tuple of int
        Per output, the axes of one sample's result that run over joints (``tau``: (0,); M: (0, 1);
        a body's wrench: ()), contracted with G for a robot with mimic joints.
    constrained : callable or None
        ``constrained(robot, states, flags, f_ext, f_ext_world)``: the results for a robot with mimic
        joints where they are not such a contraction (forward dynamics solves the reduced system).
    """

    def __init__(self, spec: KernelSpec, joint_axes: tuple[tuple[int, ...], ...] = (),
                 constrained: Callable[..., Any] | None = None, dispatch: bool = True) -> None:
        self.spec = spec
        self.joint_axes = joint_axes
        self.constrained = constrained
        self.names = spec.states + ("f_ext",)
        self.slot = next(_SLOTS)
        flag_types = tuple(kind for _, kind in spec.flags)
        self.single = Lean(spec.single, spec.ranks, flag_types) if spec.single is not None else None
        self._shapes: dict[tuple[int, tuple[Any, ...]], tuple[tuple[int, ...], ...]] = {}   # (n, flags) -> shapes
        self.shapes(1, tuple(_FLAG_EXAMPLES[kind] for kind in flag_types))      # a bad declaration fails here
        self.generic: Callable[..., Any] = _single_path(self, False)
        self.fast: Callable[..., Any] = _single_path(self, True) if dispatch else self.generic

    def specialised(self, kernels: GeneratedKernels) -> Kernel:
        """The kernel that replaces this one in ``kernels`` (built from the generated spec on first use and
        kept in ``kernels.calls``), or this one when none does."""
        kernel = kernels.calls.get(self.slot)
        if kernel is None:
            spec = kernels.spec_for(self.spec)
            kernel = kernels.calls[self.slot] = self if spec is None else Kernel(spec, dispatch=False)
        return kernel

    def for_robot(self, robot: Robot) -> Kernel:
        """The kernel that runs for ``robot``: a specialised robot's generated one, or this one."""
        own = check_robot(robot).generated
        return self if own is None else self.specialised(own)

    def shapes(self, n: int, flags: tuple[Any, ...] = ()) -> tuple[tuple[int, ...], ...]:
        """The per-sample output shapes for ``n`` joints and these flag values."""
        key = (n, flags)
        shapes = self._shapes.get(key)
        if shapes is None:
            shapes = self._shapes[key] = self.spec.shapes(n, flags)
        return shapes

    def converted(self, robot: Robot, states: Sequence[ArrayLike], flags: Sequence[Any] = ()) -> Any:
        """What the lean entry did not take: single samples converted once and sent there, the rest batched."""
        compiled = compiled_model(robot)
        if compiled.reduction is not None:
            return self.call(robot, states, flags)
        model = compiled.array
        n = model.shape[0] - 1
        if self.single is not None:
            # strict=False: a strict zip costs 0.3 us here, and the wrappers pass exactly the spec's states
            vectors = single_vectors(zip(states, self.spec.states, strict=False), n)
            if vectors is not None:
                outs = [np.empty(shape) for shape in self.shapes(n, tuple(flags))]
                if self.single.call(model, *vectors[0], *outs, *flags) == OK:
                    if vectors[1]:
                        outs = [out.reshape((1,) + out.shape) for out in outs]
                    return outs[0] if len(outs) == 1 else tuple(outs)
                states = vectors[0]
        return self.batched(model, states, flags)

    def call(self, robot: Robot, states: Sequence[ArrayLike], flags: Sequence[Any] = (),
             f_ext: ArrayLike | None = None, f_ext_world: bool = False) -> Any:
        """:meth:`batched` for ``robot``: its coordinates mapped to the tree's joints first, and the
        joint axes of the results contracted with G, when it has mimic joints."""
        compiled = compiled_model(robot)
        reduction = compiled.reduction
        if reduction is None:
            return self.batched(compiled.array, states, flags, f_ext, f_ext_world)
        if self.constrained is not None:
            return self.constrained(robot, states, flags, f_ext, f_ext_world)
        tree = tree_states(reduction, states, self.spec.states)
        outs = self.batched(compiled.array, tree, flags, f_ext, f_ext_world)
        single = isinstance(outs, np.ndarray)
        n_tree = reduction.matrix.shape[0]
        shapes = self.shapes(n_tree, tuple(flags))
        outs = reduced_outputs(reduction, [outs] if single else list(outs), shapes, self.joint_axes)
        return outs[0] if single else tuple(outs)

    def batched(self, model: np.ndarray, states: Sequence[ArrayLike], flags: Sequence[Any] = (),
                f_ext: ArrayLike | None = None, f_ext_world: bool = False) -> Any:
        """The full path: check and broadcast ``states`` (and ``f_ext`` (..., n, 6) for a kernel that
        takes wrenches), run the block in chunks, shape the outputs."""
        n = model.shape[0] - 1
        shapes = self.shapes(n, tuple(flags))
        size = sum(math.prod(s) for s in shapes)
        batch, flat, fext = states_and_wrenches(states, self.names, n, f_ext, size)
        inputs = flat + [fext] if self.spec.wrenches else flat
        flags = tuple(flags) + (bool(f_ext_world),) if self.spec.wrenches else tuple(flags)
        count = flat[0].shape[0]
        outs = [np.empty((count, *s)) for s in shapes]
        if count:
            status, sample = run(self.spec.block, (model, *inputs, *outs, *flags), count)
            if status:
                fail(status, self.names, inputs, sample, batch, self.spec.overflow)
        outs = [out.reshape(batch + s) for out, s in zip(outs, shapes, strict=True)]
        return outs[0] if len(outs) == 1 else tuple(outs)


def check_robot(robot: Any) -> Robot:
    """``robot``; ValueError naming the argument when it is not a :class:`nedyn.Robot` (a name such as
    ``"2r"`` is pointed to :func:`nedyn.load_robot`)."""
    if not isinstance(robot, Robot):
        hint = f"; for a robot named in text, nedyn.load_robot({robot!r})" if isinstance(robot, str) else ""
        raise ValueError(f"robot: expected a nedyn.Robot, got {type(robot).__name__}{hint}")
    return robot


def compiled_model(robot: Robot) -> CompiledModel:
    """``robot.compiled``, after :func:`check_robot`."""
    return check_robot(robot).compiled


def _batch_path(kernel: Kernel, dispatch: bool) -> Callable[..., Any]:
    """The fast path of a kernel without a single-sample entry: every call batched (:meth:`Kernel.call`)."""
    count = len(kernel.spec.states)

    def batched(robot: Robot, *args: Any) -> Any:
        own = getattr(robot, "generated", None) if dispatch else None
        if own is not None:
            return kernel.specialised(own).generic(robot, *args)
        return kernel.call(robot, args[:count], args[count:])
    return batched


def _single_path(kernel: Kernel, dispatch: bool) -> Callable[..., Any]:
    """The single-call fast path of ``kernel``, one hand-written function per number of states
    (``dispatch``: first hand a specialised robot to its generated kernel's own fast path).

    Each takes ``(robot, *states, *flags)``.  The states are named rather than looped over
    (``*states``) because star arguments and a loop cost about 0.1 us of a 1.4 us call.  Exact
    contiguous float64 vectors go to the compiled entry itself (:attr:`nedyn.kernels.lean.Lean.entry`,
    without the dispatcher's resolution of the types); anything else is converted first
    (:meth:`Kernel.converted`)."""
    lean, converted, shapes, slot = kernel.single, kernel.converted, kernel.shapes, kernel.slot
    if lean is None:
        return _batch_path(kernel, dispatch)
    one = len(kernel.spec.outputs) == 1
    bare = one and not kernel.spec.flags        # tau, M, qdd, g: one result, no flags (the commonest calls)
    bare_shapes: dict[int, tuple[int, ...]] = {}    # n -> that result's shape
    pair = len(kernel.spec.outputs) == 2 and len(kernel.spec.flags) == 1     # joint loads: (tau, wrench), world
    # (a branch of fast3 only: no kernel of one or two states has such a pair)
    known = kernel._shapes

    # A call with star arguments costs ~0.08 us and a shape looked up by (n, flags) ~0.05 us, so the common
    # case (one result, no flags) has its own branch, and so has the joint loads' pair.
    # In each: exact ndarrays (not a subclass such as a masked array, whose mask numba would drop),
    # float64, strides (8,) (one dimension, contiguous) go to the compiled entry itself.  numba's
    # unboxing there checks no more than the item size, so these checks are what make the call safe;
    # anything else is converted.  A robot with mimic joints (``compiled.lean`` is None: len() fails)
    # or no Robot fails over (TypeError, AttributeError).

    def fast1(robot: Robot, q: Any, *flags: Any) -> Any:
        own = getattr(robot, "generated", None) if dispatch else None
        if own is not None:
            call = (own.calls.get(slot) or kernel.specialised(own)).generic
            return call(robot, q, *flags) if flags else call(robot, q)
        if type(q) is _NDARRAY and q.dtype is _F64 and q.strides == _UNIT:
            try:
                model: Any = robot.compiled.lean
                if bare:
                    n = len(model) - 1
                    out = _empty(bare_shapes.get(n) or bare_shapes.setdefault(n, shapes(n)[0]))
                    if lean.entry(model, q, out) == OK:
                        return out
                else:
                    outs = tuple(map(_empty, known.get((len(model) - 1, flags)) or shapes(len(model) - 1, flags)))
                    if lean.entry(model, q, *outs, *flags) == OK:
                        return outs[0] if one else outs
            except (TypeError, AttributeError):
                pass
        return converted(robot, (q,), flags)

    def fast2(robot: Robot, q: Any, qd: Any, *flags: Any) -> Any:
        own = getattr(robot, "generated", None) if dispatch else None
        if own is not None:
            call = (own.calls.get(slot) or kernel.specialised(own)).generic
            return call(robot, q, qd, *flags) if flags else call(robot, q, qd)
        if type(q) is type(qd) is _NDARRAY and q.dtype is qd.dtype is _F64 and q.strides == qd.strides == _UNIT:
            try:
                model: Any = robot.compiled.lean
                if bare:
                    n = len(model) - 1
                    out = _empty(bare_shapes.get(n) or bare_shapes.setdefault(n, shapes(n)[0]))
                    if lean.entry(model, q, qd, out) == OK:
                        return out
                else:
                    outs = tuple(map(_empty, known.get((len(model) - 1, flags)) or shapes(len(model) - 1, flags)))
                    if lean.entry(model, q, qd, *outs, *flags) == OK:
                        return outs[0] if one else outs
            except (TypeError, AttributeError):
                pass
        return converted(robot, (q, qd), flags)

    def fast3(robot: Robot, q: Any, qd: Any, qdd: Any, *flags: Any) -> Any:
        own = getattr(robot, "generated", None) if dispatch else None
        if own is not None:
            call = (own.calls.get(slot) or kernel.specialised(own)).generic
            return call(robot, q, qd, qdd, *flags) if flags else call(robot, q, qd, qdd)
        if (type(q) is type(qd) is type(qdd) is _NDARRAY and q.dtype is qd.dtype is qdd.dtype is _F64
                and q.strides == qd.strides == qdd.strides == _UNIT):
            try:
                model: Any = robot.compiled.lean
                if bare:
                    n = len(model) - 1
                    out = _empty(bare_shapes.get(n) or bare_shapes.setdefault(n, shapes(n)[0]))
                    if lean.entry(model, q, qd, qdd, out) == OK:
                        return out
                elif pair:
                    first, second = known.get((len(model) - 1, flags)) or shapes(len(model) - 1, flags)
                    out, other = _empty(first), _empty(second)
                    if lean.entry(model, q, qd, qdd, out, other, flags[0]) == OK:
                        return out, other
                else:
                    outs = tuple(map(_empty, known.get((len(model) - 1, flags)) or shapes(len(model) - 1, flags)))
                    if lean.entry(model, q, qd, qdd, *outs, *flags) == OK:
                        return outs[0] if one else outs
            except (TypeError, AttributeError):
                pass
        return converted(robot, (q, qd, qdd), flags)

    return (fast1, fast2, fast3)[len(kernel.spec.states) - 1]


_NDARRAY = np.ndarray
_F64 = np.dtype(np.float64)
_UNIT = (8,)      # the strides of a contiguous float64 vector
_empty = np.empty
