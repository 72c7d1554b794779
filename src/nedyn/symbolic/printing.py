"""Text, LaTeX and Markdown layouts of :class:`~nedyn.symbolic.EquationsOfMotion`, as in a textbook:
the matrix form with the H (inertia), h (centripetal), c (Coriolis) and gamma (gravity) blocks,
each torque as the sum of those terms, then every term.

The LaTeX is kept to what both TeX and matplotlib's mathtext typeset (matrices as bracketed
``\\substack`` columns, labels by ``\\underset``), so every line renders without a TeX
installation too; the ``standalone`` document is for pdflatex and lualatex instead: amsmath's
``bmatrix`` (text-size matrices), headings with their math in math mode, ASCII source, and long
equations broken at their top-level + and - onto aligned lines.  The Markdown puts each equation
in a fenced ``math`` block, which code-hosting
sites render without markdown mangling the backslashes and underscores.
"""

from __future__ import annotations

import itertools

import sympy as sp

from nedyn.symbolic import algebra

_NAMES = {"newton-euler": "Newton-Euler", "lagrange": "Lagrange-Euler"}

# The terms' names as printed, and the other names `check` accepts for them (1-based, as the lecture)
SECTIONS = {
    "M": ("Inertia matrix H (symmetric)", "the coefficient of θ̈k in τi"),
    "centripetal": ("Centripetal terms h_ij = h_ijj", "the coefficient of θ̇j² in τi"),
    "coriolis": ("Coriolis terms c_im = h_ijk", "the coefficient of θ̇jθ̇k (j < k, pair m) in τi"),
    "gravity": ("Gravity terms γ_i = G_i", "τi at rest"),
}
# the same headings for a LaTeX document: their math in math mode, the source ASCII
LATEX_HEADINGS = {"M": "Inertia matrix $H$ (symmetric)", "centripetal": "Centripetal terms $h_{ij} = h_{ijj}$",
                  "coriolis": "Coriolis terms $c_{im} = h_{ijk}$", "gravity": "Gravity terms $\\gamma_i = G_i$"}
# a document line's width, in characters of what is typeset (A4 landscape, 1.5 cm margins, 10 pt)
LINE_WIDTH = 120


def aliases(eom, name, label, index):
    """The other names of a term: h_ijj for h_ij, h_ijk for c_im, G_i for γ_i (1-based)."""
    i, k = index
    if name == "centripetal":
        return [f"h{i + 1}{k + 1}{k + 1}"]
    if name == "coriolis":
        j, kk = eom.pairs[k]
        return [f"h{i + 1}{j + 1}{kk + 1}"]
    if name == "gravity":
        return [f"G{i + 1}"]
    return []


# --- the torque as the sum of its terms ------------------------------------------------------------

def _factor(kind, idx, latex):
    if kind == "qdd":
        return f"\\ddot{{\\theta}}_{{{idx[0] + 1}}}" if latex else f"θ̈{idx[0] + 1}"
    if kind == "qd2":
        return f"\\dot{{\\theta}}_{{{idx[0] + 1}}}^{{2}}" if latex else f"θ̇{idx[0] + 1}**2"
    if kind == "qdqd":
        return (f"\\dot{{\\theta}}_{{{idx[0] + 1}}} \\dot{{\\theta}}_{{{idx[1] + 1}}}" if latex
                else f"θ̇{idx[0] + 1}*θ̇{idx[1] + 1}")
    return ""


def _join(parts):
    if not parts:
        return "0"
    out = parts[0]
    for p in parts[1:]:
        out += f" - {p[1:].lstrip()}" if p.startswith("-") else f" + {p}"
    return out


def grouped(expr, joints, latex=False):
    """A rigid-body torque written as the lecture groups it: the accelerations' terms, the squared
    rates', the rate products', then gravity, each coefficient collected (see :func:`algebra.rate_terms`)."""
    show = algebra.latex if latex else algebra.text
    parts = []
    for kind, idx, coeff in algebra.rate_terms(expr, joints):
        factor, shown = _factor(kind, idx, latex), show(coeff)
        if not factor:
            parts.append(shown)
        elif coeff == 1 or coeff == -1:
            parts.append(("-" if coeff == -1 else "") + factor)
        elif isinstance(coeff, sp.Add):
            parts.append(f"\\left({shown}\\right) {factor}" if latex else f"({shown})*{factor}")
        else:
            parts.append(f"{shown} {factor}" if latex else f"{shown}*{factor}")
    return _join(parts)


