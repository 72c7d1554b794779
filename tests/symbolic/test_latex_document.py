"""``nedyn eom --format latex --standalone`` compiles with pdflatex and lualatex (issue 16, item 40).

It did not: the headings ``h_ij = h_ijj``, ``c_im = h_ijk`` and ``γ_i = G_i`` were in text mode ("Missing $
inserted", "Unicode character γ not set up"), the ``\\substack`` matrices came out in script size, and the
long τ1 and v̇_c2 rows ran 94 pt off the page.  One test runs the TeX engines that are installed (and is
skipped, saying so, where none is); the other always reads the source: ASCII, every piece of math in math
mode, matrices as amsmath's bmatrix.
"""

import re
import shutil
import subprocess

import pytest

import nedyn
from nedyn.cli import main
from nedyn.symbolic.printing import broken, tex_text

CASES = [
    ["--steps"],                                                               # the document
    ["--robot", "2r:m2=1.5", "--payload", "m=3,frame=tool", "--steps"],
    ["--robot", "examples/planar_3r_symbolic.toml", "--steps"],                # rows of ~600 characters
    ["--method", "lagrange", "--steps"],
]
# outside math: the commands of the document's frame only
TEXT_COMMANDS = {"documentclass", "usepackage", "allowdisplaybreaks", "title", "author", "date", "begin", "end",
                 "maketitle", "section"}


def _document(capsys, args):
    assert main(["eom", "--format", "latex", "--standalone", *args]) == 0
    return capsys.readouterr().out


def _outside_math(doc):
    """The document's text with the align* blocks and $...$ spans taken out."""
    return re.sub(r"\$[^$]*\$", "", re.sub(r"\\begin\{align\*\}.*?\\end\{align\*\}", "", doc, flags=re.S))


@pytest.mark.parametrize("args", CASES, ids=lambda a: " ".join(a))
def test_the_source_is_ascii_with_every_piece_of_math_in_math_mode(capsys, args):
    doc = _document(capsys, args)
    assert doc.isascii(), sorted({ch for ch in doc if not ch.isascii()})
    text = _outside_math(doc)
    unescaped = re.compile(r"(?<!\\)[_^]")                                     # \_ is text
    assert not unescaped.search(text), [line for line in text.splitlines() if unescaped.search(line)]
    assert set(re.findall(r"\\([A-Za-z]+)", text)) <= TEXT_COMMANDS, set(re.findall(r"\\([A-Za-z]+)", text))
    for inside in re.findall(r"\\text\{([^{}]*)\}", doc):                      # text mode inside math
        assert not re.search(r"[_^\\]", inside), inside
    assert "\\substack" not in doc and "\\begin{bmatrix}" in doc              # text-size matrices
    assert "$h_{ij} = h_{ijj}$" in doc and "$\\gamma_i = G_i$" in doc


def test_long_rows_are_cut_at_top_level_operators_only():
    row = "\\tau_{1} &= " + " + ".join(f"\\left(a_{{{k}}} + b_{{{k}}}\\right) \\sin{{\\left(\\theta_{{{k}}} \\right)}}"
                                       for k in range(12))
    rows = broken(row, width=80)
    assert len(rows) > 2 and rows[0].startswith("\\tau_{1} &= ")
    assert all(r.startswith("&\\qquad {} + ") for r in rows[1:])
    # nothing lost, no cut inside \left( ... \right)
    assert " ".join(r.replace("&\\qquad {} ", "") for r in rows).replace("  ", " ") == row
    assert all(r.count("\\left") == r.count("\\right") for r in rows)
    assert broken("H_{11} &= x + y") == ["H_{11} &= x + y"]
    assert tex_text("arm_2 & co #1 γ") == "arm\\_2 \\& co \\#1 ?"


ENGINES = [e for e in ("pdflatex", "lualatex") if shutil.which(e)]


@pytest.mark.skipif(not ENGINES, reason="no TeX engine installed (pdflatex, lualatex: apt-get install "
                                        "texlive-latex-base texlive-luatex)")
@pytest.mark.parametrize("args", CASES, ids=lambda a: " ".join(a))
def test_the_document_compiles_with_pdflatex_and_lualatex(capsys, tmp_path, args):
    (tmp_path / "eom.tex").write_text(_document(capsys, args), encoding="ascii")
    for engine in ENGINES:
        proc = subprocess.run([engine, "-interaction=nonstopmode", "-halt-on-error", "eom.tex"], cwd=tmp_path,
                              capture_output=True, text=True, timeout=120)
        log = (tmp_path / "eom.log").read_text(errors="replace")
        assert proc.returncode == 0, (engine, [line for line in log.splitlines() if line.startswith("!")])
        assert "Overfull \\hbox" not in log, (engine, re.findall(r"Overfull \\hbox.*", log))
        assert (tmp_path / "eom.pdf").stat().st_size > 0


def test_a_name_with_tex_characters_is_escaped_in_the_title(capsys):
    robot = nedyn.planar_2r(symbolic=True).replace(name="arm_1 & #2")
    doc = nedyn.symbolic.derive(robot).latex(standalone=True)
    assert "\\title{Equations of motion of arm\\_1 \\& \\#2 (Newton-Euler)}" in doc
