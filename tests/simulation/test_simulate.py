"""Simulation: closed-form free fall, energy conservation, friction, joint limits, failures, the result's files."""

import time

import numpy as np
import pytest
from conftest import urdf_path

import nedyn
from nedyn.logs.tables import read_csv


def _slider(mass=2.0, lower=-np.inf, upper=np.inf):
    """One vertical prismatic joint: free fall is q(t) = -g t^2 / 2."""
    body = nedyn.Body("slider", "slide", -1, joint_type="prismatic", axis=(0, 0, 1), mass=mass,
                      inertia=np.eye(3) * 0.01, lower=lower, upper=upper)
    return nedyn.Robot(bodies=(body,), gravity=(0, 0, -9.81))


def test_free_fall_matches_closed_form():
    res = nedyn.simulate(_slider(), [0.0], [1.0], 1.0)
    assert res.success
    np.testing.assert_allclose(res.q[:, 0], res.t - 0.5 * 9.81 * res.t ** 2, atol=1e-9)
    np.testing.assert_allclose(res.qd[:, 0], 1.0 - 9.81 * res.t, atol=1e-9)
    np.testing.assert_allclose(res.qdd, -9.81, atol=1e-9)
    np.testing.assert_allclose(res.t[[0, -1]], [0.0, 1.0])


def _energy(robot, res):
    return nedyn.kinetic_energy(robot, res.q, res.qd) + nedyn.potential_energy(robot, res.q)


def test_frictionless_2r_keeps_its_energy_over_5s():
    robot = nedyn.planar_2r()
    res = nedyn.simulate(robot, [0.0, 0.3], None, 5.0)   # released from rest, passive
    assert res.success and res.t[-1] == 5.0
    energy = _energy(robot, res)
    swing = np.ptp(nedyn.potential_energy(robot, res.q))
    assert swing > 1.0                                   # it really moved
    assert np.max(np.abs(energy - energy[0])) <= 1e-6 * swing
    assert np.all(res.tau == 0)


def test_frictionless_spatial_arm_keeps_its_energy():
    robot = nedyn.from_urdf(urdf_path("ur5")).with_joint_params(viscous=0.0, coulomb=0.0)
    res = nedyn.simulate(robot, np.full(6, 0.3), None, 1.0, output_dt=0.01)
    energy = _energy(robot, res)
    swing = np.ptp(nedyn.potential_energy(robot, res.q))
    assert swing > 1.0
    assert np.max(np.abs(energy - energy[0])) <= 1e-6 * swing


def test_viscous_friction_dissipates_energy():
    robot = nedyn.planar_2r().with_joint_params(viscous=0.2)
    res = nedyn.simulate(robot, [0.0, 0.0], None, 3.0, output_dt=0.01)
    energy = _energy(robot, res)
    assert np.all(np.diff(energy) <= 1e-9)
    assert energy[-1] < energy[0] - 0.5


def test_joint_limit_reached_is_reported():
    robot = _slider(lower=-0.5)
    res = nedyn.simulate(robot, [0.0], [0.0], 1.0)
    assert res.success
    assert len(res.limit_events) == 1
    event = res.limit_events[0]
    assert (event.joint, event.side, event.limit) == ("slide", "lower", -0.5)
    np.testing.assert_allclose(event.t, np.sqrt(2 * 0.5 / 9.81), rtol=1e-8)
    stopped = nedyn.simulate(robot, [0.0], [0.0], 1.0, stop_at_limits=True)
    assert not stopped.success and "limit" in stopped.message
    np.testing.assert_allclose(stopped.failure_time, event.t, rtol=1e-8)
    assert stopped.t[-1] <= event.t


