"""The analytic derivatives and the Christoffel C against Pinocchio on the seven URDFs of the suite.

Models without friction on both sides (``joint_dynamics=False``: Pinocchio's rnea has none); every
other state with the same random armature in both (Pinocchio's ``model.armature``), and each state
with and without a random wrench on every body in local axes (Pinocchio's ``fext``).  Errors are
relative to the largest entry of Pinocchio's result, or 1.
"""

import numpy as np
import pytest
from conftest import URDFS, pin_config, urdf_path

import nedyn

pin = pytest.importorskip("pinocchio")

STATES = 20
TOL = 1e-9


def _close(actual, expected, tol=TOL):
    scale = max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale)


def _symmetric(upper):
    """Pinocchio fills only the upper triangle of M and M^-1."""
    return np.triu(upper) + np.triu(upper, 1).T


def _forces(model, wrench):
    out = [pin.Force.Zero() for _ in range(model.njoints)]
    for i, w in enumerate(wrench):
        out[i + 1] = pin.Force(w[:3], w[3:])
    return out


@pytest.fixture(scope="module", params=sorted(URDFS))
def case(request):
    """(robot, Pinocchio model, the same two with armature, states, wrenches) of one URDF."""
    path = urdf_path(request.param)
    robot, model = nedyn.from_urdf(path, joint_dynamics=False), pin.buildModelFromUrdf(path)
    rng = np.random.default_rng(sum(map(ord, request.param)))
    n = robot.n
    armature = rng.uniform(0.01, 0.5, n)
    armed, armed_model = robot.with_joint_params(armature=armature), pin.buildModelFromUrdf(path)
    armed_model.armature = armature
    shape = (STATES, n)
    states = rng.uniform(-np.pi, np.pi, shape), rng.uniform(-3, 3, shape), rng.uniform(-10, 10, shape)
    return (robot, model), (armed, armed_model), states, rng.normal(size=(STATES, n, 6)) * 10


def _pairs(case):
    """Per state k: (robot, model, q, qd, qdd, pinocchio q); armature on every other state."""
    plain, armed, (q, qd, qdd), _ = case
    for k in range(STATES):
        robot, model = plain if k % 2 == 0 else armed
        yield k, robot, model, q[k], qd[k], qdd[k], pin_config(model, q[k])


def test_inverse_dynamics_derivatives_match_compute_rnea_derivatives(case):
    wrenches = case[3]
    for k, robot, model, q, qd, qdd, qp in _pairs(case):
        data = model.createData()
        for fext in (None, wrenches[k]):
            extra = () if fext is None else (_forces(model, fext),)
            ours = nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd, fext, f_ext_axes="local")
            dq, dv, mass = pin.computeRNEADerivatives(model, data, qp, qd, qdd, *extra)
            _close(ours.tau, data.tau)
            _close(ours.dtau_dq, dq)
            _close(ours.dtau_dqd, dv)
            _close(ours.M, _symmetric(mass))


def test_forward_dynamics_derivatives_match_compute_aba_derivatives(case):
    wrenches = case[3]
    for k, robot, model, q, qd, qdd, qp in _pairs(case):
        data = model.createData()
        for fext in (None, wrenches[k]):
            extra = () if fext is None else (_forces(model, fext),)
            tau = pin.rnea(model, data, qp, qd, qdd, *extra).copy()
            ours = nedyn.forward_dynamics_derivatives(robot, q, qd, tau, fext, f_ext_axes="local")
            ddq, ddv, minv = pin.computeABADerivatives(model, data, qp, qd, tau, *extra)
            _close(ours.qdd, data.ddq)
            _close(ours.dqdd_dq, ddq)
            _close(ours.dqdd_dqd, ddv)
            _close(ours.Minv, _symmetric(minv))


def test_coriolis_matrix_equals_pinocchios_christoffel_matrix(case):
    """At the same 20 states, armature on every other one (which C does not see)."""
    for _, robot, model, q, qd, _, qp in _pairs(case):
        _close(nedyn.coriolis_matrix(robot, q, qd), pin.computeCoriolisMatrix(model, model.createData(), qp, qd))


def test_batches_equal_single_calls(case):
    """The block kernels (the batch runner) against the single entries, with and without wrenches."""
    _, (robot, _), (q, qd, qdd), wrenches = case
    batch = nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd)
    with_fext = nedyn.inverse_dynamics_derivatives(robot, q, qd, qdd, wrenches)
    tau = nedyn.inverse_dynamics(robot, q, qd, qdd)
    forward = nedyn.forward_dynamics_derivatives(robot, q, qd, tau)
    cor = nedyn.coriolis_matrix(robot, q, qd)
    assert batch.dtau_dq.shape == forward.Minv.shape == cor.shape == (STATES, robot.n, robot.n)
    for k in range(0, STATES, 5):
        single = nedyn.inverse_dynamics_derivatives(robot, q[k], qd[k], qdd[k])
        for name in ("tau", "dtau_dq", "dtau_dqd", "M"):
            _close(getattr(batch, name)[k], getattr(single, name), 1e-12)
        one = nedyn.inverse_dynamics_derivatives(robot, q[k], qd[k], qdd[k], wrenches[k])
        _close(with_fext.dtau_dq[k], one.dtau_dq, 1e-12)
        fd = nedyn.forward_dynamics_derivatives(robot, q[k], qd[k], tau[k])
        for name in ("qdd", "dqdd_dq", "dqdd_dqd", "Minv"):
            _close(getattr(forward, name)[k], getattr(fd, name), 1e-12)
        _close(cor[k], nedyn.coriolis_matrix(robot, q[k], qd[k]), 1e-12)
