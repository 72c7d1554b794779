"""nedyn.linearize: (A, B) of xdot = f(x, u) against central differences of forward dynamics, and the
zero-order-hold discretisation against integrating the linear system over one period."""

import numpy as np
import pytest
from conftest import urdf_path
from newton_euler_reference import central
from scipy.integrate import solve_ivp

import nedyn


def _flow(robot):
    """f(x, u) = (qd, FD(q, qd, u)) for states x (..., 2n)."""
    n = robot.n

    def f(x, u):
        qdd = nedyn.forward_dynamics(robot, x[..., :n], x[..., n:], u)
        return np.concatenate([np.broadcast_to(x[..., n:], qdd.shape), qdd], axis=-1)
    return f


def test_continuous_a_b_are_the_derivatives_of_the_flow():
    robot = nedyn.from_urdf(urdf_path("ur5"))
    n = robot.n
    rng = np.random.default_rng(3)
    q, qd, tau = rng.uniform(-2, 2, n), rng.uniform(-1, 1, n), rng.uniform(-20, 20, n)
    lin = nedyn.linearize(robot, q, qd, tau)
    a, b = lin
    assert a.shape == (2 * n, 2 * n) and b.shape == (2 * n, n) and lin.dt is None
    f = _flow(robot)
    x = np.concatenate([q, qd])
    da = central(lambda x_: f(x_, tau), (x,), 0, 2 * n)
    db = central(lambda u: f(x, u), (tau,), 0, n)
    scale = max(1.0, np.abs(da).max())
    np.testing.assert_allclose(a, da, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(b, db, rtol=0, atol=1e-6 * max(1.0, np.abs(db).max()))
    np.testing.assert_allclose(lin.qdd, nedyn.forward_dynamics(robot, q, qd, tau), rtol=0, atol=1e-12)


def test_default_torque_makes_an_equilibrium_at_rest_and_batches_broadcast():
    robot = nedyn.lecture_arm()
    q = np.array([[0.3, 0.2], [np.pi / 2, 0.0], [-1.0, 2.0]])
    lin = nedyn.linearize(robot, q, np.zeros(2))
    np.testing.assert_allclose(lin.tau, nedyn.gravity_torques(robot, q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(lin.qdd, 0.0, atol=1e-12)
    assert lin.A.shape == (3, 4, 4) and lin.B.shape == (3, 4, 2) and lin.q.shape == lin.qd.shape == (3, 2)
    single = nedyn.linearize(robot, q[1], np.zeros(2))
    np.testing.assert_allclose(lin.A[1], single.A, rtol=0, atol=1e-13)
    np.testing.assert_allclose(lin.B[1], single.B, rtol=0, atol=1e-13)


def test_zero_order_hold_integrates_the_linear_system_over_one_period():
    robot = nedyn.lecture_arm().with_joint_params(viscous=0.4)
    q, qd, dt = np.array([np.pi / 2, 0.0]), np.zeros(2), 0.02
    a, b = nedyn.linearize(robot, q, qd)
    ad, bd = nedyn.linearize(robot, q, qd, dt=dt)
    x0, u = np.array([0.01, -0.02, 0.3, 0.1]), np.array([0.5, -0.2])
    end = solve_ivp(lambda t, x: a @ x + b @ u, (0.0, dt), x0, rtol=1e-12, atol=1e-14).y[:, -1]
    np.testing.assert_allclose(ad @ x0 + bd @ u, end, rtol=0, atol=1e-11)
    assert nedyn.linearize(robot, q, qd, dt=dt).dt == dt


def test_bad_arguments_are_named():
    arm = nedyn.lecture_arm()
    with pytest.raises(ValueError, match="dt: expected a positive, finite number"):
        nedyn.linearize(arm, [0, 0], [0, 0], dt=0.0)
    with pytest.raises(ValueError, match="q: expected shape"):
        nedyn.linearize(arm, [0, 0, 0], [0, 0])
    with pytest.raises(ValueError, match="tau contains NaN"):
        nedyn.linearize(arm, [0, 0], [0, 0], [np.nan, 0])
