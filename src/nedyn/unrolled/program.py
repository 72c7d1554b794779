"""Straight-line programs over scalars: the intermediate form of the generated kernels.

A :class:`Program` records arithmetic on :class:`Value` objects -- placeholders for the numbers a
kernel reads at run time (``q[3]``) and everything computed from them.  :mod:`nedyn.unrolled.tracing`
builds one by running nedyn's own kernel source on Values instead of floats, so each operation of
the recursion becomes at most one assignment of a scalar temporary.  On the way:

* constants fold: an operation on two numbers is done now, in the same double-precision arithmetic
  the compiled kernel would use at run time;
* structural zeros and ones disappear: ``x * 0`` is 0, ``x * 1`` and ``x + 0`` are ``x``,
  ``x * -1`` is ``-x``, ``0 - x`` is ``-x``, ``x - x`` is 0;
* an operation already recorded on the same operands is not recorded again (commutative ones in
  either order): the common subexpressions of the recursion are computed once.

:meth:`Program.finish` then keeps only what the outputs need and numbers the temporaries: the
result, a :class:`Listing`, is what the printers write (numba-compatible Python, C99) and the
LLVM emitter compiles.

Folding ``x * 0`` to 0 drops the IEEE rule that NaN * 0 is NaN, by which the generic kernels let a
NaN or an infinity in any input reach some output (they check only the outputs).  To keep that,
``finish`` adds to the checked values ``0 * x`` for every input ``x`` the outputs no longer depend
on (unfolded), so such an input is still caught.

A comparison of Values (``>``, ``<``, ``>=``, ``<=``, ``==``, ``!=``) is a :class:`Condition`, and a
program has no branches: asking its truth value raises :class:`TracingError`, naming the program,
the function and the file and line that asked -- unless the comparison was made inside a
``with assuming(STATUS):`` block (:mod:`nedyn.kernels.assuming`, replaced by :func:`assuming` here
while tracing).  Then its truth value records the assumption that it holds and answers True, and
the generated kernel returns ``STATUS`` when the assumption fails at run time (the LTL
factorisation's pivot test, :data:`~nedyn.kernels.common.SINGULAR`).  Only ``>`` and ``<`` can be
assumed: the generated code tests ``a > b``, which is false for NaN as the generic kernels' test is.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import threading
import types
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TypeAlias

Operand: TypeAlias = "Value | float"
# Listing operands: a temporary's number (int) or a constant (float).
Ref: TypeAlias = int | float

UNARY = ("neg", "cos", "sin", "sqrt", "abs", "sign")
BINARY = ("add", "sub", "mul", "div", "max")
COMMUTATIVE = ("add", "mul")
_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_ACTIVE = threading.local()     # the statuses of the assuming blocks open on this thread, innermost last


class TracingError(Exception):
    """A kernel's source does what a straight-line program cannot (a branch on a traced value)."""


@contextlib.contextmanager
def assuming(status: int) -> Iterator[None]:
    """While tracing: comparisons made inside may be taken as holding; the kernel returns ``status`` when
    one does not at run time (see the module docstring)."""
    stack = _ACTIVE.__dict__.setdefault("statuses", [])
    stack.append(int(status))
    try:
        yield
    finally:
        stack.pop()


def _caller() -> str:
    """``file:line (function)`` of the innermost frame outside this module: the source that asked."""
    frame: types.FrameType | None = sys._getframe(1)
    while frame is not None and frame.f_code.co_filename == __file__:
        frame = frame.f_back
    if frame is None:
        return "?"
    path = frame.f_code.co_filename
    shown = os.path.relpath(path, os.path.dirname(_PACKAGE)) if path.startswith(_PACKAGE) else path
    return f"{shown}:{frame.f_lineno} ({frame.f_code.co_name})"


def _sign(x: float) -> float:
    return 1.0 if x > 0 else -1.0 if x < 0 else x


