"""The robot's kernels as C99: a header ``NAME.h`` and a source ``NAME.c`` for a controller to link.

The programs are those the specialised robot runs (:mod:`nedyn.unrolled.tracing`: the recursion
unrolled over the bodies, the model's numbers folded in); this module prints them as C, one
``const double`` per temporary.  The code allocates nothing, has fixed sizes, and needs only
``<math.h>`` (``sin``, ``cos``, ``sqrt``, ``fabs``, ``NAN``).  Arrays are row-major, SI units,
vectors in world axes, joints in the model's order (listed in the header).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from nedyn.kernels import crba, rne_lanes
from nedyn.kernels.spec import KernelSpec
from nedyn.literals import c_identifier, c_literal
from nedyn.unrolled.c_names import FUNCTIONS, check_prefix
from nedyn.unrolled.generated import content_key
from nedyn.unrolled.program import Listing, Ref
from nedyn.unrolled.python_source import constant
from nedyn.unrolled.tracing import snapped, trace

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

_IN = {"q": "joint positions (rad, m)", "qd": "joint velocities (rad/s, m/s)",
       "qdd": "joint accelerations (rad/s^2, m/s^2)", "tau": "joint torques (N m) and forces (N)"}
# C function -> (the kernel it prints, its states held at zero, its outputs' C names, what it does); the
# inputs are the kernel's states that are not held at zero (the KernelSpec declares them)
_FUNCTIONS: dict[str, tuple[KernelSpec, tuple[str, ...], tuple[str, ...], str]] = {
    "inverse_dynamics": (rne_lanes.TORQUES, (), ("tau",),
                         "Joint torques and forces tau (N m, N) for the motion (q, qd, qdd), gravity, friction and "
                         "armature included."),
    "joint_loads": (rne_lanes.LOADS, (), ("tau", "force", "moment"),
                    "tau as NAME_inverse_dynamics, and the wrench the parent body exerts on body i through joint i: "
                    "force[3i..3i+2] (N) and moment[3i..3i+2] (N m, about joint i's origin), world axes."),
    "mass_matrix": (crba.MASS_MATRIX, (), ("M",),
                    "Joint-space inertia matrix M (n x n, row-major; kg m^2, kg m, kg), armature on the diagonal."),
    "gravity_torques": (rne_lanes.TORQUES, ("qd", "qdd"), ("g",),
                        "Torques g(q) (N m, N) that hold the robot still against gravity."),
    "nonlinear_effects": (rne_lanes.TORQUES, ("qdd",), ("h",),
                          "Torques at zero acceleration h = C(q, qd) qd + g(q) + friction(qd) (N m, N)."),
    "forward_dynamics": (crba.FORWARD, (), ("qdd",),
                         "Joint accelerations qdd (rad/s^2, m/s^2) under the torques tau; all NAN when the mass "
                         "matrix is singular (a joint that moves no mass and no armature)."),
}
_OUT = {"tau": "joint torques (N m, N)", "force": "n x 3 joint forces (N)", "moment": "n x 3 joint moments (N m)",
        "M": "n x n mass matrix", "g": "gravity torques (N m, N)", "h": "nonlinear effects (N m, N)",
        "qdd": "joint accelerations (rad/s^2, m/s^2)"}


def _operand(x: Ref) -> str:
    if isinstance(x, int):
        return f"x{x}"
    return {"nan": "NAN", "inf": "INFINITY", "-inf": "(-INFINITY)"}.get(constant(x), constant(x))


def _expression(op: str, args: tuple) -> str:
    a = [_operand(x) for x in args] if op != "in" else []
    if op == "in":
        return f"{args[0]}[{args[1]}]"
    simple = {"add": "{0} + {1}", "sub": "{0} - {1}", "mul": "{0} * {1}", "div": "{0} / {1}", "neg": "-{0}",
              "cos": "cos({0})", "sin": "sin({0})", "sqrt": "sqrt({0})", "abs": "fabs({0})",
              "sign": "({0} > 0.0 ? 1.0 : ({0} < 0.0 ? -1.0 : {0}))", "max": "({1} > {0} ? {1} : {0})"}
    return simple[op].format(*a)


def _stores(name: str, listing: Listing, outputs: Sequence[str]) -> list[str]:
    """Assignments of the program's outputs to the C output arrays."""
    if name == "joint_loads":
        lines = [f"    tau[{i}] = {_operand(x)};" for i, x in enumerate(listing.outputs["tau"])]
        for k, x in enumerate(listing.outputs["loads"]):
            i, j = divmod(k, 6)
            lines.append(f"    {'force' if j < 3 else 'moment'}[{3 * i + j % 3}] = {_operand(x)};")
        return lines
    (values,) = listing.outputs.values()
    return [f"    {outputs[0]}[{i}] = {_operand(x)};" for i, x in enumerate(values)]


