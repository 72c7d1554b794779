"""The gear makers' selection procedure, the bearing's oscillating motion, the motor, brake and model limits,
each against a published example or a closed form written here."""

import numpy as np
import pytest

import nedyn

RPM = 2 * np.pi / 60          # rad/s per rpm
H = 0.01                      # sampling step of the piecewise-constant cycles (s)


def hub():
    """One massless revolute joint about z: its loads are exactly the reaction to the external wrench."""
    return nedyn.Robot(bodies=(nedyn.Body("hub", "axis", -1),), name="hub")


def piecewise(segments, rest_before, rest_after, radial=0.0):
    """A hub cycle of (output torque N m, output speed rpm, samples) segments between rests of whole samples.

    Each sample stands for H (the two end samples for H / 2), so a rest of k samples at an end
    lasts (k - 1/2) H and a segment of k samples inside lasts k H."""
    qd = [np.zeros(rest_before)] + [np.full(k, rpm * RPM) for _, rpm, k in segments] + [np.zeros(rest_after)]
    torque = [np.zeros(rest_before)] + [np.full(k, tq) for tq, _, k in segments] + [np.zeros(rest_after)]
    qd, torque = np.concatenate(qd)[:, None], np.concatenate(torque)
    wrench = np.zeros((qd.shape[0], 1, 6))
    wrench[:, 0, 5] = -torque          # the environment's moment on the body; the joint answers with +torque
    wrench[:, 0, 0] = -radial
    t = H * np.arange(qd.shape[0])
    return nedyn.duty_cycle(hub(), t, np.cumsum(qd, axis=0) * H, qd, np.zeros_like(qd), f_ext=wrench,
                            f_ext_axes="local")


def test_the_catalogue_worked_example():
    """Honpine, "How to Selection Harmonic Reduction Gear?" (docs/design-loads.md): start 150 N m for 0.2 s at
    10 rpm, 82 N m for 3 s at 20 rpm, stop 130 N m for 0.3 s at 10 rpm, rest 0.2 s; printed: T_av = 89 N m,
    below the 140 N m limit for average torque of an FSG-25; the impact 20 rpm for 0.15 s.  The ratio is
    the largest the 2000 rpm input allows at 20 rpm out: 100."""
    duty = piecewise([(150.0, 10.0, 20), (82.0, 20.0, 300), (130.0, 10.0, 30)], 11, 10)
    check = duty.check({"axis": {"gear": {"ratio": 100, "average_torque_limit": 140, "max_input_speed": 2000,
                                          "estop_torque": 200, "momentary_peak_torque": 369, "estop_duration": 0.15,
                                          "expected_impacts": 500, "max_average_input_speed": 3000}}})
    t_av = check.values["gear.average_torque_limit"][0]
    assert round(t_av) == 89                                                   # the printed digits
    assert t_av == pytest.approx((46_423_080 / 65) ** (1 / 3), rel=1e-12)     # exact, by hand
    assert check.utilisation["gear.average_torque_limit"][0] == pytest.approx(t_av / 140, rel=1e-12)
    assert check.values["gear.max_average_input_speed"][0] == pytest.approx(100 * 65 / 3.7, rel=1e-12)
    assert check.values["gear.max_input_speed"][0] == pytest.approx(2000.0, rel=1e-12)
    # the allowable number of momentary peak torques: 10^4 / (2 n_k i t_k / 60), the impact at 20 rpm
    assert check.allowed_impacts[0] == pytest.approx(1e4 / (2 * 20 * 100 / 60 * 0.15), rel=1e-12) == 1000
    assert check.utilisation["gear.expected_impacts"][0] == pytest.approx(0.5)
    assert check.values["gear.momentary_peak_torque"][0] == 200
    assert check.passed


XARM_GEAR = {"ratio": 100, "rated_torque": 40.0, "rated_input_speed": 2000, "rated_life_h": 7000,
             "average_torque_limit": 49.0, "required_life_h": 20000}


def test_average_torque_above_rated_below_its_limit_passes_with_the_life_it_has():
    """The xArm7-class case: T_av = 44 N m above T_N = 40 N m, below T_A = 49 N m; 2 s at 10 rpm, 2 s rest."""
    duty = piecewise([(44.0, 10.0, 200)], 101, 100)
    check = duty.check({"axis": {"gear": XARM_GEAR}})
    life = 7000 * (2000 / (100 * 10 * 2 / 4)) * (40 / 44) ** 3                # 21,036.8 h
    assert life == pytest.approx(21036.81, abs=0.01)
    assert check.gear_life_h[0] == pytest.approx(life, rel=1e-9)
    assert check.utilisation["gear.average_torque_limit"][0] == pytest.approx(44 / 49, rel=1e-12)
    assert check.utilisation["gear.required_life_h"][0] == pytest.approx(20000 / life, rel=1e-9)
    assert check.passed and "gear.rated_torque" not in check.utilisation
    only_rated = duty.check({"axis": {"gear": {"rated_torque": 40.0}}})
    assert only_rated.passed and np.isnan(only_rated.gear_life_h[0])
    assert any("gear.rated_torque is T_N of the life formula only" in note for note in only_rated.notes)
    assert any("no gear life: it needs gear.ratio, gear.rated_input_speed, gear.rated_life_h" in note
               for note in only_rated.notes)


