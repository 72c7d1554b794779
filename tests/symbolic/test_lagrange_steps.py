"""``nedyn eom --method lagrange --steps`` (issue 16, item 43): T, V and per joint dL/d(qd), d/dt dL/d(qd),
dL/dq, as the lecture's Lagrange-Euler comparison needs (it was refused).

The oracle is the lecture's 2R written here by hand (slender links in the plane, gravity along -y):
    T = 1/2 (m1 lc1^2 + I1) qd1^2 + 1/2 m2 (l1^2 qd1^2 + lc2^2 (qd1 + qd2)^2 + 2 l1 lc2 cos(q2) qd1 (qd1 + qd2))
        + 1/2 I2 (qd1 + qd2)^2
    V = m1 g lc1 sin(q1) + m2 g (l1 sin(q1) + lc2 sin(q1 + q2)),
its derivatives taken by SymPy in the test, and the Newton-Euler torques (no energies involved).
"""

import pytest
import sympy as sp

import nedyn
from nedyn.cli import main
from nedyn.symbolic import derive
from nedyn.symbolic.forms import normal_form, to_normal_trig


@pytest.fixture(scope="module")
def eoms():
    arm = nedyn.planar_2r(symbolic=True)
    return derive(arm, method="lagrange"), derive(arm)


def _lecture(joints):
    m1, m2, l1, lc1, lc2, I1, I2, g = sp.symbols("m1 m2 l1 lc1 lc2 I1 I2 g", positive=True)
    (q1, q2), (u1, u2), (a1, a2) = joints.q, joints.qd, joints.qdd
    T = ((m1 * lc1**2 + I1) * u1**2 + m2 * (l1**2 * u1**2 + lc2**2 * (u1 + u2)**2 + 2 * l1 * lc2 * sp.cos(q2) * u1
                                             * (u1 + u2)) + I2 * (u1 + u2)**2) / 2
    V = m1 * g * lc1 * sp.sin(q1) + m2 * g * (l1 * sp.sin(q1) + lc2 * sp.sin(q1 + q2))
    L = T - V
    momentum = [sp.diff(L, u) for u in (u1, u2)]
    rate = [sum(sp.diff(p, q) * u + sp.diff(p, v) * a for q, u, v, a in ((q1, u1, u1, a1), (q2, u2, u2, a2)))
            for p in momentum]
    return T, V, momentum, rate, [sp.diff(L, q) for q in (q1, q2)]


def test_the_steps_are_the_lecture_s_and_give_the_newton_euler_torques(eoms):
    lagrange, newton_euler = eoms
    steps, j = lagrange.lagrange_steps, lagrange.joints
    T, V, momentum, rate, force = _lecture(j)
    same = [(steps.T, T), (steps.V, V), (sum(steps.kinetic), T), (sum(steps.potential), V)]
    same += list(zip(steps.momentum, momentum, strict=True)) + list(zip(steps.rate, rate, strict=True))
    same += list(zip(steps.force, force, strict=True))
    for ours, theirs in same:
        assert normal_form(to_normal_trig(ours - theirs), j) == 0, (ours, theirs)
    for i in range(2):
        assert normal_form(steps.rate[i] - steps.force[i] - newton_euler.exact["tau"][i], j) == 0
    with pytest.raises(AttributeError, match="lagrange_steps: only a Lagrange-Euler derivation"):
        _ = newton_euler.lagrange_steps
    with pytest.raises(AttributeError, match=r"see \.lagrange_steps"):
        _ = lagrange.link_equations


@pytest.mark.parametrize("fmt", ["text", "latex", "markdown"])
def test_the_cli_shows_them_per_joint(capsys, fmt):
    assert main(["eom", "--method", "lagrange", "--steps", "--format", fmt]) == 0
    out = capsys.readouterr().out
    if fmt == "text":
        for name in ("T1 =", "V2 =", "T =", "V =", "∂L/∂θ̇1 =", "d/dt ∂L/∂θ̇2 =", "∂L/∂θ2 ="):
            assert f"  {name}" in out, name
        assert out.index("∂L/∂θ2 =") < out.index("Closed form:")
    else:
        assert "\\frac{d}{dt} \\frac{\\partial L}{\\partial \\dot{\\theta}_{2}}" in out
        assert "\\frac{\\partial L}{\\partial \\theta_{1}}" in out