def _torque_names(eom, i, latex=False):
    """τ_i by the names of its terms, the zero ones left out: H11 θ̈1 + H12 θ̈2 + h12 θ̇2² + c11 θ̇1θ̇2 + γ1."""
    parts = []
    for name, label, (r, k), expr in eom.entries(full=True):
        if r != i or expr == 0:
            continue
        kind, idx = {"M": ("qdd", (k,)), "centripetal": ("qd2", (k,)), "coriolis": ("qdqd", eom.pairs[k] if
                                                                                      name == "coriolis" else ()),
                     "gravity": ("rest", ())}[name]
        sym = _label_latex(label) if latex else label
        factor = _factor(kind, idx, latex)
        parts.append(f"{sym} {factor}".strip() if latex else (f"{sym}*{factor}" if factor else sym))
    lhs = f"\\tau_{{{i + 1}}}" if latex else f"τ{i + 1}"
    return lhs, _join(parts)


# --- text --------------------------------------------------------------------------------------------

def _pairs_text(eom):
    return ", ".join(f"θ̇{j + 1}θ̇{k + 1}" for j, k in eom.pairs)


def matrix_form_text(eom):
    rates2 = ", ".join(f"θ̇{i + 1}²" for i in range(eom.n))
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
        lines += [(eom.link_equations if eom.method == "newton-euler" else eom.lagrange_steps).text(), ""]
    lines += ["Closed form:", "  " + matrix_form_text(eom)]
    if not eom.simplified:
        return "\n".join(lines + [""] + _program_lines(eom, algebra.text))
    lines += ["  {} = {}".format(*_torque_names(eom, i)) for i in range(eom.n)]
    section = None
    for name, label, index, expr in eom.entries():
        if name != section:
            section = name
            lines += [f"{SECTIONS[name][0]}, {SECTIONS[name][1]}:"]
        lines.append(f"  {' = '.join([label] + aliases(eom, name, label, index))} = {algebra.brief(expr)}")
    if any(f != 0 for f in eom.friction):
        lines.append("Friction:")
        lines += [f"  friction{i + 1} = {algebra.text(f)}" for i, f in enumerate(eom.friction)]
    return "\n".join(lines)


def _program_lines(eom, show, latex=False):
    """The torques of a large (unsimplified) derivation as their CSE program, one line per temporary."""
    from nedyn.symbolic.codegen import program

    replacements, reduced, _ = program(eom)
    ops = sum(sp.count_ops(e) for e in [r for _, r in replacements] + reduced)
    tau = (lambda i: f"\\tau_{{{i + 1}}}") if latex else (lambda i: f"τ{i + 1}")
    out = [f"  ({eom.n} joints: the entries are not expanded; the torques after common-subexpression "
           f"elimination, {ops} operations; .M, .gravity, ... give each term)"]
    out += [f"  {show(lhs)} = {show(rhs)}" for lhs, rhs in replacements]
    out += [f"  {tau(i)} = {show(e)}" for i, e in enumerate(reduced)]
    return out


# --- LaTeX ---------------------------------------------------------------------------------------

def _matrix(rows, document=False):
    """A bracketed matrix: ``\\substack`` columns (mathtext), or amsmath's ``bmatrix`` in a document."""
    if document:
        return "\\begin{bmatrix}" + " \\\\ ".join(" & ".join(r) for r in rows) + "\\end{bmatrix}"
    columns = zip(*rows, strict=True)
    return "\\left[" + "\\;".join("\\substack{" + " \\\\ ".join(c) + "}" for c in columns) + "\\right]"


def _column(entries, document=False):
    return _matrix([[e] for e in entries], document) if document else \
        "\\left[\\substack{" + " \\\\ ".join(entries) + "}\\right]"


def matrix_form_latex(eom, document=False):
    n = eom.n

    def column(entries):
        return _column(entries, document)

    def matrix(rows):
        return _matrix(rows, document)

    tau = column([f"\\tau_{{{i + 1}}}" for i in range(n)])
    H = matrix([[f"H_{{{i + 1}{k + 1}}}" for k in range(n)] for i in range(n)])
    h = matrix([[f"h_{{{i + 1}{k + 1}}}" for k in range(n)] for i in range(n)])
    acc = column([f"\\ddot{{\\theta}}_{{{i + 1}}}" for i in range(n)])
    sq = column([f"\\dot{{\\theta}}_{{{i + 1}}}^{{2}}" for i in range(n)])
    out = f"{tau} = \\underset{{\\text{{inertia}}}}{{{H}}} {acc} + \\underset{{\\text{{centripetal}}}}{{{h}}} {sq}"
    if eom.pairs:
        c = matrix([[f"c_{{{i + 1}{m + 1}}}" for m in range(len(eom.pairs))] for i in range(n)])
        prods = column([f"\\dot{{\\theta}}_{{{j + 1}}} \\dot{{\\theta}}_{{{k + 1}}}" for j, k in eom.pairs])
        out += f" + \\underset{{\\text{{Coriolis}}}}{{{c}}} {prods}"
    gamma = column([f"\\gamma_{{{i + 1}}}" for i in range(n)])
    return out + f" + \\underset{{\\text{{gravity}}}}{{{gamma}}}"


