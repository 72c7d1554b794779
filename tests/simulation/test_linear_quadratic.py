"""nedyn.LinearQuadratic: the LQR gain against the Riccati solution from the Hamiltonian's stable subspace, and
the example that holds the lecture's arm upright (an unstable equilibrium) from a 5 degree disturbance."""

import os
import runpy

import numpy as np
import pytest

import nedyn

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
UPRIGHT = np.array([np.pi / 2, 0.0])


def _riccati_by_hamiltonian(a, b, q, r):
    """P of the continuous algebraic Riccati equation from the stable invariant subspace of the Hamiltonian
    [[A, -B R^-1 B^T], [-Q, -A^T]] (Laub's method, written here without SciPy's solver)."""
    m = a.shape[0]
    ham = np.block([[a, -b @ np.linalg.solve(r, b.T)], [-q, -a.T]])
    values, vectors = np.linalg.eig(ham)
    stable = vectors[:, values.real < 0]
    assert stable.shape[1] == m
    return np.real(stable[m:] @ np.linalg.inv(stable[:m]))


def test_the_gain_is_the_riccati_optimum_and_stabilises_the_upright_arm():
    arm = nedyn.lecture_arm()
    q_weight, r_weight = np.diag([100.0, 50.0, 2.0, 1.0]), np.array([[1.0, 0.2], [0.2, 2.0]])
    lqr = nedyn.LinearQuadratic(arm, UPRIGHT, q_weight, r_weight)
    a, b = nedyn.linearize(arm, UPRIGHT, np.zeros(2))
    assert np.linalg.eigvals(a).real.max() > 1.0                     # upright falls without control
    p = _riccati_by_hamiltonian(a, b, q_weight, r_weight)
    np.testing.assert_allclose(lqr.P, p, rtol=1e-9, atol=1e-9 * np.abs(p).max())
    np.testing.assert_allclose(lqr.K, np.linalg.solve(r_weight, b.T @ p), rtol=1e-9, atol=1e-9)
    assert np.linalg.eigvals(a - b @ lqr.K).real.max() < 0
    np.testing.assert_allclose(lqr.tau_ref, nedyn.gravity_torques(arm, UPRIGHT), atol=1e-12)
    # the law: the model's holding torque less K times the deviation; the reference simulate passes is not used
    q, qd = UPRIGHT + [0.02, -0.01], np.array([0.1, 0.3])
    ref = (np.zeros(2), np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(lqr(0.0, q, qd, ref), lqr.tau_ref - lqr.K @ np.r_[q - UPRIGHT, qd], atol=1e-12)


def test_the_example_holds_the_lecture_arm_upright_from_a_5_degree_disturbance():
    script = runpy.run_path(os.path.join(EXAMPLES, "lqr_upright.py"))
    _, result = script["run"]()
    assert result.success
    deviation = script["deviation_degrees"](result)
    assert deviation[0] == pytest.approx(5.0)
    assert deviation.max() < 10.0
    late = (result.t >= 2.0) & (result.t <= 5.0)
    assert late.sum() > 100 and deviation[late].max() < 0.5
    # without the controller the same start falls: the test can fail
    falling = nedyn.simulate(nedyn.lecture_arm(), UPRIGHT + np.radians([5.0, 5.0]), None, 2.0, output_dt=0.01)
    assert np.degrees(np.abs(falling.q - UPRIGHT).max()) > 10.0


def test_bad_weights_are_refused():
    arm = nedyn.lecture_arm()
    with pytest.raises(ValueError, match="R: the weight must be positive definite"):
        nedyn.LinearQuadratic(arm, UPRIGHT, 1.0, [1.0, 0.0])
    with pytest.raises(ValueError, match="Q: the weight must be positive semidefinite"):
        nedyn.LinearQuadratic(arm, UPRIGHT, [1.0, -1.0, 1.0, 1.0], 1.0)
    with pytest.raises(ValueError, match="Q: expected a scalar, 4 diagonal entries or a \\(4, 4\\) matrix"):
        nedyn.LinearQuadratic(arm, UPRIGHT, [1.0, 1.0], 1.0)
    with pytest.raises(ValueError, match="Q: the weight must be symmetric"):
        nedyn.LinearQuadratic(arm, UPRIGHT, np.triu(np.ones((4, 4))), 1.0)
    with pytest.raises(ValueError, match="q_ref"):
        nedyn.LinearQuadratic(arm, [0.0, 0.0, 0.0], 1.0, 1.0)
