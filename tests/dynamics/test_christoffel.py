"""One Coriolis matrix everywhere: coriolis_matrix (the Christoffel C), the symbolic EquationsOfMotion.C, the
closed form of the lecture's arm and the torque split agree."""

import numpy as np
import pytest
import sympy as sp
from conftest import urdf_path

import nedyn
from nedyn.dynamics.split import centripetal_coefficients
from nedyn.symbolic import derive


def _spatial_3r():
    """A three-joint spatial arm (a twisted first joint, offsets off the link lines), numeric."""
    return nedyn.from_dh([
        nedyn.DHLink(d=0.3, alpha=np.pi / 2, mass=2.0, com=(0, -0.1, 0.02), inertia=np.diag([0.02, 0.01, 0.03])),
        nedyn.DHLink(a=0.5, mass=1.5, com=(-0.25, 0, 0.01), inertia=np.diag([0.01, 0.04, 0.04])),
        nedyn.DHLink(a=0.4, mass=1.0, com=(-0.2, 0.01, 0), inertia=np.diag([0.005, 0.02, 0.02]))])


@pytest.mark.parametrize("build", [nedyn.lecture_arm, _spatial_3r], ids=["lecture arm", "spatial 3R"])
def test_numeric_c_is_the_symbolic_christoffel_matrix(build):
    robot = build()
    eom = derive(robot)
    symbolic = sp.lambdify([list(eom.q), list(eom.qd)], eom.C, "numpy")
    rng = np.random.default_rng(robot.n)
    for _ in range(10):
        q, qd = rng.uniform(-np.pi, np.pi, robot.n), rng.uniform(-3, 3, robot.n)
        expected = np.array(symbolic(q, qd), dtype=float)
        np.testing.assert_allclose(nedyn.coriolis_matrix(robot, q, qd), expected, rtol=0,
                                   atol=1e-12 * max(1.0, np.abs(expected).max()))


def test_lecture_arm_closed_form():
    """C of the planar 2R from the Christoffel symbols by hand (Spong): h = -m2 l1 lc2 sin(t2),
    C = [[h qd2, h (qd1 + qd2)], [-h qd1, 0]]."""
    m2, l1, lc2 = 1.0, 1.0, 0.4
    arm = nedyn.lecture_arm()
    for t2, qd1, qd2 in [(0.7, 1.3, -0.4), (-2.1, -0.6, 2.2)]:
        h = -m2 * l1 * lc2 * np.sin(t2)
        np.testing.assert_allclose(nedyn.coriolis_matrix(arm, [0.4, t2], [qd1, qd2]),
                                   [[h * qd2, h * (qd1 + qd2)], [-h * qd1, 0.0]], rtol=0, atol=1e-14)


def test_the_torque_split_is_read_off_c():
    """centripetal_i = sum_j c_ijj qd_j^2 with c_ijj = C(q, e_j)[i, j]; coriolis = C qd - centripetal."""
    robot = nedyn.from_urdf(urdf_path("ur5"))
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, 4, robot.n))
    terms = nedyn.torque_terms(robot, q, qd, qdd)
    cor = nedyn.coriolis_matrix(robot, q, qd)
    unit = nedyn.coriolis_matrix(robot, q[:, None, :], np.eye(robot.n))        # (4, j, i, j')
    cjj = np.einsum("kjij->kij", unit)                                          # c_ijj
    np.testing.assert_allclose(cjj, centripetal_coefficients(robot, q), rtol=0, atol=1e-12)
    centripetal = np.einsum("kij,kj->ki", cjj, qd * qd)
    np.testing.assert_allclose(terms.centripetal, centripetal, rtol=0, atol=1e-11)
    np.testing.assert_allclose(terms.coriolis, np.einsum("kij,kj->ki", cor, qd) - centripetal, rtol=0, atol=1e-11)
