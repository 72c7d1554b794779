"""LLVM for a generated program: the bodies of the generated module's numba intrinsics.

The generated module (:mod:`nedyn.unrolled.generated`) prints each program as a plain Python
function (:mod:`nedyn.unrolled.python_source`) and declares numba intrinsics whose code generation is
:func:`single` or :func:`lanes` here: they take the program's :class:`~nedyn.unrolled.program.Listing`
from the module's ``LISTINGS`` and emit one LLVM instruction per statement into the numba entry
point that calls them.  Why not let numba compile the Python
function itself: numba's typing and lowering take about 5 ms per statement (a 1,000-statement
function took 4-7 s to compile, 10,000 statements 51 s), while LLVM takes well under a millisecond
per instruction (10,000 in 0.6 s) -- and the compiled code is the same straight-line arithmetic.

Arithmetic carries the generic kernels' fast-math flags (:data:`nedyn.kernels.common.FASTMATH`).
Sines and cosines come from a polynomial written here (Cody-Waite reduction by pi/2 in three
parts, fdlibm's kernels on [-pi/4, pi/4]; within about 1 ulp of libm for |q| <= ``TRIG_LIMIT``),
because libm's calls cannot be vectorised; beyond that limit (and for NaN and infinities) libm's.

:func:`single`: one sample, straight-line.  :func:`lanes`: ``BLOCK_SAMPLES`` samples at once, structure of
arrays: every value that crosses from one stretch of statements to another lives in a row of one
scratch array ``x`` (``x[row * BLOCK_SAMPLES + lane]``), and each stretch is one loop over the lanes whose
body is plain arithmetic on loads and stores at constant offsets -- which LLVM's loop vectoriser
turns into packed SIMD (checked in ``tests/unrolled/test_generated.py``; see docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from llvmlite import ir
from numba.core import cgutils

from nedyn.kernels.common import FASTMATH, NONFINITE, OK
from nedyn.unrolled.layout import BLOCK_SAMPLES, Layout, layout
from nedyn.unrolled.program import Listing, Ref

DOUBLE, INT64 = ir.DoubleType(), ir.IntType(64)
FLAGS = tuple(sorted(FASTMATH))
EXACT = ("contract",)       # the reduction of the sines' argument must not be reassociated
TRIG_LIMIT = 1e5            # rad: k * (pi/2 split in 33-bit parts) is exact for |k| < 2**20
TWO_OVER_PI = 0.636619772367581343076
PIO2 = (1.57079632673412561417e+00, 6.07710050650619224932e-11, 2.02226624879595063154e-21)
SIN = (-1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04,
       2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10)
COS = (4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
       -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11)


def _const(x: float) -> ir.Constant:
    return ir.Constant(DOUBLE, x)


def _call(builder: ir.IRBuilder, name: str, *args: ir.Value) -> ir.Value:
    return builder.call(builder.module.declare_intrinsic(name, [DOUBLE]), args)


def _poly(builder: ir.IRBuilder, z: ir.Value, coefficients: Sequence[float]) -> ir.Value:
    acc = _const(coefficients[-1])
    for c in reversed(coefficients[:-1]):
        acc = builder.fadd(_const(c), builder.fmul(z, acc, flags=EXACT), flags=EXACT)
    return acc


def _fraction(builder: ir.IRBuilder, x: ir.Value) -> ir.Value:
    return builder.fsub(x, _call(builder, "llvm.floor", x))


def sincos(builder: ir.IRBuilder, x: ir.Value) -> tuple[ir.Value, ir.Value]:
    """(sin x, cos x) by the polynomial (branch-free: vectorisable); valid for |x| <= TRIG_LIMIT."""
    k = _call(builder, "llvm.rint", builder.fmul(x, _const(TWO_OVER_PI), flags=EXACT))
    r = x
    for part in PIO2:
        r = builder.fsub(r, builder.fmul(k, _const(part), flags=EXACT), flags=EXACT)
    z = builder.fmul(r, r, flags=EXACT)
    s = builder.fadd(r, builder.fmul(builder.fmul(r, z, flags=EXACT), _poly(builder, z, SIN), flags=EXACT),
                     flags=EXACT)
    c = builder.fadd(builder.fsub(_const(1.0), builder.fmul(_const(0.5), z, flags=EXACT), flags=EXACT),
                     builder.fmul(builder.fmul(z, z, flags=EXACT), _poly(builder, z, COS), flags=EXACT), flags=EXACT)
    # the quadrant k mod 4 from fractions (no float-to-int conversion: NaN stays harmless)
    odd = builder.fcmp_ordered("!=", _fraction(builder, builder.fmul(k, _const(0.5))), _const(0.0))
    negate_sin = builder.fcmp_ordered(">=", _fraction(builder, builder.fmul(k, _const(0.25))), _const(0.5))
    negate_cos = builder.fcmp_ordered(">=", _fraction(builder, builder.fmul(builder.fadd(k, _const(1.0)),
                                                                             _const(0.25))), _const(0.5))
    a, b = builder.select(odd, c, s), builder.select(odd, s, c)
    return builder.select(negate_sin, builder.fneg(a), a), builder.select(negate_cos, builder.fneg(b), b)


def _small(builder: ir.IRBuilder, x: ir.Value) -> ir.Value:
    return builder.fcmp_ordered("<=", _call(builder, "llvm.fabs", x), _const(TRIG_LIMIT))


def _sincos_checked(builder: ir.IRBuilder, x: ir.Value) -> tuple[ir.Value, ir.Value]:
    """(sin x, cos x): the polynomial, or libm's beyond TRIG_LIMIT (one sample: a branch)."""
    with builder.if_else(_small(builder, x), likely=True) as (fast, slow):
        with fast:
            s1, c1 = sincos(builder, x)
            block1 = builder.block
        with slow:
            s2, c2 = _call(builder, "llvm.sin", x), _call(builder, "llvm.cos", x)
            block2 = builder.block
    out = []
    for v1, v2 in ((s1, s2), (c1, c2)):
        phi = builder.phi(DOUBLE)
        phi.add_incoming(v1, block1)
        phi.add_incoming(v2, block2)
        out.append(phi)
    return out[0], out[1]


