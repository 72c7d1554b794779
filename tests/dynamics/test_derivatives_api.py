"""The derivative functions as callers meet them: shapes and broadcasting, input forms, frozen results, errors."""

import dataclasses

import numpy as np
import pytest

import nedyn


def test_shapes_broadcast_and_views():
    arm = nedyn.lecture_arm()
    q = np.random.default_rng(1).uniform(-1, 1, (3, 4, 2))
    qd, qdd = np.array([0.5, -0.2]), np.zeros((4, 2))
    ours = nedyn.inverse_dynamics_derivatives(arm, q, qd, qdd)
    assert ours.tau.shape == (3, 4, 2) and ours.dtau_dq.shape == ours.dtau_dqd.shape == ours.M.shape == (3, 4, 2, 2)
    np.testing.assert_allclose(ours.M, nedyn.mass_matrix(arm, q), rtol=0, atol=1e-13)
    loads = nedyn.joint_loads_derivatives(arm, q, qd, qdd, axes="local")
    assert loads.dforce_dq.shape == loads.dmoment_dqdd.shape == (3, 4, 2, 3, 2) and loads.axes == "local"
    assert loads.force.shape == (3, 4, 2, 3) and loads.dtau_dqd.shape == (3, 4, 2, 2)
    np.testing.assert_allclose(loads.M, ours.M, rtol=0, atol=1e-13)
    np.testing.assert_allclose(loads.dtau_dq, ours.dtau_dq, rtol=0, atol=1e-12)
    forward = nedyn.forward_dynamics_derivatives(arm, q, qd, ours.tau)
    assert forward.Minv.shape == (3, 4, 2, 2)
    np.testing.assert_allclose(forward.Minv @ ours.M, np.broadcast_to(np.eye(2), (3, 4, 2, 2)), rtol=0, atol=1e-12)
    assert nedyn.inverse_dynamics_derivatives(arm, q[:, :0], qd, qdd[:0]).M.shape == (3, 0, 2, 2)


def test_lists_and_one_row_batches_take_the_small_call_path():
    arm = nedyn.lecture_arm()
    plain = nedyn.inverse_dynamics_derivatives(arm, np.array([0.3, 0.1]), np.array([1.0, 0.0]), np.zeros(2))
    listed = nedyn.inverse_dynamics_derivatives(arm, [0.3, 0.1], (1, 0), [0, 0])
    np.testing.assert_array_equal(listed.dtau_dq, plain.dtau_dq)
    row = nedyn.forward_dynamics_derivatives(arm, [[0.3, 0.1]], [[1.0, 0.0]], [[0.0, 0.0]])
    assert row.dqdd_dq.shape == (1, 2, 2) and row.qdd.shape == (1, 2)


def test_results_are_frozen():
    ours = nedyn.inverse_dynamics_derivatives(nedyn.lecture_arm(), [0, 0], [0, 0], [0, 0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        ours.M = None


def test_bad_inputs_are_named():
    arm = nedyn.lecture_arm()
    zero = [0.0, 0.0]
    with pytest.raises(ValueError, match="qd contains NaN"):
        nedyn.inverse_dynamics_derivatives(arm, zero, [np.nan, 0.0], zero)
    with pytest.raises(ValueError, match=r"q contains NaN.*batch index \(1,\)"):
        nedyn.forward_dynamics_derivatives(arm, [[0.0, 0.0], [np.inf, 0.0]], zero, zero)
    with pytest.raises(ValueError, match="qdd: expected shape"):
        nedyn.joint_loads_derivatives(arm, zero, zero, [0.0])
    with pytest.raises(ValueError, match=r"f_ext: expected shape \(\.\.\., 2, 6\)"):
        nedyn.inverse_dynamics_derivatives(arm, zero, zero, zero, f_ext=np.zeros(6))
    with pytest.raises(ValueError, match="f_ext_axes: expected 'world' or 'local'"):
        nedyn.forward_dynamics_derivatives(arm, zero, zero, zero, f_ext=np.zeros((2, 6)), f_ext_axes="body")
    with pytest.raises(ValueError, match="axes: expected 'world' or 'local'"):
        nedyn.joint_loads_derivatives(arm, zero, zero, zero, axes="base")
    massless = nedyn.planar_2r(m2=0.0, I2=0.0)
    with pytest.raises(nedyn.ModelError, match="the mass matrix is singular"):
        nedyn.forward_dynamics_derivatives(massless, zero, zero, zero)