_CONSTANT_UNARY: dict[str, Callable[[float], float]] = {
    "neg": lambda x: -x, "cos": math.cos, "sin": math.sin, "abs": abs, "sign": _sign,
    "sqrt": lambda x: math.sqrt(x) if x >= 0 else math.nan,
}


def _divide(a: float, b: float) -> float:
    """a / b in IEEE arithmetic (Python raises on a zero divisor)."""
    if b != 0:
        return a / b
    return math.nan if a == 0 or math.isnan(a) else math.copysign(math.inf, a) * math.copysign(1.0, b)


_CONSTANT_BINARY: dict[str, Callable[[float, float], float]] = {
    "add": lambda a, b: a + b, "sub": lambda a, b: a - b, "mul": lambda a, b: a * b,
    "div": _divide, "max": lambda a, b: b if b > a else a,
}


class Value:
    """A number known only at run time, inside one :class:`Program`; arithmetic on it records operations."""

    __slots__ = ("index", "program")
    __array_ufunc__ = None      # numpy scalars and arrays defer to the operators below

    def __init__(self, program: Program, index: int) -> None:
        self.program = program
        self.index = index

    def __add__(self, other: Operand) -> Operand:
        return self.program.binary("add", self, other)

    def __radd__(self, other: Operand) -> Operand:
        return self.program.binary("add", other, self)

    def __sub__(self, other: Operand) -> Operand:
        return self.program.binary("sub", self, other)

    def __rsub__(self, other: Operand) -> Operand:
        return self.program.binary("sub", other, self)

    def __mul__(self, other: Operand) -> Operand:
        return self.program.binary("mul", self, other)

    def __rmul__(self, other: Operand) -> Operand:
        return self.program.binary("mul", other, self)

    def __truediv__(self, other: Operand) -> Operand:
        return self.program.binary("div", self, other)

    def __rtruediv__(self, other: Operand) -> Operand:
        return self.program.binary("div", other, self)

    def __neg__(self) -> Operand:
        return self.program.unary("neg", self)

    def __pos__(self) -> Value:
        return self

    def __abs__(self) -> Operand:
        return self.program.unary("abs", self)

    def __gt__(self, other: Operand) -> Condition:
        return Condition(self.program, ">", self, other)

    def __lt__(self, other: Operand) -> Condition:
        return Condition(self.program, "<", self, other)

    def __ge__(self, other: Operand) -> Condition:
        return Condition(self.program, ">=", self, other)

    def __le__(self, other: Operand) -> Condition:
        return Condition(self.program, "<=", self, other)

    def __eq__(self, other: object) -> Condition:       # type: ignore[override]
        return Condition(self.program, "==", self, other)      # type: ignore[arg-type]

    def __ne__(self, other: object) -> Condition:       # type: ignore[override]
        return Condition(self.program, "!=", self, other)      # type: ignore[arg-type]

    __hash__ = object.__hash__

    def __bool__(self) -> bool:
        raise TracingError(f"{self.program.name}: {_caller()}: the truth value of a traced value decides a branch "
                           "on run-time data, which a generated kernel cannot take")

    def __repr__(self) -> str:
        return f"Value({self.program.nodes[self.index]})"


class Condition:
    """``a OP b`` with a traced value: see the module docstring for its truth value.

    ``status`` is that of the innermost ``assuming`` block open when it was made (None: none was)."""

    __slots__ = ("a", "b", "op", "program", "status")

    def __init__(self, program: Program, op: str, a: Operand, b: Operand) -> None:
        self.program, self.op, self.a, self.b = program, op, a, b
        statuses = getattr(_ACTIVE, "statuses", None)
        self.status: int | None = statuses[-1] if statuses else None

    def __bool__(self) -> bool:
        where = f"{self.program.name}: {_caller()}: "
        if self.status is None:
            raise TracingError(where + f"a comparison of traced values ({self.op}) decides a branch on run-time data; "
                               "a generated kernel has no branches: write it branch-free (max, abs, sign), or make "
                               "the comparison inside `with assuming(STATUS):` (the kernel then returns STATUS "
                               "when it fails)")
        if self.op not in (">", "<"):
            raise TracingError(where + f"only > and < can be assumed, not {self.op}")
        a, b = (self.a, self.b) if self.op == ">" else (self.b, self.a)
        self.program.assumptions.append((a, b, self.status))
        return True


