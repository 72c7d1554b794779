"""`nedyn eom` and `nedyn check`: output, exit codes, one-line errors."""

import sys

import pytest

from nedyn.cli import main


def run(capsys, *argv):
    status = main(list(argv))
    out = capsys.readouterr()
    return status, out.out, out.err


def test_eom_text_with_steps(capsys):
    status, out, _ = run(capsys, "eom", "--robot", "2r", "--steps")
    assert status == 0
    assert "link 1:  f_{0,1} - f_{1,2} + m1 g - m1 v̇_c1 = 0" in out
    assert "τ2 - r_{1,c2} × m2 v̇_c2 + r_{1,c2} × m2 g - I2 ω̇2 = 0" in out
    assert "H12 = I2 + l1*lc2*m2*cos(θ2) + lc2**2*m2" in out


@pytest.mark.parametrize("fmt, marker", [("latex", "\\begin{aligned}"), ("markdown", "### Closed form")])
def test_eom_formats(capsys, fmt, marker):
    status, out, _ = run(capsys, "eom", "--method", "lagrange", "--format", fmt)
    assert status == 0 and marker in out and "cos" in out


def test_check_match_and_mismatch(capsys):
    status, out, _ = run(capsys, "check", "--term", "M[1,1]", "--expr", "m2*lc2^2 + I2")
    assert status == 0 and "match" in out
    status, out, _ = run(capsys, "check", "--term", "M[0,1]", "--expr", "m2*(lc2**2 + l2*lc2*cos(theta2)) + I2")
    assert status == 1 and "difference: lc2*m2*(l1 - l2)*cos(θ2)" in out


@pytest.mark.parametrize("argv, message", [
    (("check", "--term", "M[5,0]", "--expr", "1"), "out of range"),
    (("check", "--term", "M[0,0]", "--expr", "((m1"), "cannot parse"),
    (("check", "--term", "M[0,0]", "--expr", "foo*m1"), "unknown symbol 'foo'"),
    (("eom", "--robot", "missing.toml"), "missing.toml"),
])
def test_errors_are_one_line_exit_2(capsys, argv, message):
    status, _, err = run(capsys, *argv)
    assert status == 2 and message in err and err.count("\n") == 1


def test_import_nedyn_does_not_import_sympy():
    import subprocess

    code = "import nedyn, nedyn.cli, sys; nedyn.cli.build_parser(); print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
