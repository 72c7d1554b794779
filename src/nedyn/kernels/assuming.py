"""``with assuming(STATUS):`` -- the one place a kernel's comparison may become a run-time assumption.

The generic kernels branch on run-time values freely.  The generated kernels cannot: the tracer
(:mod:`nedyn.unrolled.tracing`) runs a kernel's source once, on placeholders, and a branch on a
placeholder has no answer then.  A comparison made inside this block is the exception: the tracer
takes it as holding, and the generated kernel returns ``STATUS`` at run time when it does not
(:mod:`nedyn.unrolled.program`).  Anywhere else a comparison of traced values is an error at
generation, naming the kernel and the line.

For the generic kernels the block is nothing: numba compiles its body in place (the ``with``
statement is removed from the function's IR before typing), and plain Python (numba's JIT off)
runs it as an empty context manager.  Keep the block to the comparison itself::

    with assuming(SINGULAR):
        positive = mass[k, k] > PIVOT_RTOL * scale
    if not positive:
        return SINGULAR
"""

from __future__ import annotations

from typing import Any

from numba.core import ir
from numba.core.withcontexts import WithContext


class _InPlace:
    """What numba records of a block compiled in place: its ``lifted`` entries must say they can be cached
    (the compiled function is), where they are and that they have no overloads of their own."""

    can_cache = True

    def __init__(self, line: int) -> None:
        self.line = line
        self.overloads: dict[Any, Any] = {}

    def get_source_location(self) -> int:
        return self.line


class _Assuming(WithContext):
    """The block's context manager (see the module docstring): ``assuming(status)`` is itself."""

    def __call__(self, status: int) -> _Assuming:
        return self

    def __enter__(self) -> _Assuming:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def mutate_with_body(self, func_ir: Any, blocks: Any, blk_start: int, blk_end: int, body_blocks: Any,
                         dispatcher_factory: Any, extra: Any) -> _InPlace:
        """Numba's hook: keep the body where it is, drop the ``with`` and the manager's value (untypable)."""
        head = blocks[blk_start]
        head.body = [stmt for stmt in head.body if not isinstance(stmt, ir.EnterWith)]
        mine = []
        for block in func_ir.blocks.values():
            for stmt in block.body:
                if isinstance(stmt, ir.Assign) and self._is_mine(func_ir, stmt.value):
                    mine.append(stmt)
        for stmt in mine:
            stmt.value = ir.Const(None, stmt.loc)
        return _InPlace(head.loc.line)

    def _is_mine(self, func_ir: Any, value: Any) -> bool:
        """The global ``assuming`` or a call of it."""
        if isinstance(value, ir.Expr) and value.op == "call":
            try:
                value = func_ir.get_definition(value.func)
            except KeyError:        # a callee defined more than once: not a global
                return False
        return isinstance(value, ir.Global) and value.value is self


assuming = _Assuming()
