"""The generated kernels' programs, traced from the generic kernels' own source.

Each program comes from running an entry point of :mod:`nedyn.kernels.rne` or
:mod:`nedyn.kernels.crba` -- its Python source, with the per-body steps and passes that numba
compiles for the generic kernels -- on :class:`~nedyn.unrolled.program.Value` inputs, over the
robot's model array.  The loops over bodies run here, once, in Python, so the program is the
recursion unrolled, one body after the other (linear in the number of bodies); the joint kinds,
fixed transforms, axes, inertias, friction and gravity are numbers at this point, so everything
that depends on them alone is folded (:mod:`nedyn.unrolled.program`).  The recursion is not
written a second time.

What the traced source needs that floats would have given: the workspaces are object arrays
(``np.zeros`` and ``np.empty`` below), ``math.cos``, ``math.sin``, ``math.sqrt``, ``np.sign`` and
``max`` record operations, and the finiteness tests answer "finite" (the generated kernel checks
its outputs itself).  Numba dispatchers the source calls are replaced by their traced Python
functions, recursively.

The snap tolerance: entries of the fixed rotations and of the joint axes within ``snap`` of 0,
1 or -1 are set to exactly that before tracing, so that URDF rotations such as rpy = (pi/2, 0, 0)
(whose entries are 6e-17 and 1 - 1e-16) fold like the exact rotation they stand for.  Each snapped
entry moves by at most ``snap``, which changes a result by at most about ``snap`` times the
largest term it sums (bounded in ``tests/unrolled/test_generated.py``).
"""

from __future__ import annotations

import math
import os
import sys
import types
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numba.core.dispatcher import Dispatcher

from nedyn.kernels import crba, rne, rne_lanes
from nedyn.kernels.spec import KernelSpec
from nedyn.kernels.worst_loads import WORST, worst_values
from nedyn.model.compiled import COLUMNS, PRISMATIC
from nedyn.unrolled.program import Listing, Operand, Program, Value, _sign, assuming


def _zeros(shape: Any) -> np.ndarray:
    return np.full(shape, 0.0, dtype=object)


def _unary(op: str) -> Callable[[Operand], Operand]:
    def call(x: Operand) -> Operand:
        return x.program.unary(op, x) if isinstance(x, Value) else _CONSTANT[op](float(x))
    return call


_CONSTANT = {"cos": math.cos, "sin": math.sin, "sqrt": math.sqrt, "sign": _sign}


def _max(a: Operand, b: Operand) -> Operand:
    for x in (a, b):
        if isinstance(x, Value):
            return x.program.binary("max", a, b)
    return max(a, b)


# What the traced source finds under these names instead of numpy, math and the finiteness tests.
SHIMS: dict[str, Any] = {
    "np": types.SimpleNamespace(zeros=_zeros, empty=_zeros, sign=_unary("sign")),
    "math": types.SimpleNamespace(cos=_unary("cos"), sin=_unary("sin"), sqrt=_unary("sqrt")),
    "max": _max, "finite": lambda x: True, "nonfinite": lambda x: False, "assuming": assuming}
_TRACED: dict[Any, Callable[..., Any]] = {}


def traced(function: Any) -> Callable[..., Any]:
    """``function`` (a numba dispatcher or its Python function) as a Python function over Values."""
    source = getattr(function, "py_func", function)
    done = _TRACED.get(source)
    if done is not None:
        return done
    scope = dict(source.__globals__)
    rebuilt = types.FunctionType(source.__code__, scope, source.__name__, source.__defaults__, source.__closure__)
    _TRACED[source] = rebuilt
    for name in source.__code__.co_names:
        if name in SHIMS:
            scope[name] = SHIMS[name]
        elif isinstance(scope.get(name), Dispatcher):
            scope[name] = traced(scope[name])
    return rebuilt


def snapped(model: np.ndarray, snap: float) -> np.ndarray:
    """A copy of the model array with rotation and axis entries within ``snap`` of 0, 1 or -1 set to it."""
    out = np.array(model, dtype=float)
    for name in ("rotation", "axis"):
        block = out[:-1, COLUMNS[name]]
        block[np.abs(block) <= snap] = 0.0
        near = np.abs(np.abs(block) - 1.0) <= snap
        block[near] = np.sign(block[near])
        out[:-1, COLUMNS[name]] = block
    return out


def _vector(values: Sequence[Operand]) -> np.ndarray:
    out = np.empty(len(values), dtype=object)
    out[:] = values
    return out


def program_name(spec: KernelSpec, flags: tuple[bool, ...] = ()) -> str:
    """The program of ``spec`` traced with these flag values: ``joint_loads_world``, ``joint_loads_not_world``."""
    return "_".join([spec.program] + [name if value else f"not_{name}" for name, value in zip(spec.flag_names, flags,
                                                                                               strict=True)])


def trace(spec: KernelSpec, model: np.ndarray, flags: tuple[bool, ...] = (), zero: tuple[str, ...] = (),
          name: str | None = None) -> Listing:
    """The program of a generated kernel: ``spec.single`` run on placeholders for its states (those in ``zero``
    held at zero: gravity torques, nonlinear effects) with these flag values; its outputs are
    ``spec.output_names`` and ``spec.checked``'s entries are checked (model already snapped)."""
    n = model.shape[0] - 1
    name = name or program_name(spec, flags)
    program = Program(name)
    states = [_zeros(n) if state in zero else _vector(program.input(state, n)) for state in spec.states]
    outputs = [_zeros(shape) for shape in spec.shapes(n, flags)]
    traced(spec.single)(model, *states, *outputs, *flags)
    for output, values in zip(spec.output_names, outputs, strict=True):
        program.output(output, list(values.ravel()))
    named = dict(zip(spec.states + spec.output_names, states + outputs, strict=True))
    program.checks = list(named[spec.checked].ravel())
    given = ", ".join(s for s in spec.states if s not in zero)
    settings = "".join(f", {flag} {value}" for flag, value in zip(spec.flag_names, flags, strict=True))
    return program.finish(name, f"{spec.summary} of {given}{settings}")


