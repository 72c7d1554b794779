"""Payload identification: the issue's accuracy cases (fixed seeds), consistency, identifiability, bad input."""

import re
import warnings

import numpy as np
import payload_cases as cases
import pytest
from conftest import urdf_path

import nedyn
from nedyn.identification import consistency, experiment


@pytest.fixture(scope="module")
def ur5():
    return nedyn.from_urdf(urdf_path("ur5"))


def test_clean_case(ur5):
    data = cases.clean(ur5, seed=0)
    est = nedyn.identify_payload(**data)
    mass, com, inertia = cases.errors(est)
    assert mass < 1e-3 and com < 0.5e-3 and inertia < 0.05
    assert set(est.identifiable) == set(consistency.NAMES)
    # the reported uncertainty is honest: errors within 4 standard deviations
    assert abs(est.mass - cases.MASS) < 4 * est.mass_std
    assert np.all(np.abs(est.com - cases.COM) < 4 * est.com_std)
    assert est.condition < 100
    assert est.fit_ok and est.warnings == ()        # no false alarm
    # the residual is the noise: 1 % of each joint's rms torque, and nearly all of the noise (10 parameters
    # fitted to 30,006 rows leave it almost whole)
    assert est.residual.shape == data["tau"].shape
    truth = ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA)
    noise = data["tau"] - nedyn.inverse_dynamics(truth, data["q"], data["qd"], data["qdd"])
    rms = lambda x: np.sqrt(np.mean(x ** 2, axis=0))   # noqa: E731
    np.testing.assert_allclose(rms(est.residual) / rms(noise), 1.0, rtol=0.01)
    np.testing.assert_allclose(rms(est.residual) / rms(data["tau"]), 0.01, rtol=0.05)


def test_realistic_case(ur5):
    data = cases.realistic(ur5, seed=0)
    est = nedyn.identify_payload(**data)
    mass, com, inertia = cases.errors(est)
    assert mass < 5e-3 and com < 1e-3 and inertia < 0.10
    assert est.fit_ok and est.warnings == ()
    # the model's 5 % errors cancel in the unloaded run; what is left is honest about its size
    assert abs(est.mass - cases.MASS) < 3 * est.mass_std and np.all(np.abs(est.com - cases.COM) < 4 * est.com_std)
    assert "tau_unloaded" in est.notes[1] and "Savitzky-Golay" in est.notes[0]


def test_realistic_without_unloaded_run_keeps_the_model_error(ur5):
    """Without the unloaded run the 5 % model error lands in the payload; identifying friction jointly cannot fix
    that."""
    data = cases.realistic(ur5, seed=0)
    data.pop("tau_unloaded")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        est = nedyn.identify_payload(**data, friction=True)
    assert est.friction is not None and est.friction.shape == (12,)
    assert cases.errors(est)[0] > 5e-3      # the model's errors are not cancelled
    # nor can the fit see them (the wrist's 5 % mass error is indistinguishable from payload), but the
    # standard deviations are honest enough to reach the error
    assert est.fit_ok
    assert abs(est.mass - cases.MASS) < 3 * est.mass_std and np.all(np.abs(est.com - cases.COM) < 3 * est.com_std)


def test_friction_identified_jointly_with_an_exact_model(ur5):
    rng = np.random.default_rng(7)
    traj = nedyn.excitation_trajectory(ur5, 6.0, seed=3, iterations=10)
    plant = ur5.with_joint_params(viscous=cases.VISCOUS, coulomb=cases.COULOMB)
    t, q, qd, qdd, tau = experiment.measure(plant.with_payload(cases.MASS, cases.COM, cases.INERTIA), traj, 500,
                                            0.005, 0.0, rng)
    est = nedyn.identify_payload(ur5, t, q, tau, qd=qd, qdd=qdd, friction=True)
    assert abs(est.mass - cases.MASS) / cases.MASS < 2e-3
    assert est.fit_ok
    np.testing.assert_allclose(est.friction[:6], cases.VISCOUS, rtol=0.05)
    np.testing.assert_allclose(est.friction[6:], cases.COULOMB, rtol=0.05)


def test_planar_two_link_reports_exactly_four_identifiable():
    robot = nedyn.planar_2r(m1=2.0, m2=1.5, l1=0.7, l2=0.5)
    traj = nedyn.excitation_trajectory(robot, 5.0, seed=0, iterations=10)
    mass, com, inertia = 0.8, np.array([0.12, -0.04, 0.03]), np.diag([0.004, 0.005, 0.006])
    t, q, qd, qdd, tau = experiment.measure(robot.with_payload(mass, com, inertia), traj, 200)
    est = nedyn.identify_payload(robot, t, q, tau, qd=qd, qdd=qdd)
    assert est.identifiable == ("mass", "com_x", "com_y", "izz") and est.fit_ok
    assert set(est.not_identifiable) == {"com_z", "ixx", "ixy", "iyy", "ixz", "iyz"}
    assert abs(est.mass - mass) < 1e-6
    np.testing.assert_allclose(est.com[:2], com[:2], atol=1e-6)
    assert abs(est.inertia[2, 2] - inertia[2, 2]) < 1e-6
    assert not est.constrained      # least squares kept in the seen directions, completed consistently
    assert np.isnan(est.com[2]) and np.isnan(est.inertia[0, 0]) and not np.isnan(est.mass_std)
    assert "not identifiable" in est.report()
    # the completed model is consistent and reproduces the torques
    loaded = est.to_robot(robot)
    np.testing.assert_allclose(nedyn.inverse_dynamics(loaded, q, qd, qdd), tau, atol=1e-6)