def lecture_torques(q, qdd, m1=2.0, m2=1.0, l1=1.0, l2=0.8, g=9.81):
    """The lecture arm's joint torques at rest (qd = 0): M(q2) qdd + g(q), slender bars, gravity along -y."""
    lc1, lc2, i1, i2 = l1 / 2, l2 / 2, m1 * l1 ** 2 / 12, m2 * l2 ** 2 / 12
    c2 = np.cos(q[:, 1])
    m11 = i1 + i2 + m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2)
    m12 = i2 + m2 * (lc2 ** 2 + l1 * lc2 * c2)
    m22 = i2 + m2 * lc2 ** 2
    g1 = (m1 * lc1 + m2 * l1) * g * np.cos(q[:, 0]) + m2 * lc2 * g * np.cos(q[:, 0] + q[:, 1])
    g2 = m2 * lc2 * g * np.cos(q[:, 0] + q[:, 1])
    return np.stack([m11 * qdd[:, 0] + m12 * qdd[:, 1] + g1, m12 * qdd[:, 0] + m22 * qdd[:, 1] + g2], axis=1)


def resting_cycle(robot):
    """The arm held at a few positions (qd = qdd = 0), 0.1 s each."""
    q = np.repeat(np.array([[0.0, 0.0], [0.4, -0.9], [1.2, 0.5], [-0.3, 2.0]]), 10, axis=0)
    return nedyn.duty_cycle(robot, 0.01 * np.arange(q.shape[0]), q, np.zeros_like(q), np.zeros_like(q)), q


def test_impact_torque_from_the_estop_deceleration_and_the_brake_and_effort_limits():
    arm = nedyn.lecture_arm()
    bodies = list(arm.bodies)
    bodies[0] = bodies[0].replace(effort_limit=20.0)
    arm = arm.replace(bodies=tuple(bodies))
    duty, q = resting_cycle(arm)
    check = duty.check({"joint1": {"gear": {"ratio": 50, "estop_deceleration": 8.0, "momentary_peak_torque": 60},
                                   "brake": {"holding_torque": 0.5}}})
    zeros = np.zeros_like(q)
    stop = [lecture_torques(q, np.where([True, False], sign * 8.0, zeros)) for sign in (1, -1)]
    impact = max(np.abs(s[:, 0]).max() for s in stop)
    assert check.impact_torque[0] == pytest.approx(impact, rel=1e-12)
    assert check.utilisation["gear.momentary_peak_torque"][0] == pytest.approx(impact / 60, rel=1e-12)
    gravity = np.abs(lecture_torques(q, zeros)[:, 0]).max()
    assert check.values["brake.holding_torque"][0] == pytest.approx(1.5 * gravity / 50, rel=1e-12)   # default 1.5
    assert check.utilisation["model.effort_limit"][0] == pytest.approx(gravity / 20, rel=1e-12)
    assert not check.passed and ("joint1", "model.effort_limit", pytest.approx(gravity / 20)) in check.failures()
    assert np.isnan(check.utilisation["model.effort_limit"][1])          # no limit in the model: nothing checked


def test_reflected_rotor_inertia_adds_exactly_jm_n_squared_qdd_at_the_joint():
    arm = nedyn.lecture_arm()
    t = np.linspace(0, 2, 201)
    traj = nedyn.quintic([0.0, 0.0], [1.0, -0.8], 2.0)
    q, qd, qdd = traj(t)
    duty = nedyn.duty_cycle(arm, t, q, qd, qdd)
    gear = {"ratio": 80, "efficiency_forward": 0.8, "efficiency_backward": 0.7}
    bare = duty.check({"joint2": {"gear": gear, "motor": {"peak_torque": 5.0}}})
    rotor = duty.check({"joint2": {"gear": gear, "motor": {"peak_torque": 5.0, "rotor_inertia": 3e-5}}})
    np.testing.assert_allclose(80 * (rotor.motor_torque[:, 1] - bare.motor_torque[:, 1]), 3e-5 * 80 ** 2 * qdd[:, 1],
                               rtol=1e-12, atol=1e-15)
    tau = duty.tau[:, 1]                                   # the joint torque (checked against Pinocchio elsewhere)
    driving = tau * qd[:, 1] >= 0
    expected = np.where(driving, tau / (80 * 0.8), tau * 0.7 / 80)
    np.testing.assert_allclose(bare.motor_torque[:, 1], expected, rtol=1e-12)
    assert driving.any() and not driving.all()           # both directions of power flow occur on this move
    assert np.isnan(bare.motor_torque[:, 0]).all()