def _label_latex(label):
    sym, idx = label[0], label[1:]
    return {"H": "H", "h": "h", "c": "c", "γ": "\\gamma", "G": "G"}[sym] + f"_{{{idx}}}"


def clip_latex(expr):
    return algebra.brief(expr, algebra.latex).replace("(more", "\\text{(more").replace(".code())", ".code())}")


def _vector_latex(values):
    return "\\left[" + ",\\; ".join(clip_latex(v) for v in values) + "\\right]^{T}"


def _vector_rows(name, values, document):
    """``name &= [x, y, z]^T``; in a document a column, or one row per component where the column is too wide."""
    if not document:
        return [f"{name} &= {_vector_latex(values)}"]
    entries = [clip_latex(v) for v in values]
    if max(_width(e) for e in entries) + _width(name) + 8 <= LINE_WIDTH:
        return [f"{name} &= {_column(entries, document=True)}"]
    return [f"\\left({name}\\right)_{{{axis}}} &= {e}" for axis, e in zip("xyz", entries, strict=True)]


_KINEMATICS_LATEX = {"ω": "\\omega_{{{}}}", "c": "c_{{{}}}", "v_c": "v_{{c{}}}", "v̇_c": "\\dot{{v}}_{{c{}}}"}


def steps_latex(eom, document=False):
    """(heading, [equation rows "lhs & = rhs"]) of the per-link balances, kinematics and eliminations."""
    if eom.method != "newton-euler":
        return _lagrange_latex(eom)
    le = eom.link_equations
    balances = []
    for b in le.balances:
        balances += [f"\\text{{link {b.link}:}}\\quad & {b.force_latex}", f"& {b.moment_latex}"]
    kinematics = [row for k in le.kinematics for key, value in k.items() if key != "link"
                  for row in _vector_rows(_KINEMATICS_LATEX[key].format(k["link"]), value, document)]
    elims = []
    for e in le.eliminations:
        elims += [f"\\text{{link {e.link}:}}\\quad & {e.latex}", f"\\tau_{{{e.link}}} &= {e.tau_latex}"]
    return [("Newton-Euler balance of each link (base frame)", balances),
            ("Kinematics substituted (base frame)", kinematics),
            ("Eliminating the reaction forces, from the tip to the base", elims)]


_LAGRANGE_LATEX = {"T_i": "T_{{{i}}}", "V_i": "V_{{{i}}}", "T": "T", "V": "V",
                   "p": "\\frac{{\\partial L}}{{\\partial \\dot{{\\theta}}_{{{i}}}}}",
                   "dp": "\\frac{{d}}{{dt}} \\frac{{\\partial L}}{{\\partial \\dot{{\\theta}}_{{{i}}}}}",
                   "f": "\\frac{{\\partial L}}{{\\partial \\theta_{{{i}}}}}"}


def _lagrange_latex(eom):
    """(heading, rows) of the Lagrange-Euler steps: the energies, then per joint the derivatives of L = T - V."""
    from nedyn.symbolic.forms import display_form

    rows = eom.lagrange_steps.rows(lambda e: clip_latex(display_form(e)), _LAGRANGE_LATEX)
    return [("Lagrange-Euler: the energies and the derivatives of L = T - V (base frame)",
             [f"{lhs} &= {rhs}" for lhs, rhs in rows])]


def closed_form_latex(eom, document=False):
    """[(heading, rows)] of the closed form: the matrix form, each torque by its terms, every term."""
    rows = [matrix_form_latex(eom, document)]
    if not eom.simplified:
        program = [r.strip().replace(" = ", " &= ", 1) for r in _program_lines(eom, algebra.latex, latex=True)[1:]]
        return [("Closed form", rows), ("The torques after common-subexpression elimination", program)]
    rows += ["{} &= {}".format(*_torque_names(eom, i, latex=True)) for i in range(eom.n)]
    out, section = [("Closed form", rows)], None
    for name, label, index, expr in eom.entries():
        if name != section:
            section = name
            out.append((LATEX_HEADINGS[name] if document else SECTIONS[name][0], []))
        names = [_label_latex(label)] + [_label_latex(a) for a in aliases(eom, name, label, index)]
        out[-1][1].append(f"{' = '.join(names)} &= {clip_latex(expr)}")
    if any(f != 0 for f in eom.friction):
        out.append(("Friction", [f"\\mathrm{{friction}}_{{{i + 1}}} &= {algebra.latex(f)}"
                                 for i, f in enumerate(eom.friction)]))
    return out