def arithmetic(builder: ir.IRBuilder, op: str, args: Sequence[ir.Value]) -> ir.Value:
    """One statement's operation (not an input, sine or cosine)."""
    if op == "add":
        return builder.fadd(args[0], args[1], flags=FLAGS)
    if op == "sub":
        return builder.fsub(args[0], args[1], flags=FLAGS)
    if op == "mul":
        return builder.fmul(args[0], args[1], flags=FLAGS)
    if op == "div":
        return builder.fdiv(args[0], args[1], flags=FLAGS)
    if op == "neg":
        return builder.fneg(args[0], flags=FLAGS)
    if op in ("sqrt", "abs"):
        return _call(builder, "llvm.sqrt" if op == "sqrt" else "llvm.fabs", args[0])
    if op == "sign":        # numpy's: 1, -1, the zero itself, NaN
        x = args[0]
        return builder.select(builder.fcmp_ordered(">", x, _const(0.0)), _const(1.0),
                              builder.select(builder.fcmp_ordered("<", x, _const(0.0)), _const(-1.0), x))
    if op == "max":         # Python's max(a, b): b only when b > a
        return builder.select(builder.fcmp_ordered(">", args[1], args[0]), args[1], args[0])
    raise ValueError(f"unknown operation {op}")


def status(builder: ir.IRBuilder, listing: Listing, value: Callable[[Ref], ir.Value]) -> ir.Value:
    """The status of the first assumption that fails, else NONFINITE when a checked value is not finite, else OK
    (int64)."""
    finite = ir.Constant(ir.IntType(1), 1)
    for x in listing.checks:
        finite = builder.and_(finite, builder.fcmp_ordered("<", _call(builder, "llvm.fabs", value(x)),
                                                           _const(float("inf"))))
    code = builder.select(finite, ir.Constant(INT64, OK), ir.Constant(INT64, NONFINITE))
    for a, b, failed in reversed(listing.assumptions):     # the first one's status wins
        code = builder.select(builder.fcmp_ordered(">", value(a), value(b)), code, ir.Constant(INT64, failed))
    return code


def _pointer(context: Any, builder: ir.IRBuilder, ty: Any, value: ir.Value) -> ir.Value:
    return context.make_array(ty)(context, builder, value).data


def _at(builder: ir.IRBuilder, pointer: ir.Value, index: int | ir.Value) -> ir.Value:
    return builder.gep(pointer, [index if isinstance(index, ir.Value) else ir.Constant(INT64, index)])


def single(listings: Mapping[str, Listing], name: str) -> Callable[..., ir.Value]:
    """Code generation of an intrinsic ``(*inputs, *outputs) -> int64 status`` running program ``name`` once
    (looked up in ``listings`` when numba compiles the entry point that calls it)."""
    def codegen(context: Any, builder: ir.IRBuilder, signature: Any, args: Sequence[ir.Value]) -> ir.Value:
        listing = listings[name]
        names = list(listing.inputs) + list(listing.outputs)
        arrays = {array: _pointer(context, builder, ty, v) for array, ty, v in zip(names, signature.args, args,
                                                                                  strict=True)}
        values: list[ir.Value] = []
        trig: dict[Ref, tuple[ir.Value, ir.Value]] = {}

        def value(x: Ref) -> ir.Value:
            return values[x] if isinstance(x, int) else _const(x)

        for op, operands in listing.statements:
            if op == "in":
                values.append(builder.load(_at(builder, arrays[operands[0]], operands[1])))
            elif op in ("sin", "cos"):
                pair = trig.get(operands[0])
                if pair is None:
                    pair = trig[operands[0]] = _sincos_checked(builder, value(operands[0]))
                values.append(pair[0] if op == "sin" else pair[1])
            else:
                values.append(arithmetic(builder, op, [value(a) for a in operands]))
        for output, refs in listing.outputs.items():
            for i, x in enumerate(refs):
                builder.store(value(x), _at(builder, arrays[output], i))
        return status(builder, listing, value)
    return codegen