def test_first_order_thermal_check_against_the_two_level_closed_form():
    """T = 2 T_c then nothing, the cycle repeated: theta_max = [u1 (1 - e1) + u2 (1 - e2) e1] / (1 - e1 e2)."""
    duty = piecewise([(2.0, 0.0, 100)], 0, 301)         # 2 N m over samples 0..99, then 0 N m
    t1, t2 = 99.5 * H, 300.5 * H                       # the time each level stands for (end samples: H / 2)
    expected = {}
    for tau_th in (1e-3, 1.0, 30.0, 1e7):
        check = duty.check({"axis": {"motor": {"rated_torque": 1.0, "thermal_time_constant": tau_th}}})
        e1, e2 = np.exp(-t1 / tau_th), np.exp(-t2 / tau_th)
        expected[tau_th] = 4.0 * (1 - e1) / (1 - e1 * e2)
        assert check.values["motor.thermal_time_constant"][0] == pytest.approx(expected[tau_th], rel=1e-9)
    assert expected[1e-3] == pytest.approx(4.0) and expected[1e7] == pytest.approx(4 * t1 / (t1 + t2), rel=1e-6)
    hot = duty.check({"axis": {"motor": {"rated_torque": 1.0, "thermal_time_constant": 30.0}}})
    rms = hot.utilisation["motor.rated_torque"][0]
    assert rms == pytest.approx(np.sqrt(4 * t1 / (t1 + t2)), rel=1e-12) and rms < 1
    assert hot.failures() == [("axis", "motor.thermal_time_constant", pytest.approx(expected[30.0], rel=1e-9))]
    assert expected[30.0] > 1                      # the rms holds, the winding does not: the cycle is too short


def test_torque_speed_curve_from_the_corner_speed():
    duty = piecewise([(1.0, 10.0, 100), (0.5, 30.0, 100)], 5, 5)     # output rpm = motor rpm (no gear)
    check = duty.check({"axis": {"motor": {"peak_torque": 1.2, "corner_speed": 20, "max_speed": 40}}})
    # available 1.2 N m up to 20 rpm, then 1.2 (40 - n) / 20: 0.6 N m at 30 rpm against 0.5 N m
    assert check.utilisation["motor.torque_speed"][0] == pytest.approx(max(1.0 / 1.2, 0.5 / 0.6), rel=1e-12)
    points = duty.check({"axis": {"motor": {"torque_speed": [[0, 1.2], [20, 1.2], [40, 0.0]]}}})
    assert points.utilisation["motor.torque_speed"][0] == check.utilisation["motor.torque_speed"][0]


def test_a_small_swing_gets_the_oscillating_life():
    """A = 10 deg at 0.5 Hz: n_1 = 30 cpm, theta = 10 deg; the catalogue's L_oc by hand."""
    t = np.arange(0.0, 8.0 + 1e-9, 1e-3)
    w, amplitude = 2 * np.pi * 0.5, np.radians(10.0)
    q, qd = amplitude * np.sin(w * t)[:, None], amplitude * w * np.cos(w * t)[:, None]
    wrench = np.zeros((t.size, 1, 6))
    wrench[:, 0, 0] = -2000.0                              # 2000 N radial, at the bearing centre: P_c = 2000 N
    duty = nedyn.duty_cycle(hub(), t, q, qd, np.zeros_like(q), f_ext=wrench, f_ext_axes="local")
    check = duty.check({"axis": {"bearing": {"dynamic_rating": 20000, "pitch_diameter": 0.1, "load_factor": 1.5,
                                             "required_life_h": 1e6}}})
    l_oc = 1e6 / (60 * 30) * (90 / 10) * (20000 / (1.5 * 2000)) ** (10 / 3)
    assert l_oc == pytest.approx(2_788_254.9, abs=0.1)
    assert check.bearing_life_h[0] == pytest.approx(l_oc, rel=1e-5)      # the sampled |qd| average: 1e-7 off
    assert check.oscillation_angle_deg[0] == pytest.approx(10.0, rel=1e-12)
    assert any("oscillating motion (half-angle theta = 10 deg" in note for note in check.notes)
    tiny = nedyn.duty_cycle(hub(), t, q / 5, qd / 5, np.zeros_like(q), f_ext=wrench, f_ext_axes="local")
    notes = tiny.check({"axis": {"bearing": {"dynamic_rating": 20000, "pitch_diameter": 0.1}}}).notes
    assert any("the swing 2 theta = 4 deg is below 5 deg" in note for note in notes)


def test_a_joint_that_does_not_move_gets_no_lives():
    duty = piecewise([(30.0, 1e-8, 200)], 5, 5)                    # |qd| about 1e-9 rad/s
    check = duty.check({"axis": {"gear": XARM_GEAR, "bearing": {"dynamic_rating": 20000, "pitch_diameter": 0.1}}})
    assert not check.moving[0] and np.isnan(check.gear_life_h[0]) and np.isnan(check.bearing_life_h[0])
    assert np.isnan(check.utilisation["gear.required_life_h"][0])
    assert any("not moving (max |qd| = 1.05e-09 <= 1e-06 rad/s" in note for note in check.notes)
    assert "not moving: no lives" in check.report()
