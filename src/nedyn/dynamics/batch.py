"""How a public function runs a kernel: the single-call fast path, the small-call conversion, the
batch through the runner, and errors that name the offending input.

A :class:`Kernel` is built from the :class:`nedyn.kernels.spec.KernelSpec` that a kernel module
declares beside its entry points, and every numeric wrapper calls one:

1. plain float64 ``(n,)`` vectors go straight to the lean entry (:mod:`nedyn.kernels.lean`: the
   dispatcher checks the types) through :attr:`Kernel.fast`, a function generated from the spec
   for exactly its arguments (a hand-written generic one costs a tenth of a single call);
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
        kernel's own fast path.  Generated from the spec (see below).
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
        self._shape_function = _shape_function(spec)
        self._allocate = _allocator(spec)       # (n, *flags) -> [the output arrays of one sample]
        self._shapes: dict[tuple[int, tuple[Any, ...]], tuple[tuple[int, ...], ...]] = {}   # (n, flags) -> shapes
        self.generic: Callable[..., Any] = _fast_path(self, False)
        self.fast: Callable[..., Any] = _fast_path(self, True) if dispatch else self.generic

    def specialised(self, kernels: GeneratedKernels) -> Callable[..., Any]:
        """The fast path of the generated kernel that replaces this one in ``kernels`` (made on first use
        and kept there), or :attr:`generic` when none does."""
        call = kernels.calls.get(self.slot)
        if call is None:
            spec = kernels.spec_for(self.spec)
            call = kernels.calls[self.slot] = self.generic if spec is None else Kernel(spec, dispatch=False).fast
        return call

    def shapes(self, n: int, flags: tuple[Any, ...] = ()) -> tuple[tuple[int, ...], ...]:
        """The per-sample output shapes for ``n`` joints and these flag values."""
        key = (n, flags)
        shapes = self._shapes.get(key)
        if shapes is None:
            shapes = self._shapes[key] = self._shape_function(n, *flags)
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
                outs = self._allocate(n, *flags)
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


def _shape_text(shape: Sequence[int | str]) -> str:
    """A per-sample shape as Python source: ``("n", 6)`` -> ``"(n, 6,)"``."""
    return "(" + "".join(f"{d}, " for d in shape) + ")"


def _shape_function(spec: KernelSpec) -> Callable[..., tuple[tuple[int, ...], ...]]:
    """``shapes(n, *flags)`` -> the per-sample output shapes, from the spec's expressions."""
    source = f"lambda {', '.join(('n',) + spec.flag_names)}: ({''.join(_shape_text(s) + ', ' for s in spec.outputs)})"
    return eval(source, {})       # the spec's own expressions, written in nedyn's source, never user text


def _allocator(spec: KernelSpec) -> Callable[..., list[np.ndarray]]:
    """``allocate(n, *flags)`` -> new arrays for one sample's outputs, from the spec's shape expressions."""
    arrays = "".join(f"empty({_shape_text(s)}), " for s in spec.outputs)
    source = f"lambda {', '.join(('n', *spec.flag_names))}: [{arrays}]"
    return eval(source, {"empty": np.empty})       # nedyn's own expressions, never user text


_FAST = """
def fast(robot, {args}):{dispatch}
    if {plain}:
        try:
            model = robot.compiled.lean         # None with mimic joints: len() fails over
            n = len(model) - 1
            {allocate}
            if lean.call(model, {call}) == 0:
                return {outs}
        except (TypeError, AttributeError):     # not plain float64 vectors of the right length, or no Robot
            pass
    return converted(robot, ({states}), ({flags}))
"""


_DISPATCH = """
    try:
        own = robot.generated
    except AttributeError:                  # no Robot: converted names the argument
        own = None
    if own is not None:
        call = own.calls.get({slot})
        return (specialised(own) if call is None else call)(robot, {args})"""


def _fast_path(kernel: Kernel, dispatch: bool) -> Callable[..., Any]:
    """The single-call fast path of one kernel, generated for exactly its arguments (``dispatch``: with
    the lookup of a specialised robot's generated kernel first).

    Written out per kernel (not a loop over ``*states``) because star arguments and a loop cost
    about 0.1 us of a 1.4 us call; the source is built from the spec alone (names and shape
    expressions written in nedyn's kernels), never from user input."""
    spec = kernel.spec
    if kernel.single is None:
        count = len(spec.states)

        def batched(robot: Robot, *args: Any) -> Any:
            if dispatch and getattr(robot, "generated", None) is not None:
                return kernel.specialised(robot.generated)(robot, *args)
            return kernel.call(robot, args[:count], args[count:])
        return batched
    outs = [f"out{k}" for k in range(len(spec.outputs))]
    states, flags = list(spec.states), list(spec.flag_names)
    source = _FAST.format(
        dispatch=_DISPATCH.format(slot=kernel.slot, args=", ".join(states + flags)) if dispatch else "",
        args=", ".join(states + flags), plain=" is ".join(f"type({s})" for s in states) + " is ndarray",
        allocate="; ".join(f"{o} = empty({_shape_text(shape)})" for o, shape in zip(outs, spec.outputs, strict=True)),
        call=", ".join(states + outs + flags), outs=outs[0] if len(outs) == 1 else ", ".join(outs),
        states="".join(f"{s}, " for s in states), flags="".join(f"{f}, " for f in flags))
    scope: dict[str, Any] = {"ndarray": np.ndarray, "empty": np.empty, "lean": kernel.single,
                             "converted": kernel.converted, "specialised": kernel.specialised}
    exec(compile(source, f"<nedyn fast path of {spec.block.__name__}>", "exec"), scope)
    return scope["fast"]