def _lane_index(builder: ir.IRBuilder, row: int, lane: ir.Value) -> ir.Value:
    return builder.add(ir.Constant(INT64, row * BLOCK_SAMPLES), lane)


def _trig_lanes(builder: ir.IRBuilder, x: ir.Value, plan: Layout) -> None:
    """The sines and cosines of the block into their rows: the polynomial for every lane, then libm's
    for all of them when some argument lies beyond TRIG_LIMIT (or is not finite)."""
    if not plan.trig:
        return
    big = cgutils.alloca_once_value(builder, ir.Constant(ir.IntType(1), 0))
    with cgutils.for_range(builder, ir.Constant(INT64, BLOCK_SAMPLES)) as loop:
        flag = builder.load(big)
        for arg, sin_row, cos_row in plan.trig:
            angle = builder.load(_at(builder, x, _lane_index(builder, arg, loop.index)))
            s, c = sincos(builder, angle)
            builder.store(s, _at(builder, x, _lane_index(builder, sin_row, loop.index)))
            builder.store(c, _at(builder, x, _lane_index(builder, cos_row, loop.index)))
            flag = builder.or_(flag, builder.not_(_small(builder, angle)))
        builder.store(flag, big)
    with builder.if_then(builder.load(big), likely=False):
        with cgutils.for_range(builder, ir.Constant(INT64, BLOCK_SAMPLES)) as loop:
            for arg, sin_row, cos_row in plan.trig:
                angle = builder.load(_at(builder, x, _lane_index(builder, arg, loop.index)))
                builder.store(_call(builder, "llvm.sin", angle), _at(builder, x, _lane_index(builder, sin_row,
                                                                                               loop.index)))
                builder.store(_call(builder, "llvm.cos", angle), _at(builder, x, _lane_index(builder, cos_row,
                                                                                               loop.index)))


def _segment(builder: ir.IRBuilder, x: ir.Value, listing: Listing, plan: Layout, segment: int,
             uniform: dict[int, ir.Value]) -> None:
    """One stretch of statements as a loop over the lanes: loads at the top, stores at the bottom."""
    with cgutils.for_range(builder, ir.Constant(INT64, BLOCK_SAMPLES)) as loop:
        values: dict[int, ir.Value] = dict(uniform)
        for ref in plan.loads[segment]:
            values[ref] = builder.load(_at(builder, x, _lane_index(builder, plan.home[ref], loop.index)))

        def value(r: Ref) -> ir.Value:
            return values[r] if isinstance(r, int) else _const(r)

        for k in plan.segments[segment]:
            op, operands = listing.statements[k]
            values[k] = arithmetic(builder, op, [value(a) for a in operands])
        for stored, row in plan.stores[segment]:
            builder.store(value(stored), _at(builder, x, _lane_index(builder, row, loop.index)))
        if segment == len(plan.segments) - 1:       # the last stretch: the status of each lane
            code = builder.sitofp(status(builder, listing, value), DOUBLE)
            builder.store(code, _at(builder, x, _lane_index(builder, plan.status_row, loop.index)))


def lanes(listings: Mapping[str, Listing], name: str, rows: int | None = None) -> Callable[..., ir.Value]:
    """Code generation of an intrinsic ``(x, *uniform arrays) -> int64`` running program ``name`` of ``listings``
    on the BLOCK_SAMPLES samples of ``x`` (rows of :func:`nedyn.unrolled.layout.layout`; ``rows`` the count the
    module assumed); the uniform arrays are the program's inputs that are not per sample, in order."""
    def codegen(context: Any, builder: ir.IRBuilder, signature: Any, args: Sequence[ir.Value]) -> ir.Value:
        listing = listings[name]
        uniform = [input_ for input_, (_, per_sample) in listing.inputs.items() if not per_sample]
        plan = layout(listing)
        if rows is not None and plan.rows != rows:
            raise RuntimeError(f"{listing.name}: the layout has {plan.rows} rows, the module {rows}")
        x = _pointer(context, builder, signature.args[0], args[0])
        arrays = {array: _pointer(context, builder, ty, v) for array, ty, v in zip(uniform, signature.args[1:],
                                                                                  args[1:], strict=True)}
        hoisted = {k: builder.load(_at(builder, arrays[operands[0]], operands[1]))
                   for k, (op, operands) in enumerate(listing.statements) if op == "in" and operands[0] in arrays}
        _trig_lanes(builder, x, plan)
        for segment in range(len(plan.segments)):
            _segment(builder, x, listing, plan, segment, hoisted)
        return ir.Constant(INT64, OK)
    return codegen