def variants(spec: KernelSpec) -> list[tuple[bool, ...]]:
    """The flag values a generated kernel has a program for (one program per value of its boolean flags)."""
    out: list[tuple[bool, ...]] = [()]
    for _, kind in spec.flags:
        if kind != "boolean":
            raise ValueError(f"{spec.program}: only boolean flags are generated, not {kind}")
        out = [v + (True,) for v in out] + [v + (False,) for v in out]
    return out


def inverse_dynamics(model: np.ndarray) -> Listing:
    """tau (n) from q, qd, qdd."""
    return trace(rne_lanes.TORQUES, model)


def joint_loads(model: np.ndarray, world: bool) -> Listing:
    """tau (n) and the joint wrenches (n x 6: force, moment about the joint origin), world or joint axes."""
    return trace(rne_lanes.LOADS, model, (world,))


def mass_matrix(model: np.ndarray) -> Listing:
    """M (n x n, row-major) from q; the positions are checked (M does not depend on every one)."""
    return trace(crba.MASS_MATRIX, model)


def forward_dynamics(model: np.ndarray) -> Listing:
    """qdd (n) from q, qd, tau; the LTL pivots' tests become assumptions (SINGULAR when one fails)."""
    return trace(crba.FORWARD, model)


def worst_loads(model: np.ndarray) -> Listing:
    """Per joint the envelope's quantities (:func:`nedyn.kernels.worst_loads.worst_values` of its wrench and tau),
    in each joint's basis rows ``bases`` (n x 3 x 3) about its bearing centre ``offset`` (n) along the axis:
    the program of :data:`~nedyn.kernels.worst_loads.WORST`, whose inputs it names."""
    n = model.shape[0] - 1
    program = Program(WORST.program)
    q, qd, qdd = (_vector(program.input(state, n)) for state in WORST.states)
    sizes = {"bases": 9 * n, "offset": n}
    bases, offset = (program.input(name, sizes[name], per_sample=False) for name in WORST.uniform)
    tau, loads = _zeros(n), _zeros((n, 6))
    traced(rne.loads_single)(model, q, qd, qdd, tau, loads, False)
    step = traced(worst_values)
    values: list[Operand] = []
    for i in range(n):
        b = bases[9 * i: 9 * i + 9]
        basis = ((b[0], b[1], b[2]), (b[3], b[4], b[5]), (b[6], b[7], b[8]))
        prismatic = int(model[i, COLUMNS["joint_kind"]]) == PRISMATIC
        values.extend(step(basis, prismatic, offset[i], tuple(loads[i, :3]), tuple(loads[i, 3:]), tau[i]))
    program.output("values", values)
    program.checks = list(values)
    return program.finish(WORST.program, WORST.summary)


# The generic kernels a specialised robot runs generated (their KernelSpecs declare everything else).
GENERATED = (rne_lanes.TORQUES, rne_lanes.LOADS, crba.MASS_MATRIX, crba.FORWARD)


def kernel_programs(model: np.ndarray) -> list[Listing]:
    """The programs the specialised robot's kernels run (model already snapped): each of GENERATED's for
    each of its flag values, then the envelope's worst loads."""
    return [trace(spec, model, flags) for spec in GENERATED for flags in variants(spec)] + [worst_loads(model)]


PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))     # nedyn's own folder


def executed_files(run: Callable[[], Any]) -> tuple[Any, frozenset[str]]:
    """(``run()``, the source files of nedyn whose code ran meanwhile on this thread, absolute paths).

    Recorded from each call's frame (``sys.settrace``'s call events; no line events are asked for),
    and handed on to a tracer already set (a debugger's, coverage's) so that it still sees the calls."""
    files: set[str] = set()
    previous = sys.gettrace()
    prefix = PACKAGE + os.sep

    def record(frame: types.FrameType, event: Any, arg: Any) -> Any:
        name = frame.f_code.co_filename
        if name.startswith(prefix):
            files.add(name)
        return previous(frame, event, arg) if previous is not None else None

    sys.settrace(record)
    try:
        result = run()
    finally:
        sys.settrace(previous)
    return result, frozenset(files)


def probe_model() -> np.ndarray:
    """A small fixed model whose tracing runs every path of the generic kernels' source: each joint kind
    (revolute about a general axis, about x, y and z, prismatic), a branch (two children of one body),
    friction and armature.  The files its tracing runs are the generator's
    (:func:`nedyn.unrolled.generated.generator_files`)."""
    from nedyn.model.body import Body
    from nedyn.model.robot import Robot

    axes = ((0.0, 0.6, 0.8), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.6, 0.0, 0.8))
    bodies = tuple(Body(name=f"b{i}", joint=f"j{i}", parent=(-1, 0, 1, 1, 3)[i],
                        joint_type="prismatic" if i == 4 else "revolute", axis=np.array(axes[i]),
                        rotation=np.eye(3), translation=np.array((0.1, 0.0, 0.2 * i)), mass=1.0 + i,
                        com=np.array((0.05, 0.01, 0.1)), inertia=np.diag((0.02, 0.03, 0.04)), viscous=0.1, coulomb=0.2,
                        armature=0.01) for i in range(5))
    return np.array(Robot(bodies, name="probe").compiled.array)
