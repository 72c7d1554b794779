"""Text, LaTeX and Markdown layouts of :class:`~nedyn.symbolic.EquationsOfMotion`, as in a textbook:
the matrix form with the H (inertia), h (centripetal), c (Coriolis) and gamma (gravity) blocks,
then each term."""

from __future__ import annotations

from . import algebra

_NAMES = {"newton-euler": "Newton-Euler", "lagrange": "Lagrange-Euler"}


def _clip(expr):
    return algebra.brief(expr)


def _pairs_text(eom, latex=False):
    if latex:
        return ", ".join(f"\\dot{{\\theta}}_{{{j + 1}}}\\dot{{\\theta}}_{{{k + 1}}}" for j, k in eom.pairs)
    return ", ".join(f"θ̇{j + 1}θ̇{k + 1}" for j, k in eom.pairs)


def matrix_form_text(eom):
    n = eom.n
    rates2 = ", ".join(f"θ̇{i + 1}²" for i in range(n))
    line = f"τ = H(θ) θ̈ + h(θ) [{rates2}]"
    if eom.pairs:
        line += f" + c(θ) [{_pairs_text(eom)}]"
    line += " + γ(θ)"
    if any(f != 0 for f in eom.friction):
        line += " + friction(θ̇)"
    return line


def eom_text(eom, steps=False):
    head = f"Equations of motion of {eom.robot.name} ({_NAMES[eom.method]})"
    lines = [head, "=" * len(head)]
    if steps:
        lines += [eom.link_equations.text(), ""]
    lines += ["Closed form:", "  " + matrix_form_text(eom), ""]
    if not eom.simplified:
        return "\n".join(lines + _program_lines(eom, algebra.text))
    for name, label, _, expr in eom.entries():
        lines.append(f"  {label} = {_clip(expr)}")
    if any(f != 0 for f in eom.friction):
        for i, f in enumerate(eom.friction):
            lines.append(f"  friction{i + 1} = {algebra.text(f)}")
    return "\n".join(lines)


def _program_lines(eom, show, latex=False):
    """The torques of a large (unsimplified) derivation as their CSE program, one line per temporary."""
    from .codegen import program

    replacements, reduced, _ = program(eom)
    ops = sum(__import__("sympy").count_ops(e) for e in [r for _, r in replacements] + reduced)
    tau = (lambda i: f"\\tau_{{{i + 1}}}") if latex else (lambda i: f"τ{i + 1}")
    out = [f"  ({eom.n} joints: the entries are not expanded; the torques after common-subexpression "
           f"elimination, {ops} operations; .M, .gravity, ... give each term)"]
    out += [f"  {show(lhs)} = {show(rhs)}" for lhs, rhs in replacements]
    out += [f"  {tau(i)} = {show(e)}" for i, e in enumerate(reduced)]
    return out


def _bmatrix(rows):
    return "\\begin{bmatrix}" + " \\\\ ".join(" & ".join(r) for r in rows) + "\\end{bmatrix}"


def matrix_form_latex(eom):
    n = eom.n
    tau = _bmatrix([[f"\\tau_{{{i + 1}}}"] for i in range(n)])
    H = _bmatrix([[f"H_{{{i + 1}{k + 1}}}" for k in range(n)] for i in range(n)])
    h = _bmatrix([[f"h_{{{i + 1}{k + 1}}}" for k in range(n)] for i in range(n)])
    acc = _bmatrix([[f"\\ddot{{\\theta}}_{{{i + 1}}}"] for i in range(n)])
    sq = _bmatrix([[f"\\dot{{\\theta}}_{{{i + 1}}}^2"] for i in range(n)])
    out = (f"{tau} = \\underbrace{{{H}}}_{{\\text{{inertia}}}} {acc}"
           f" + \\underbrace{{{h}}}_{{\\text{{centripetal}}}} {sq}")
    if eom.pairs:
        c = _bmatrix([[f"c_{{{i + 1}{m + 1}}}" for m in range(len(eom.pairs))] for i in range(n)])
        prods = _bmatrix([[f"\\dot{{\\theta}}_{{{j + 1}}}\\dot{{\\theta}}_{{{k + 1}}}"] for j, k in eom.pairs])
        out += f" + \\underbrace{{{c}}}_{{\\text{{Coriolis}}}} {prods}"
    gamma = _bmatrix([[f"\\gamma_{{{i + 1}}}"] for i in range(n)])
    out += f" + \\underbrace{{{gamma}}}_{{\\text{{gravity}}}}"
    return out


def _label_latex(label):
    sym, idx = label[0], label[1:]
    return {"H": "H", "h": "h", "c": "c", "γ": "\\gamma"}[sym] + f"_{{{idx}}}"


def _clip_latex(expr):
    return algebra.brief(expr, algebra.latex).replace("(more", "\\text{(more").replace(".code())", ".code())}")


def eom_latex(eom, steps=False):
    rows = []
    if steps:
        le = eom.link_equations
        for b in le.balances:
            rows += [f"\\text{{link {b.link}:}}\\quad {b.force_latex}", f"\\qquad {b.moment_latex}"]
        for e in le.eliminations:
            rows += [f"\\text{{link {e.link}:}}\\quad {e.latex}",
                     f"\\qquad \\tau_{{{e.link}}} = {_clip_latex(e.tau)}"]
    rows.append(matrix_form_latex(eom))
    if not eom.simplified:
        rows += [r.replace(" = ", " &= ", 1) for r in _program_lines(eom, algebra.latex, latex=True)[1:]]
        return "\\begin{aligned}\n& " + " \\\\\n".join(rows) + "\n\\end{aligned}"
    for name, label, _, expr in eom.entries():
        rows.append(f"{_label_latex(label)} &= {_clip_latex(expr)}")
    return "\\begin{aligned}\n& " + " \\\\\n".join(rows) + "\n\\end{aligned}"


def eom_markdown(eom, steps=False):
    lines = [f"## Equations of motion of {eom.robot.name} ({_NAMES[eom.method]})", ""]
    if steps:
        le = eom.link_equations
        lines += ["### Newton-Euler balance of each link (base frame)", ""]
        for b in le.balances:
            lines += [f"- link {b.link}: ${b.force_latex}$", f"  and ${b.moment_latex}$"]
        lines += ["", "### Eliminating the reaction forces, from the tip to the base", ""]
        for e in le.eliminations:
            lines += [f"- link {e.link}: ${e.latex}$", f"  gives $\\tau_{{{e.link}}} = "
                      f"{_clip_latex(e.tau)}$"]
        lines.append("")
    lines += ["### Closed form", "", "$$" + matrix_form_latex(eom) + "$$", ""]
    if eom.pairs:
        lines += [f"Coriolis columns: {', '.join(f'({j + 1},{k + 1})' for j, k in eom.pairs)}.", ""]
    if not eom.simplified:
        return "\n".join(lines + ["```"] + _program_lines(eom, algebra.text) + ["```"]) + "\n"
    for name, label, _, expr in eom.entries():
        lines.append(f"- ${_label_latex(label)} = {_clip_latex(expr)}$")
    return "\n".join(lines) + "\n"