def _key(x: Operand) -> object:
    return x.index if isinstance(x, Value) else ("c", float(x))


class Program:
    """The operations recorded so far: nodes ``(op, *operands)``, inputs, outputs and checks.

    A node's operands are Values or floats; an input node is ``("in", array, index)``.
    """

    def __init__(self, name: str = "program") -> None:
        self.name = name                                     # what error messages call it
        self.nodes: list[tuple] = []
        self._known: dict[tuple, Value] = {}
        self.inputs: dict[str, tuple[int, bool]] = {}       # name -> (size, one value per sample)
        self.outputs: dict[str, list[Operand]] = {}
        self.checks: list[Operand] = []                      # must be finite
        self.assumptions: list[tuple[Operand, Operand, int]] = []  # (a, b, status): a > b, else status

    def _node(self, key: tuple, node: tuple) -> Value:
        value = self._known.get(key)
        if value is None:
            value = self._known[key] = Value(self, len(self.nodes))
            self.nodes.append(node)
        return value

    def input(self, array: str, size: int, per_sample: bool = True) -> list[Value]:
        """Values for ``array[0..size-1]``, read at run time (``per_sample`` False: the same for every sample)."""
        self.inputs[array] = (size, per_sample)
        return [self._node(("in", array, i), ("in", array, i)) for i in range(size)]

    def unary(self, op: str, a: Operand) -> Operand:
        if not isinstance(a, Value):
            return _CONSTANT_UNARY[op](float(a))
        if op == "neg" and self.nodes[a.index][0] == "neg":
            return self.nodes[a.index][1]
        return self._node((op, a.index), (op, a))

    def binary(self, op: str, a: Operand, b: Operand) -> Operand:
        if not isinstance(a, Value) and not isinstance(b, Value):
            return _CONSTANT_BINARY[op](float(a), float(b))
        folded = self._fold(op, a, b)
        if folded is not None:
            return folded
        if op in COMMUTATIVE and (not isinstance(a, Value) or (isinstance(b, Value) and b.index < a.index)):
            a, b = b, a
        return self._node((op, _key(a), _key(b)), (op, a, b if isinstance(b, Value) else float(b)))

    def _fold(self, op: str, a: Operand, b: Operand) -> Operand | None:
        """The result when one operand is a structural 0, 1 or -1 (or both are the same value), else None."""
        ca = None if isinstance(a, Value) else float(a)
        cb = None if isinstance(b, Value) else float(b)
        if op == "add":
            return b if ca == 0.0 else a if cb == 0.0 else None
        if op == "sub":
            if cb == 0.0:
                return a
            if ca == 0.0:
                return self.unary("neg", b)
            return 0.0 if isinstance(a, Value) and isinstance(b, Value) and a.index == b.index else None
        if op == "mul":
            for c, other in ((ca, b), (cb, a)):
                if c == 0.0:
                    return 0.0
                if c == 1.0:
                    return other
                if c == -1.0:
                    return self.unary("neg", other)
            return None
        if op == "div":
            return 0.0 if ca == 0.0 else a if cb == 1.0 else self.unary("neg", a) if cb == -1.0 else None
        return None

    def raw(self, op: str, a: Operand, b: Operand) -> Value:
        """A node recorded as written, not folded (the guards of :meth:`finish`)."""
        return self._node(("raw", op, _key(a), _key(b)), (op, a, b))

    def output(self, name: str, values: list[Operand]) -> None:
        self.outputs[name] = [v if isinstance(v, Value) else float(v) for v in values]

    def finish(self, name: str, doc: str = "") -> Listing:
        """The live part of the program, temporaries numbered in order (see the module docstring)."""
        roots = [v for vs in self.outputs.values() for v in vs] + list(self.checks) + \
            [x for a, b, _ in self.assumptions for x in (a, b)]
        live = self._live(roots)
        unreached = [i for i, node in enumerate(self.nodes) if node[0] == "in" and i not in live]
        checks = list(self.checks)
        if unreached:
            guard: Operand = self.raw("mul", 0.0, Value(self, unreached[0]))
            for i in unreached[1:]:
                guard = self.raw("add", guard, self.raw("mul", 0.0, Value(self, i)))
            checks.append(guard)
            live = self._live(roots + [guard])
        number = {index: k for k, index in enumerate(sorted(live))}

        def ref(x: Operand) -> Ref:
            return number[x.index] if isinstance(x, Value) else float(x)

        statements = []
        for index in sorted(live):
            op, *args = self.nodes[index]
            statements.append((op, tuple(args) if op == "in" else tuple(ref(a) for a in args)))
        return Listing(name, doc, dict(self.inputs), {k: [ref(v) for v in vs] for k, vs in self.outputs.items()},
                       statements, [ref(c) for c in checks], [(ref(a), ref(b), s) for a, b, s in self.assumptions])

    def _live(self, roots: list[Operand]) -> set[int]:
        live: set[int] = set()
        stack = [r.index for r in roots if isinstance(r, Value)]
        while stack:
            index = stack.pop()
            if index in live:
                continue
            live.add(index)
            node = self.nodes[index]
            if node[0] != "in":
                stack.extend(a.index for a in node[1:] if isinstance(a, Value))
        return live