def function_source(prefix: str, name: str, listing: Listing, n: int) -> tuple[str, str]:
    """(declaration, definition) of one C function."""
    spec, zero, outputs, doc = _FUNCTIONS[name]
    inputs = tuple(s for s in spec.states if s not in zero)
    params = ", ".join([f"const double *{p}" for p in inputs] + [f"double *{p}" for p in outputs])
    signature = f"void {prefix}_{name}({params})"
    what = "; ".join([f"{p}: {_IN[p]}, {n}" for p in inputs] + [f"{p}: {_OUT[p]}" for p in outputs])
    declaration = f"/* {doc.replace('NAME', prefix)}\n   {what}. */\n{signature};\n"
    body = [f"{signature}", "{"]
    used = {args[0] for op, args in listing.statements if op == "in"}
    body += [f"    (void){p};" for p in inputs if p not in used]
    body += [f"    const double x{k} = {_expression(op, args)};" for k, (op, args) in enumerate(listing.statements)]
    if listing.assumptions:
        tests = " || ".join(f"!({_operand(a)} > {_operand(b)})" for a, b, _ in listing.assumptions)
        body += [f"    if ({tests}) {{          /* a pivot of M = L^T L is not positive: singular */",
                 f"        for (int i = 0; i < {n}; ++i) {outputs[0]}[i] = NAN;", "        return;", "    }"]
    body += _stores(name, listing, outputs) + ["}"]
    return declaration, "\n".join(body) + "\n"


def c_sources(robot: Robot, prefix: str | None = None, functions: Sequence[str] | None = None,
              snap: float = 1e-12) -> dict[str, str]:
    """{``NAME.h``: header, ``NAME.c``: source} of the robot's kernels (see :func:`nedyn.codegen`)."""
    prefix = c_identifier(robot.name) if prefix is None else check_prefix(prefix)
    names = list(FUNCTIONS) if functions is None else list(functions)
    unknown = [f for f in names if f not in FUNCTIONS]
    if unknown or not names:
        raise ValueError(f"functions: unknown {unknown[0]!r}; expected some of {', '.join(FUNCTIONS)}" if unknown
                         else f"functions: expected at least one of {', '.join(FUNCTIONS)}")
    model = robot.compiled.array
    folded = snapped(model, snap)
    key = content_key(model, snap)
    n = robot.n
    joints = "\n".join(f"     {i:3d}  {c_literal(b.joint)} ({b.joint_type})" for i, b in enumerate(robot.bodies))
    head = (f"/* {prefix}.h: the dynamics of robot {c_literal(robot.name)} ({n} joints), generated by nedyn\n"
            f"   (model content {key}, snap tolerance {snap!r}).  Do not edit; regenerate with `nedyn codegen`.\n\n"
            "   Units: SI (rad, m, s, kg, N, N m); arrays row-major; vectors in world (base) axes; gravity is\n"
            "   the model's.  No allocation, fixed sizes; the source needs only <math.h>.  Joints, in order:\n"
            f"{joints}\n*/\n")
    guard = f"NEDYN_{prefix.upper()}_H"
    declarations, definitions = [], []
    for name in dict.fromkeys(names):
        spec, zero, _, _ = _FUNCTIONS[name]
        world = (True,) * len(spec.flags)       # joint loads in world axes
        listing = trace(spec, folded, world, zero, name).unchecked()
        declaration, definition = function_source(prefix, name, listing, n)
        declarations.append(declaration)
        definitions.append(definition)
    header = (head + f"#ifndef {guard}\n#define {guard}\n\n#define {prefix}_DOF {n}\n\n#ifdef __cplusplus\n"
              'extern "C" {\n#endif\n\n' + "\n".join(declarations) + '\n#ifdef __cplusplus\n}\n#endif\n\n#endif\n')
    source = (f"/* {prefix}.c: generated by nedyn from robot {c_literal(robot.name)} (model content {key}); "
              f"see {prefix}.h. */\n#include <math.h>\n\n#include \"{prefix}.h\"\n\n" + "\n".join(definitions))
    return {f"{prefix}.h": header, f"{prefix}.c": source}
