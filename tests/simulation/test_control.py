"""Computed torque and PD + gravity on a simulated plant, with and without a payload the model does not know."""

import numpy as np
import pytest

import nedyn

GOAL = np.array([1.0, -0.6])


def _track(plant, model, dt=None):
    traj = nedyn.quintic([0.0, 0.0], GOAL, 1.5)
    ctl = nedyn.ComputedTorque(model, kp=100.0, kd=20.0)
    return nedyn.simulate(plant, [0.0, 0.0], None, 2.0, controller=ctl, reference=traj, dt=dt)


def test_computed_torque_tracks_with_the_exact_model_and_not_with_an_unknown_payload():
    arm = nedyn.planar_2r()
    loaded = arm.with_payload(5.0, [1.0, 0.0, 0.0])       # 5 kg at the tool point, l2 = 1 m along link 2
    exact = _track(arm, arm)
    assert exact.success
    assert np.max(exact.peak_error()) < 1e-3
    np.testing.assert_allclose(exact.q[-1], GOAL, atol=1e-3)
    unknown = _track(loaded, arm)
    assert np.max(unknown.peak_error()) > 30 * max(np.max(exact.peak_error()), 1e-4)
    assert np.max(unknown.peak_error()) > 0.05
    calibrated = _track(loaded, loaded)
    assert np.max(calibrated.peak_error()) < 1e-3


def test_sampled_computed_torque_tracks():
    arm = nedyn.planar_2r()
    res = _track(arm, arm, dt=0.002)
    assert res.success
    assert np.max(res.peak_error()) < 5e-3
    np.testing.assert_allclose(res.t[1] - res.t[0], 0.002)


def test_pd_gravity_regulates_to_the_set_point():
    arm = nedyn.planar_2r()
    ctl = nedyn.PDGravity(arm, kp=[60.0, 30.0], kd=[15.0, 8.0])
    res = nedyn.simulate(arm, [0.0, 0.0], None, 6.0, controller=ctl, reference=GOAL, output_dt=0.01)
    np.testing.assert_allclose(res.q[-1], GOAL, atol=1e-4)
    # without the gravity term the same PD sags under gravity
    sag = nedyn.simulate(arm, [0.0, 0.0], None, 6.0, controller=nedyn.PDGravity(arm.replace(gravity=(0, 0, 0)),
                         kp=[60.0, 30.0], kd=[15.0, 8.0]), reference=GOAL, output_dt=0.01)
    assert np.max(np.abs(sag.q[-1] - GOAL)) > 0.05


def test_gains_are_checked():
    arm = nedyn.planar_2r()
    with pytest.raises(ValueError, match="kp"):
        nedyn.ComputedTorque(arm, kp=[1.0, 2.0, 3.0], kd=1.0)
    with pytest.raises(ValueError, match="kd"):
        nedyn.PDGravity(arm, kp=1.0, kd=-1.0)