def _sections(eom, steps, document=False):
    return (steps_latex(eom, document) if steps else []) + closed_form_latex(eom, document)


def eom_latex(eom, steps=False, standalone=False):
    sections = _sections(eom, steps)
    if not standalone:
        rows = [r if "&" in r else "& " + r for _, block in sections for r in block]
        return "\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}"
    return latex_document(eom, _sections(eom, steps, document=True))


def latex_document(eom, sections):
    """A document for pdflatex and lualatex: ASCII source, math in math mode, long lines broken."""
    title = f"Equations of motion of {tex_text(eom.robot.name)} ({_NAMES[eom.method]})"
    out = ["\\documentclass[10pt]{article}", "\\usepackage[a4paper,landscape,margin=1.5cm]{geometry}",
           "\\usepackage{amsmath}", "\\allowdisplaybreaks", f"\\title{{{title}}}", "\\author{nedyn}", "\\date{}",
           "\\begin{document}", "\\maketitle"]
    for heading, block in sections:
        rows = [line for r in block for line in broken(r if _top_level(r, "&") else "& " + r)]
        out += [f"\\section*{{{heading}}}", "\\begin{align*}", " \\\\\n".join(rows), "\\end{align*}"]
    return "\n".join(out + ["\\end{document}"]) + "\n"


_TEX_SPECIAL = {"\\": "\\textbackslash{}", "{": "\\{", "}": "\\}", "$": "\\$", "&": "\\&", "#": "\\#",
                "^": "\\^{}", "_": "\\_", "%": "\\%", "~": "\\~{}"}


def tex_text(text):
    """``text`` for a LaTeX text-mode line: its special characters escaped, what is not ASCII as ``?``."""
    return "".join(_TEX_SPECIAL.get(ch, ch if ch.isascii() and ch.isprintable() else "?") for ch in text)


def _width(latex):
    """About how many characters ``latex`` typesets to: commands, braces and sizing left out."""
    import re

    bare = re.sub(r"\\(left|right|begin\{\w+\}|end\{\w+\}|[;,!]|quad|qquad|dot|ddot|text)", "", latex)
    named = re.sub(r"\\([A-Za-z]+)", lambda m: "x" * min(len(m.group(1)), 3), bare)
    return len(named.replace("{", "").replace("}", ""))


def _top_level(latex, *marks):
    """Positions in ``latex`` where one of ``marks`` starts outside braces, ``\\left..\\right`` and environments."""
    found, depth = [], 0
    for i, ch in enumerate(latex):
        if latex.startswith(("\\left", "\\begin"), i) or ch == "{":
            depth += 1
        elif latex.startswith(("\\right", "\\end"), i) or ch == "}":
            depth -= 1
        elif depth == 0 and latex.startswith(marks, i):
            found.append(i)
    return found


def broken(row, width=LINE_WIDTH):
    """An ``align*`` row ``lhs &= rhs`` as rows of at most ``width`` typeset characters, cut at the top-level
    + and - of its right side; the continued rows are aligned after the ``&`` and indented."""
    amps = _top_level(row, "&")
    if _width(row) <= width or not amps:
        return [row]
    head, rhs = row[:amps[0] + 1], row[amps[0] + 1:]
    lead = "= " if rhs.startswith("= ") else ""
    body = rhs[len(lead):]
    cuts = [0] + [i + 1 for i in _top_level(body, " + ", " - ") if i > 0] + [len(body)]
    rows, line, empty = [], head + lead, True
    for a, b in itertools.pairwise(cuts):
        piece = body[a:b].strip()
        if not empty and _width(line + piece) > width:
            rows.append(line.rstrip())
            line = "&\\qquad {} "
        line, empty = line + piece + " ", False
    return rows + [line.rstrip()]


def eom_markdown(eom, steps=False):
    lines = [f"## Equations of motion of {eom.robot.name} ({_NAMES[eom.method]})", ""]
    for heading, block in _sections(eom, steps):
        lines += [f"### {heading}", ""]
        for row in block:
            lines += ["```math", row.replace("&", "").replace("  ", " ").strip(), "```", ""]
    if eom.pairs and eom.simplified:
        lines += [f"Coriolis columns m = 1..{len(eom.pairs)}: θ̇jθ̇k for (j, k) = "
                  f"{', '.join(f'({j + 1},{k + 1})' for j, k in eom.pairs)}.", ""]
    return "\n".join(lines)