@dataclass
class Listing:
    """A finished program: what the printers print and the emitter compiles.

    ``statements[k]`` assigns temporary ``k``: ``(op, operands)``, operands temporaries (int) or
    constants (float); an input is ``("in", (array, index))``.  ``inputs`` maps each input array
    to (size, per_sample); ``outputs`` each output array to its flat, row-major entries;
    ``checks`` must be finite (else NONFINITE); ``assumptions`` (a, b, status) must satisfy a > b (else the
    first failing one's status, before any check).
    """

    name: str
    doc: str
    inputs: dict[str, tuple[int, bool]]
    outputs: dict[str, list[Ref]]
    statements: list[tuple[str, tuple]] = field(default_factory=list)
    checks: list[Ref] = field(default_factory=list)
    assumptions: list[tuple[Ref, Ref, int]] = field(default_factory=list)

    @property
    def operations(self) -> int:
        """Arithmetic operations and calls (input reads not counted)."""
        return sum(1 for op, _ in self.statements if op != "in")

    def unchecked(self) -> Listing:
        """The program without its finiteness checks (and what only they need: the guards of
        :meth:`Program.finish`), temporaries renumbered: for code that returns no status (C)."""
        needed = {x for values in self.outputs.values() for x in values if isinstance(x, int)}
        needed |= {x for a, b, _ in self.assumptions for x in (a, b) if isinstance(x, int)}
        for k in range(len(self.statements) - 1, -1, -1):
            op, args = self.statements[k]
            if k in needed and op != "in":
                needed.update(a for a in args if isinstance(a, int))
        number = {k: i for i, k in enumerate(sorted(needed))}

        def ref(x: Ref) -> Ref:
            return number[x] if isinstance(x, int) else x

        statements = [(op, args if op == "in" else tuple(ref(a) for a in args))
                      for k, (op, args) in enumerate(self.statements) if k in needed]
        outputs = {name: [ref(v) for v in values] for name, values in self.outputs.items()}
        return Listing(self.name, self.doc, dict(self.inputs), outputs, statements, [],
                       [(ref(a), ref(b), s) for a, b, s in self.assumptions])
