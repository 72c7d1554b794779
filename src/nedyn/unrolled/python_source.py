"""A program as numba-compatible Python, and back: the form the generated module stores.

:func:`python_function` prints a :class:`~nedyn.unrolled.program.Listing` as a plain Python
function of 1-D arrays (multi-dimensional outputs flat, row-major), one assignment per temporary::

    def inverse_dynamics(q, qd, qdd, tau):
        x0 = q[0]
        x1 = cos(x0)
        x2 = x1 * 0.0891
        tau[0] = x2
        if not isfinite(x2):
            return 1
        return 0

It runs as it stands under Python or ``numba.njit`` (with ``cos, sin, sqrt, isfinite`` from math and
``sign`` from numpy); nedyn compiles the Listing itself through LLVM instead (:mod:`nedyn.unrolled.llvm`),
so the text is the program's printout.  :func:`read_programs` reads a module's printouts back into
Listings, once, when a module comes from the cache (the Listings are not stored otherwise): what is
compiled then is what the file says.
The status it returns: the one an assumption (``if not a > b: return 2``) declares when it fails,
1 for a non-finite checked value, else 0.
"""

from __future__ import annotations

import ast
import math

from nedyn.unrolled.program import BINARY, UNARY, Listing, Ref

_OPERATORS = {"add": "+", "sub": "-", "mul": "*", "div": "/"}
_CALLS = {"cos", "sin", "sqrt", "abs", "sign", "max"}
_AST_OPERATORS = {ast.Add: "add", ast.Sub: "sub", ast.Mult: "mul", ast.Div: "div"}


def constant(x: float) -> str:
    """A float as Python source that reads back exactly."""
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))


def _operand(x: Ref) -> str:
    return f"x{x}" if isinstance(x, int) else constant(x)


def _expression(op: str, args: tuple) -> str:
    if op == "in":
        return f"{args[0]}[{args[1]}]"
    if op == "neg":
        return f"-{_operand(args[0])}"
    if op in _OPERATORS:
        return f"{_operand(args[0])} {_OPERATORS[op]} {_operand(args[1])}"
    return f"{op}({', '.join(_operand(a) for a in args)})"


def python_function(listing: Listing) -> str:
    """The program as the source of one Python function (see the module docstring)."""
    params = ", ".join(list(listing.inputs) + list(listing.outputs))
    lines = [f"def {listing.name}({params}):",
             f'    """{listing.doc[:1].upper() + listing.doc[1:]} ({listing.operations} operations)."""']
    lines += [f"    x{k} = {_expression(op, args)}" for k, (op, args) in enumerate(listing.statements)]
    lines += [f"    {name}[{i}] = {_operand(x)}" for name, values in listing.outputs.items()
              for i, x in enumerate(values)]
    for a, b, status in listing.assumptions:
        lines += [f"    if not {_operand(a)} > {_operand(b)}:", f"        return {status}"]
    for x in listing.checks:
        lines += [f"    if not isfinite({_operand(x)}):", "        return 1"]
    lines.append("    return 0")
    return "\n".join(lines) + "\n"


def _read_operand(node: ast.expr, names: dict[str, int]) -> Ref:
    if isinstance(node, ast.Name):
        if node.id in ("nan", "inf"):
            return float(node.id)
        return names[node.id]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and isinstance(node.operand, ast.Name):
        return -float(node.operand.id)      # -inf
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
        return float(node.value)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and isinstance(node.operand, ast.Constant) \
            and isinstance(node.operand.value, (int, float)):
        return -float(node.operand.value)
    raise ValueError(f"not an operand of a generated program: {ast.unparse(node)}")


def _read_value(node: ast.expr, names: dict[str, int]) -> tuple[str, tuple]:
    """(op, operands) of the right-hand side of an assignment."""
    if isinstance(node, ast.Subscript):
        return "in", (node.value.id, node.slice.value)            # type: ignore[attr-defined]
    if isinstance(node, ast.BinOp):
        return _AST_OPERATORS[type(node.op)], (_read_operand(node.left, names), _read_operand(node.right, names))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return "neg", (_read_operand(node.operand, names),)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _CALLS:
        return node.func.id, tuple(_read_operand(a, names) for a in node.args)
    raise ValueError(f"not a statement of a generated program: {ast.unparse(node)}")


def read_function(source: str, uniform: tuple[str, ...] = ()) -> Listing:
    """The Listing a :func:`python_function` text describes (``uniform``: its inputs that are the same
    for every sample of a batch).  ValueError for anything else."""
    (function,) = ast.parse(source).body
    if not isinstance(function, ast.FunctionDef):
        raise ValueError("a generated program is one function")
    return _read(function, uniform)


def read_programs(module_text: str, uniform: dict[str, tuple[str, ...]]) -> dict[str, Listing]:
    """{name: Listing} of every program a generated module's text holds (its functions without a decorator);
    ``uniform``: each program's inputs that are the same for every sample."""
    return {node.name: _read(node, uniform.get(node.name, ())) for node in ast.parse(module_text).body
            if isinstance(node, ast.FunctionDef) and not node.decorator_list}


def _read(function: ast.FunctionDef, uniform: tuple[str, ...]) -> Listing:
    names: dict[str, int] = {}
    statements: list[tuple[str, tuple]] = []
    sizes: dict[str, int] = {}
    outputs: dict[str, list[Ref]] = {}
    checks: list[Ref] = []
    assumptions: list[tuple[Ref, Ref, int]] = []
    for node in function.body:
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
            op, args = _read_value(node.value, names)
            if op == "in":
                sizes[args[0]] = max(sizes.get(args[0], 0), args[1] + 1)
            elif op not in UNARY + BINARY:
                raise ValueError(f"unknown operation {op}")
            names[node.targets[0].id] = len(statements)
            statements.append((op, args))
        elif isinstance(node, ast.Assign):
            target = node.targets[0]
            outputs.setdefault(target.value.id, []).append(_read_operand(node.value, names))  # type: ignore
        elif isinstance(node, ast.If):
            test = node.test.operand                                                # type: ignore[attr-defined]
            if isinstance(test, ast.Compare):
                status = node.body[0].value.value                                  # type: ignore[attr-defined]
                assumptions.append((_read_operand(test.left, names), _read_operand(test.comparators[0], names),
                                    int(status)))
            else:
                checks.append(_read_operand(test.args[0], names))
    params = [a.arg for a in function.args.args]
    inputs = {name: (sizes.get(name, 0), name not in uniform) for name in params if name not in outputs}
    doc = ast.get_docstring(function) or ""
    return Listing(function.name, doc, inputs, outputs, statements, checks, assumptions)
