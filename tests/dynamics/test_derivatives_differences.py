"""The derivatives with friction, armature and external wrenches, and those of the joint loads (which Pinocchio
does not give), against central finite differences (1e-6) and complex steps of a numpy Newton-Euler pass (1e-9).

Models: the URDFs' own friction replaced by random viscous and Coulomb friction and armature, so every term
is exercised; wrenches on every body in world axes (fixed in the world while q moves) and local axes (turning
with the body).  Errors relative to the largest entry of the oracle, or 1.
"""

import numpy as np
import pytest
from conftest import URDFS, urdf_path
from newton_euler_reference import H, central, complex_step
from newton_euler_reference import joint_loads as reference_loads

import nedyn

ROBOTS = sorted(URDFS)
STATES = 3


def _close(actual, expected, tol):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale)


@pytest.fixture(scope="module", params=ROBOTS)
def case(request):
    robot = nedyn.from_urdf(urdf_path(request.param))
    rng = np.random.default_rng(sum(map(ord, request.param)) + 1)
    n = robot.n
    robot = robot.with_joint_params(viscous=rng.uniform(0.1, 2, n), coulomb=rng.uniform(0.1, 3, n),
                                    armature=rng.uniform(0.01, 0.5, n))
    shape = (STATES, n)
    states = rng.uniform(-np.pi, np.pi, shape), rng.uniform(-3, 3, shape), rng.uniform(-10, 10, shape)
    return robot, states, rng.normal(size=(STATES, n, 6)) * 10


def _variants(case):
    """(state, f_ext, f_ext_axes) for every state: no wrench, world-fixed, body-fixed."""
    robot, (q, qd, qdd), wrenches = case
    for k in range(STATES):
        for fext, axes in ((None, "world"), (wrenches[k], "world"), (wrenches[k], "local")):
            yield robot, (q[k], qd[k], qdd[k]), fext, axes


def test_torque_derivatives_against_central_differences(case):
    for robot, states, fext, axes in _variants(case):
        ours = nedyn.inverse_dynamics_derivatives(robot, *states, fext, axes)

        def tau(a, b, c, robot=robot, fext=fext, axes=axes):
            return nedyn.inverse_dynamics(robot, a, b, c, fext, axes)
        for which, got in enumerate((ours.dtau_dq, ours.dtau_dqd, ours.M)):
            _close(got, central(tau, states, which, robot.n), 1e-6)


def test_forward_derivatives_against_central_differences(case):
    for robot, (q, qd, qdd), fext, axes in _variants(case):
        tau = nedyn.inverse_dynamics(robot, q, qd, qdd, fext, axes)
        ours = nedyn.forward_dynamics_derivatives(robot, q, qd, tau, fext, axes)
        _close(ours.qdd, qdd, 1e-9)

        def acc(a, b, c, robot=robot, fext=fext, axes=axes):
            return nedyn.forward_dynamics(robot, a, b, c, fext, axes)
        for which, got in enumerate((ours.dqdd_dq, ours.dqdd_dqd, ours.Minv)):
            _close(got, central(acc, (q, qd, tau), which, robot.n), 1e-6)


@pytest.mark.parametrize("axes", ["world", "local"])
def test_joint_load_derivatives_against_central_differences(case, axes):
    for robot, states, fext, fext_axes in _variants(case):
        ours = nedyn.joint_loads_derivatives(robot, *states, fext, axes=axes, f_ext_axes=fext_axes)
        loads = nedyn.joint_loads(robot, *states, fext, axes, fext_axes)
        _close(ours.wrench, loads.wrench, 1e-12)
        _close(ours.tau, loads.tau, 1e-12)

        def wrench(a, b, c, robot=robot, fext=fext, fext_axes=fext_axes):
            return nedyn.joint_loads(robot, a, b, c, fext, axes, fext_axes).wrench
        for which, var in enumerate(("q", "qd", "qdd")):
            expected = central(wrench, states, which, robot.n)
            _close(getattr(ours, f"dforce_d{var}"), expected[:, :3], 1e-6)
            _close(getattr(ours, f"dmoment_d{var}"), expected[:, 3:], 1e-6)


def test_the_reference_pass_is_nedyns_newton_euler(case):
    """The complex-step oracle is trusted only once it gives nedyn's loads on real inputs."""
    for robot, states, fext, fext_axes in _variants(case):
        for axes in ("world", "local"):
            tau, wrench = reference_loads(robot.compiled.array, *states, fext, fext_axes == "world", axes == "local")
            loads = nedyn.joint_loads(robot, *states, fext, axes, fext_axes)
            _close(tau, loads.tau, 1e-11)
            _close(wrench, loads.wrench, 1e-11)


@pytest.mark.parametrize("axes", ["world", "local"])
def test_derivatives_against_complex_steps(case, axes):
    """Complex steps have no subtraction: exact to rounding, so 1e-9 holds (and the torques' too)."""
    for robot, states, fext, fext_axes in _variants(case):
        ours = nedyn.joint_loads_derivatives(robot, *states, fext, axes=axes, f_ext_axes=fext_axes)
        for which in range(3):
            dtau, dwrench = complex_step(robot.compiled.array, *states, which, fext, fext_axes == "world",
                                         axes == "local")
            _close(ours.dwrench[which], dwrench, 1e-9)
            _close(ours.dtau[which], dtau, 1e-9)


def test_coulomb_friction_has_derivative_zero_also_at_rest():
    """The documented convention: d(c sign(qd))/dqd = 0 everywhere, qd = 0 included, so dtau/dqd[i, i] there
    is the frictionless one plus the viscous coefficient; a central difference straddling 0 sees the jump."""
    robot = nedyn.lecture_arm()
    viscous, coulomb = np.array([0.3, 0.2]), np.array([1.5, 0.7])
    rough = robot.with_joint_params(viscous=viscous, coulomb=coulomb)
    q, qd, qdd = np.array([0.4, -0.9]), np.array([0.0, 0.8]), np.array([0.5, -1.0])
    got = nedyn.inverse_dynamics_derivatives(rough, q, qd, qdd)
    smooth = nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd)
    np.testing.assert_allclose(got.dtau_dqd, smooth.dtau_dqd + np.diag(viscous), rtol=0, atol=1e-13)
    np.testing.assert_allclose(got.dtau_dq, smooth.dtau_dq, rtol=0, atol=1e-13)

    def tau(a, b, c):
        return nedyn.inverse_dynamics(rough, a, b, c)
    jump = central(tau, (q, qd, qdd), 1, 2)[0, 0] - got.dtau_dqd[0, 0]
    assert jump == pytest.approx(2 * coulomb[0] / (2 * H), rel=1e-6)
    loads = nedyn.joint_loads_derivatives(rough, q, qd, qdd)
    np.testing.assert_allclose(loads.dtau_dqd, got.dtau_dqd, rtol=0, atol=1e-13)
    forward = nedyn.forward_dynamics_derivatives(rough, q, qd, got.tau)
    np.testing.assert_allclose(forward.dqdd_dqd, -np.linalg.solve(got.M, got.dtau_dqd), rtol=0, atol=1e-12)
