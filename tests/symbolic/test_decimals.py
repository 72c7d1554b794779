"""Decimal values in arm specs and payloads are the rationals typed, before any symbolic work (issue 16, item 39).

``nedyn check --robot 2r:m2=1.5 --payload m=3,frame=tool --term H22 "I2 + 1.5*lc2**2 + 3*l2**2"`` said
"differs" by 1e-15: the payload was merged in floats (2/3 as 0.666666666666667) beside the symbols.
The expected terms here are the closed form of the lecture's arm written in the test: a payload of
mass m_p at x = l2 + c (c along the tool's x axis) with inertia Izz_p about its centre adds
m_p*(l2 + c)**2 + Izz_p to H22, m_p*(l1**2 + (l2 + c)**2 + 2*l1*(l2 + c)*cos(theta2)) + Izz_p to H11, and
m_p*g*(l1*cos(theta1) + (l2 + c)*cos(theta1 + theta2)) to gravity 1; every number is sp.Rational of the text.
"""

import pytest
import sympy as sp

import nedyn
from nedyn.cli import main
from nedyn.cli.common import parse_payload
from nedyn.model.specs import split_arm_spec
from nedyn.symbolic import derive

S = {n: sp.Symbol(n, positive=True) for n in "m1 m2 l1 l2 lc1 lc2 I1 I2 g".split()}
T1, T2 = sp.symbols("theta1 theta2", real=True)

SWEEP = [  # (arm values, payload mass, com x in the tool frame, Izz about the payload's centre), as typed
    ({"m2": "1.5"}, "3", "0", "0"),
    ({"m2": "0.1", "lc2": "0.35"}, "0.2", "0", "0"),
    ({"m1": "2.7", "l2": "0.8"}, "1.1", "0.05", "0"),
    ({"lc2": "0.3", "I2": "0.07"}, "0.3", "-0.1", "0.014"),
    ({"g": "9.81", "m2": "0.7"}, "2.5", "0.15", "0.002"),
]


def _value(name, values):
    return sp.Rational(values[name]) if name in values else S[name]


def _spec(values, mass, cx, izz):
    robot = "2r:" + ",".join(f"{k}={v}" for k, v in values.items())
    inertia = f",inertia={_half(izz)},{_half(izz)},{izz}" if izz != "0" else ""
    payload = f"m={mass},com={cx},0,0{inertia},frame=tool"
    return robot, payload


def _half(text):
    """Ixx = Iyy = Izz/2 (a thin disc: the triangle inequality holds) as decimal text; they do not enter a planar H."""
    return repr(float(sp.Rational(text) / 2))


def _expected(values, mass, cx, izz):
    m2, l1, l2, lc2, I2, g = (_value(n, values) for n in ("m2", "l1", "l2", "lc2", "I2", "g"))
    m1, lc1, I1 = (_value(n, values) for n in ("m1", "lc1", "I1"))
    mp, x, izz = sp.Rational(mass), l2 + sp.Rational(cx), sp.Rational(izz)
    h22 = I2 + m2 * lc2**2 + mp * x**2 + izz
    h11 = (I1 + m1 * lc1**2 + I2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * sp.cos(T2))
           + mp * (l1**2 + x**2 + 2 * l1 * x * sp.cos(T2)) + izz)
    g1 = (m1 * lc1 + m2 * l1 + mp * l1) * g * sp.cos(T1) + (m2 * lc2 + mp * x) * g * sp.cos(T1 + T2)
    return {"H22": h22, "H11": h11, "G1": g1}


@pytest.mark.parametrize("values, mass, cx, izz", SWEEP)
def test_decimal_specs_and_payloads_give_exact_terms(values, mass, cx, izz):
    robot_spec, payload_spec = _spec(values, mass, cx, izz)
    robot = nedyn.planar_2r(symbolic=True, **split_arm_spec(robot_spec)).with_payload(**parse_payload(payload_spec))
    eom = derive(robot)
    for name in ("M", "gravity", "tau"):
        assert not eom.exact[name].atoms(sp.Float), (name, eom.exact[name].atoms(sp.Float))
    for term, expected in _expected(values, mass, cx, izz).items():
        assert eom.check(term, expected).ok, (term, eom.check(term, expected))


@pytest.mark.parametrize("values, mass, cx, izz", SWEEP)
def test_check_and_eom_agree_on_decimals_at_the_command_line(values, mass, cx, izz, capsys):
    robot_spec, payload_spec = _spec(values, mass, cx, izz)
    # the hand-written form with the decimals as typed (the lecture's way), e.g. "I2 + 1.5*lc2**2 + 3*(l2 + 0)**2"
    m2, l2, lc2, I2 = (values.get(n, n) for n in ("m2", "l2", "lc2", "I2"))
    text = f"{I2} + {m2}*{lc2}**2 + {mass}*({l2} + {cx})**2 + {izz}"
    assert main(["check", "--robot", robot_spec, "--payload", payload_spec, "--term", "H22", text]) == 0, \
        capsys.readouterr().out
    capsys.readouterr()
    assert main(["eom", "--robot", robot_spec, "--payload", payload_spec]) == 0
    printed = next(line for line in capsys.readouterr().out.splitlines() if line.strip().startswith("H22 ="))
    assert "e-" not in printed, printed                     # no float residue such as 1e-15*l2*lc2
    # what eom prints, given back to check, is a match (the issue's line: eom's H22 was check's "differs")
    assert main(["check", "--robot", robot_spec, "--payload", payload_spec, "--term", "H22",
                 printed.split("=", 1)[1]]) == 0, capsys.readouterr().out


def test_the_issue_16_line_is_a_match(capsys):
    assert main(["check", "--robot", "2r:m2=1.5", "--payload", "m=3,frame=tool", "--term", "H22",
                 "I2 + 1.5*lc2**2 + 3*l2**2"]) == 0, capsys.readouterr().out