def test_constrained_solve_gives_a_consistent_body(ur5):
    """A thin rod (principal moments at the triangle inequality's edge) with noise: plain least squares breaks
    consistency; the constrained answer does not, and stays close."""
    rng = np.random.default_rng(11)
    traj = nedyn.excitation_trajectory(ur5, 4.0, seed=5, iterations=5)
    rod = np.diag([1e-3, 1e-3, 1e-7])
    t, q, qd, qdd, tau = experiment.measure(ur5.with_payload(0.5, [0, 0, 0.05], rod), traj, 250, 0.05, 0.0, rng)
    plain = nedyn.identify_payload(ur5, t, q, tau, qd=qd, qdd=qdd, consistent=False)
    est = nedyn.identify_payload(ur5, t, q, tau, qd=qd, qdd=qdd)
    assert not consistency.is_consistent(plain.parameters)
    assert est.constrained and consistency.is_consistent(est.parameters)
    assert est.fit_ok           # 5 % torque noise is no misfit: it is white
    ev = np.linalg.eigvalsh(est.inertia)
    assert est.mass > 0 and ev[0] > 0 and ev[0] + ev[1] >= ev[2] - 1e-12
    assert abs(est.mass - 0.5) < 0.05
    nedyn.Body("x", "x", -1, mass=est.mass, com=est.com, inertia=est.inertia)   # accepted by the model


def test_positions_only_matches_given_rates(ur5):
    data = cases.clean(ur5, seed=1)
    given = nedyn.identify_payload(**data)
    data.pop("qd"), data.pop("qdd")
    estimated = nedyn.identify_payload(**data)
    assert abs(estimated.mass - given.mass) < 2e-3
    assert given.fit_ok and estimated.fit_ok


def test_validation_and_report(ur5, tmp_path):
    data = cases.clean(ur5, seed=0)
    est = nedyn.identify_payload(**data)
    other = nedyn.excitation_trajectory(ur5, 3.0, seed=9, iterations=2)
    t, q, qd, qdd, tau = experiment.measure(ur5.with_payload(cases.MASS, cases.COM, cases.INERTIA), other, 200)
    est = est.validate(ur5, t, q, tau, qd=qd, qdd=qdd)
    assert est.validation["overall"] < 0.02
    text = est.report()
    assert "Validation on a second run" in text and "| mass |" in text
    from nedyn.plotting.identification import write_report

    paths = write_report(est, str(tmp_path))
    assert all((tmp_path / p).exists() for p in ("report.md", "torques.png", "validation.png"))
    with pytest.raises(FileExistsError):
        write_report(est, str(tmp_path))
    assert len(paths) == 3


def test_identification_time_is_reasonable(ur5):
    """Not a timing test (see benchmarks/); only a guard that 5,000 samples are not quadratic in anything."""
    data = cases.clean(ur5, seed=0)
    import time

    start = time.process_time()      # CPU seconds: what other processes do does not count
    nedyn.identify_payload(**data)
    assert time.process_time() - start < 30


# --- bad input -----------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def log(ur5):
    traj = nedyn.excitation_trajectory(ur5, 2.0, seed=0, iterations=1)
    t, q, _, _, tau = experiment.measure(ur5.with_payload(1.0, [0, 0, 0.05]), traj, 200)
    return dict(robot=ur5, t=t, q=q, tau=tau)


def test_nan_is_named(log):
    bad = dict(log, tau=log["tau"].copy())
    bad["tau"][17, 3] = np.nan
    with pytest.raises(ValueError, match=r"tau: NaN .* sample 17, joint 4"):
        nedyn.identify_payload(**bad)


def test_non_monotonic_time(log):
    t = log["t"].copy()
    t[10], t[11] = t[11], t[10]
    with pytest.raises(ValueError, match="must increase"):
        nedyn.identify_payload(**dict(log, t=t))


def test_uneven_time_needs_resampling(log):
    t = log["t"].copy()
    t[50:] += 0.003
    with pytest.raises(ValueError, match=r"uneven time stamps.*resample"):
        nedyn.identify_payload(**dict(log, t=t))


def test_too_few_samples(log):
    with pytest.raises(ValueError, match="too few"):
        nedyn.identify_payload(log["robot"], log["t"][:20], log["q"][:20], log["tau"][:20])


def test_wrong_shape(log):
    with pytest.raises(ValueError, match=r"tau_unloaded: expected shape \(401, 6\)"):
        nedyn.identify_payload(**log, tau_unloaded=np.zeros((401, 5)))


