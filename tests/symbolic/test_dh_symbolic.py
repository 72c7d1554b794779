"""Exact symbolic DH: a symbolic 3R arm from a DH file, decimals as exact rationals, text values parsed safely,
numbers in quotes refused, angles in degrees."""

import numpy as np
import pytest
import sympy as sp

import nedyn
from nedyn.cli import main
from nedyn.symbolic import derive

EXAMPLE = "examples/planar_3r_symbolic.toml"


@pytest.fixture(scope="module")
def three():
    import os

    return derive(nedyn.from_dh_file(os.path.join(os.path.dirname(__file__), "..", "..", EXAMPLE)))


def test_planar_3r_from_a_file_is_exact(three):
    l3, m3, g = sp.symbols("l3 m3 g", real=True)
    t1, t2, t3 = three.q
    # slender bars, centre of mass mid-link: H33 = m3 lc3^2 + I3 = m3 l3^2/4 + m3 l3^2/12 = m3 l3^2/3
    assert sp.simplify(three.M[2, 2] - m3 * l3 ** 2 / 3) == 0
    assert not three.M[2, 2].atoms(sp.Float)
    assert three.check("H33", "m3*l3**2/3").ok
    assert three.check("H23", "m3*(l3**2/4 + l2*(l3/2)*cos(theta3)) + m3*l3**2/12").ok
    assert three.check("G3", "m3*g*(l3/2)*cos(theta1 + theta2 + theta3)").ok
    assert sp.simplify(three.gravity[2] - m3 * g * l3 / 2 * sp.cos(t1 + t2 + t3)) == 0


def test_eom_cli_on_the_file(capsys):
    assert main(["eom", "--robot", EXAMPLE]) == 0
    out = capsys.readouterr().out
    assert "H33 = l3**2*m3/3" in out and "0.333" not in out


def test_decimals_and_float_angles_become_exact():
    l1, m1, m2 = sp.symbols("l1 m1 m2", positive=True)
    links = [nedyn.DHLink(a=l1, alpha=np.pi / 2, mass=m1, com=(-0.5 * l1, 0, 0)),
             nedyn.DHLink(a=0.3, mass=m2, com=(-0.15, 0, 0), inertia=np.diag([0, 0.0075, 0.0075]))]
    eom = derive(nedyn.from_dh(links))
    M = eom.M
    assert not any(e.atoms(sp.Float) for e in M)
    # link 2 alone about joint 2: m2 (0.15 m)^2 + Izz = 9/400 m2 + 3/400, exactly
    assert sp.expand(M[1, 1] - (sp.Rational(9, 400) * m2 + sp.Rational(3, 400))) == 0


def _write(tmp_path, text, name="arm.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize("line, message", [
    ('mass = "2"', 'mass = \'2\' is a number in quotes; write numbers without quotes (mass = 2)'),
    ('a = "theta1"', "'theta1' is kept for the joint variables"),
    ('a = "l1 +"', "cannot parse"),
    ('a = "__import__(1)"', "calls are allowed only of"),
])
def test_bad_text_values(tmp_path, line, message):
    path = _write(tmp_path, f"[[links]]\n{line}\n")
    with pytest.raises(nedyn.ModelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        nedyn.from_dh_file(path)


def test_bad_text_value_is_one_line_in_the_cli(tmp_path, capsys):
    path = _write(tmp_path, '[[links]]\nmass = "2"\n')
    assert main(["eom", "--robot", path]) == 2
    err = capsys.readouterr().err
    assert "write numbers without quotes" in err and err.count("\n") == 1


def test_angles_in_degrees(tmp_path, rng):
    rad = _write(tmp_path, "[[links]]\na = 0.4\nalpha = 1.5707963267948966\nmass = 2.0\ncom = [-0.2, 0, 0]\n"
                           "qlim = [-1.5, 1.5]\n[[links]]\nkind = \"prismatic\"\ntheta = 0.5\nmass = 1.0\n", "rad.toml")
    deg_text = ("degrees = true\n[[links]]\na = 0.4\nalpha = 90\nmass = 2.0\ncom = [-0.2, 0, 0]\n"
                f"qlim = [{float(np.degrees(-1.5))!r}, {float(np.degrees(1.5))!r}]\n[[links]]\nkind = \"prismatic\"\n"
                f"theta = {float(np.degrees(0.5))!r}\nmass = 1.0\n")
    deg = _write(tmp_path, deg_text, "deg.toml")
    a, b = nedyn.from_dh_file(rad), nedyn.from_dh_file(deg)
    np.testing.assert_allclose(b.lower, a.lower) and np.testing.assert_allclose(b.upper, a.upper)
    q, qd, qdd = (rng.uniform(-1, 1, (20, 2)) for _ in range(3))
    np.testing.assert_allclose(nedyn.inverse_dynamics(b, q, qd, qdd), nedyn.inverse_dynamics(a, q, qd, qdd),
                               atol=1e-12)
    # the argument is the same as the file's key; a contradiction is refused
    plain = _write(tmp_path, deg_text.replace("degrees = true\n", ""), "plain.toml")
    np.testing.assert_allclose(nedyn.inverse_dynamics(nedyn.from_dh_file(plain, degrees=True), q, qd, qdd),
                               nedyn.inverse_dynamics(a, q, qd, qdd), atol=1e-12)
    np.testing.assert_allclose(nedyn.from_dh_file(deg, degrees=True).lower, a.lower)
    with pytest.raises(nedyn.ModelError, match="the file says degrees = true but degrees=False was asked for"):
        nedyn.from_dh_file(deg, degrees=False)
    # a spelling never released is an unknown key, or Python's own error for a keyword
    other = _write(tmp_path, deg_text.replace("degrees = true", 'angles = "deg"'), "other.toml")
    with pytest.raises(nedyn.ModelError, match=r"other\.toml: unknown key 'angles' at the top level"):
        nedyn.from_dh_file(other)
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'angles'"):
        nedyn.from_dh_file(plain, angles="deg")
    with pytest.raises(nedyn.ModelError, match="degrees: expected true or false, got 'deg'"):
        nedyn.from_dh_file(_write(tmp_path, deg_text.replace("degrees = true", 'degrees = "deg"'), "str.toml"))


def test_symbolic_angles_in_degrees_are_exact(tmp_path):
    path = _write(tmp_path, 'degrees = true\n[[links]]\nalpha = 90\na = "l1"\nmass = "m1"\ncom = ["-l1/2", 0, 0]\n'
                            '[[links]]\na = "l2"\nmass = "m2"\ncom = ["-l2/2", 0, 0]\n')
    eom = derive(nedyn.from_dh_file(path))
    assert not any(e.atoms(sp.Float) for e in eom.M) and not any(e.has(sp.pi) for e in eom.M)