def test_fixed_step_mode_holds_the_torque_between_samples():
    robot = _slider()
    calls = []

    def controller(t, q, qd, ref):
        calls.append(t)
        return np.array([2.0 * 9.81 + 4.0 * t])     # changes in time: held per sample

    res = nedyn.simulate(robot, [0.0], [0.0], 0.5, controller=controller, dt=0.1)
    np.testing.assert_allclose(res.t, np.arange(6) * 0.1, atol=1e-12)
    np.testing.assert_allclose(res.tau[:, 0], 2.0 * 9.81 + 4.0 * res.t)
    # net acceleration is 2 t_k (m = 2 kg) on [t_k, t_k + dt): integrate the staircase by hand
    acc = 2.0 * res.t[:-1]
    qd = np.concatenate([[0.0], np.cumsum(acc * 0.1)])
    q = np.concatenate([[0.0], np.cumsum(qd[:-1] * 0.1 + 0.5 * acc * 0.01)])
    np.testing.assert_allclose(res.qd[:, 0], qd, atol=1e-9)
    np.testing.assert_allclose(res.q[:, 0], q, atol=1e-9)


def test_open_loop_torque_profile():
    robot = _slider()
    torque = nedyn.torque_profile([0.0, 1.0], [[2.0 * 9.81], [2.0 * 9.81 + 2.0]])   # net force 2 t: a = t
    res = nedyn.simulate(robot, [0.0], [0.0], 1.0, torque=torque)
    np.testing.assert_allclose(res.q[:, 0], res.t ** 3 / 6, atol=1e-9)
    np.testing.assert_allclose(res.tau[:, 0], 2.0 * 9.81 + 2.0 * res.t, atol=1e-12)


def test_controller_returning_the_wrong_shape_is_an_error():
    with pytest.raises(ValueError, match=r"controller returned shape \(3,\)"):
        nedyn.simulate(nedyn.planar_2r(), [0, 0], None, 1.0, controller=lambda t, q, qd, ref: np.zeros(3))


def test_non_finite_start_and_singular_model_raise():
    with pytest.raises(ValueError, match="q0 contains NaN"):
        nedyn.simulate(nedyn.planar_2r(), [np.nan, 0], None, 1.0)
    with pytest.raises(nedyn.ModelError, match="singular"):
        nedyn.simulate(nedyn.planar_2r(m2=0.0, I2=0.0), [0, 0], None, 1.0)


def test_torque_turning_nan_flags_the_run_as_failed():
    res = nedyn.simulate(nedyn.planar_2r(), [0, 0], None, 1.0,
                         torque=lambda t: np.array([np.nan if t > 0.4 else 0.0, 0.0]))
    assert not res.success
    assert "not finite" in res.message
    assert 0.39 < res.failure_time <= 0.41
    assert np.all(np.isfinite(res.q)) and res.t[-1] <= 0.41


def test_diverging_sampled_loop_is_flagged():
    robot = nedyn.planar_2r()
    ctl = nedyn.ComputedTorque(robot, kp=4e4, kd=400.0)      # far too stiff for a 50 ms sampling period
    res = nedyn.simulate(robot, [0, 0], None, 5.0, controller=ctl, reference=[1.0, 0.0], dt=0.05)
    assert not res.success
    assert "diverged" in res.message or "not finite" in res.message
    assert res.failure_time < 5.0
    assert np.all(np.isfinite(res.q)) and np.all(np.isfinite(res.tau))


def test_csv_and_dataframe(tmp_path):
    robot = nedyn.planar_2r()
    traj = nedyn.quintic([0, 0], [0.5, 0.2], 0.2)
    res = nedyn.simulate(robot, [0, 0], None, 0.2, controller=nedyn.ComputedTorque(robot, 100, 20),
                         reference=traj, output_dt=0.05)
    path = tmp_path / "run.csv"
    res.to_csv(str(path))
    header, data = read_csv(str(path))
    assert header[:3] == ["t", "q1", "q2"] and "tau2" in header and "q_ref1" in header
    np.testing.assert_allclose(data[:, header.index("qd2")], res.qd[:, 1], rtol=1e-9, atol=1e-12)
    with pytest.raises(FileExistsError):
        res.to_csv(str(path))
    res.to_csv(str(path), force=True)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="needs pandas"):
            res.to_dataframe()
    else:
        frame = res.to_dataframe()
        np.testing.assert_allclose(frame["q1"].to_numpy(), res.q[:, 0])