def test_motion_that_does_not_excite_names_the_joints(ur5):
    """Only joint 1 (vertical axis) turns: six of the ten directions are seen, and the warning names
    the joints to move.  (Joints 1-3 alone would see all ten: the payload still turns about two axes.)"""
    traj = nedyn.excitation_trajectory(ur5, 4.0, seed=0, iterations=1)
    t = np.arange(801) / 200.0
    q, qd, qdd = traj(t)
    q[:, 1:], qd[:, 1:], qdd[:, 1:] = 0.3, 0.0, 0.0
    tau = nedyn.inverse_dynamics(ur5.with_payload(2.0, [0.0, 0.02, 0.05], np.diag([0.01, 0.01, 0.02])), q, qd, qdd)
    with pytest.warns(nedyn.IdentificationWarning, match="6 of 10 .* move joints 2, 3, 4, 5 and 6 more"):
        est = nedyn.identify_payload(ur5, t, q, tau, qd=qd, qdd=qdd)
    assert est.identifiable == ("mass",)
    assert np.isnan(est.com).all()


def test_a_log_without_motion_is_an_error(ur5):
    """A robot at rest: a meaningless log for the payload's inertia, refused naming what is missing."""
    t = np.arange(200) / 100.0
    q = np.tile([0.1, -1.0, 1.2, 0.3, 0.5, 0.0], (200, 1))
    z = np.zeros_like(q)
    tau = nedyn.inverse_dynamics(ur5.with_payload(2.0, [0.0, 0.02, 0.05]), q, z, z)
    with pytest.raises(ValueError, match=r"q: no motion: no joint carrying the load moves more than 0\.01 rad"):
        nedyn.identify_payload(ur5, t, q, tau, qd=z, qdd=z)


@pytest.fixture(scope="module")
def planar_log():
    """The planar arm with a 1 kg payload on link 2, 4 s of excitation at 200 Hz, noise-free."""
    arm = nedyn.planar_2r()
    traj = nedyn.excitation_trajectory(arm, 4.0, seed=0, iterations=3)
    t, q, qd, qdd, tau = experiment.measure(arm.with_payload(1.0, (0.1, 0.02, 0.0)), traj, 200)
    return arm, t, q, qd, qdd, tau


def test_a_log_without_torque_signal_is_refused(planar_log):
    arm, t, q, _, _, tau = planar_log
    with pytest.raises(ValueError, match=r"tau: no torque signal: every joint carrying the load reads a constant"):
        nedyn.identify_payload(arm, t, q, np.zeros_like(tau))
    with pytest.raises(ValueError, match=r"tau_unloaded: no torque signal: every joint carrying the load reads a"):
        nedyn.identify_payload(arm, t, q, tau, tau_unloaded=np.zeros_like(tau))
    with pytest.raises(ValueError, match=r"tau_unloaded: equals tau on every joint carrying the load"):
        nedyn.identify_payload(arm, t, q, tau, tau_unloaded=tau.copy())


@pytest.mark.parametrize("smoothing", [-0.1, 0.0, np.inf, np.nan, "0.1", True])
def test_smoothing_must_be_a_positive_finite_number(planar_log, smoothing):
    arm, t, q, _, _, tau = planar_log
    with pytest.raises(ValueError, match=r"smoothing: expected a positive, finite number of seconds"):
        nedyn.identify_payload(arm, t, q, tau, smoothing=smoothing)


def test_a_body_whose_payload_cannot_be_seen_is_named_before_any_nan(planar_log):
    """Link 1 of the planar arm turns about a fixed axis: no motion shows a payload's mass there."""
    arm, t, q, qd, qdd, tau = planar_log
    with pytest.warns(nedyn.IdentificationWarning, match=r"body 'link1': mass, com_x, .* cannot be identified"):
        est = nedyn.identify_payload(arm, t, q, tau, qd=qd, qdd=qdd, frame=0)
    assert np.isnan(est.mass) and "mass" in est.not_identifiable


def test_noise_free_log_without_payload_gives_zero_mass_not_a_lapack_error(planar_log):
    arm, t, q, qd, qdd, _ = planar_log
    tau = nedyn.inverse_dynamics(arm, q, qd, qdd)            # the bare arm: no load at all
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        est = nedyn.identify_payload(arm, t, q, tau, qd=qd, qdd=qdd)
    assert est.mass == pytest.approx(0.0, abs=1e-12)
    assert np.isnan(est.com).all() and np.isnan(est.inertia).all()
    messages = [str(w.message) for w in caught]
    assert any(re.search(r"the estimated payload mass is \S+ kg: the log shows no load on body 'link2'", m)
               for m in messages)
    assert all(issubclass(w.category, nedyn.IdentificationWarning) for w in caught)    # no RuntimeWarning


def test_base_parameters_needs_samples():
    with pytest.raises(ValueError, match=r"samples: expected a whole number >= 1, got 0"):
        nedyn.base_parameters(nedyn.planar_2r(), samples=0)
    with pytest.raises(ValueError, match=r"tol: expected a positive, finite number, got -1"):
        nedyn.base_parameters(nedyn.planar_2r(), tol=-1)