def test_fixed_step_with_a_period_that_does_not_divide_the_duration():
    robot = _slider()
    res = nedyn.simulate(robot, [0.0], [0.0], 0.1, torque=[2.0 * 9.81 + 2.0], dt=0.03)   # net acceleration 1
    np.testing.assert_allclose(res.t, [0.0, 0.03, 0.06, 0.09, 0.1], atol=1e-12)
    np.testing.assert_allclose(res.q[:, 0], 0.5 * res.t ** 2, atol=1e-10)


def test_progress_bar_on_request_only(capsys):
    arm = nedyn.planar_2r()
    quiet = nedyn.simulate(arm, [0.3, 0.0], None, 0.2)
    assert "simulate" not in capsys.readouterr().err
    shown = nedyn.simulate(arm, [0.3, 0.0], None, 0.2, progress=True)
    assert "s simulated" in capsys.readouterr().err
    np.testing.assert_array_equal(quiet.q, shown.q)
    shown = nedyn.simulate(arm, [0.3, 0.0], None, 0.2, dt=0.01, progress=True)
    assert "s simulated" in capsys.readouterr().err


def _nan_after(t0):
    return lambda t, q, qd, ref: np.array([np.nan if t >= t0 else 0.0, 0.0])


@pytest.mark.parametrize("kw, message", [
    (dict(torque=lambda t: [np.nan, 0.0]),
     r"torque is not finite \(the open-loop torque\) at t=0 s; nothing was simulated"),
    (dict(controller=_nan_after(0.0)), r"torque is not finite \(the controller's output\) at t=0 s"),
    (dict(controller=lambda t, q, qd, ref: ["a", "b"]),
     r"controller at t=0 s returned \['a', 'b'\], expected 2 numbers"),
    (dict(rtol=0), r"rtol: expected a positive, finite number, got 0"),
    (dict(rtol=1e-20), r"rtol: expected a relative tolerance in \[2.22e-14, 1\)"),
    (dict(rtol=np.nan), r"rtol: expected a positive, finite number, got nan"),
    (dict(atol=-1.0), r"atol: expected a finite, non-negative number, got -1"),
    (dict(max_speed=np.nan), r"max_speed: expected a positive number of rad/s or m/s, got nan"),
    (dict(output_dt=1e-13), r"output_dt: 1 s at 1e-13 s is 1e\+13 samples, more than the 2,000,000 a run records"),
    (dict(dt=1e-300), r"dt: 1 s at 1e-300 s is 1e\+300 samples, more than the 2,000,000"),
    (dict(duration=1e12), r"output_dt: 1e\+12 s at 0.001 s is 1e\+15 samples"),
    (dict(duration=True), r"duration: expected a positive, finite number of seconds, got True"),
])
def test_bad_options_are_value_errors_before_anything_runs(kw, message):
    args = dict(duration=1.0)
    args.update(kw)
    start = time.process_time()
    with pytest.raises(ValueError, match=message):
        nedyn.simulate(nedyn.planar_2r(), [0.0, 0.0], None, **args)
    assert time.process_time() - start < 1.0          # refused up front, nothing allocated or integrated


@pytest.mark.parametrize("dt", [None, 0.01])
def test_controller_turning_nan_mid_run_is_flagged_with_the_samples_before(dt):
    res = nedyn.simulate(nedyn.planar_2r(), [0.0, 0.0], None, 1.0, controller=_nan_after(0.5), dt=dt)
    assert not res.success and "not finite (the controller's output)" in res.message
    assert 0.49 <= res.failure_time <= 0.52 and res.t[-1] <= res.failure_time
    assert np.all(np.isfinite(res.q)) and np.all(np.isfinite(res.tau))


def test_the_private_stop_never_reaches_the_caller():
    """Every way a run can go wrong inside the solver comes back as a flagged result."""
    arm = nedyn.planar_2r(m2=0.0, I2=0.0).with_joint_params(armature=[0.0, 1e-3])
    calls = []

    def ctrl(t, q, qd, ref):        # fine at t = 0, then a NaN on the second call: inside the solver's set-up
        calls.append(t)
        return np.zeros(2) if len(calls) == 1 else np.full(2, np.nan)

    for dt in (None, 0.01):
        calls.clear()
        res = nedyn.simulate(arm, [0.0, 0.0], None, 0.1, controller=ctrl, dt=dt)
        assert isinstance(res, nedyn.SimulationResult) and not res.success
