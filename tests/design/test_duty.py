"""Duty cycle and ratings check: the catalogues' averages and lives against hand calculations."""

import numpy as np
import pytest

import nedyn
from nedyn.design import catalogue

RPM = 2 * np.pi / 60          # rad/s per rpm
H = 0.01                      # sampling step of the piecewise-constant cycle (s)
# the catalogue-style cycle: (output torque N m, output speed rpm, duration s), then rest
SEGMENTS = [(150.0, 10.0, 0.2), (82.0, 20.0, 3.0), (130.0, 10.0, 0.3)]
# bearing loads in the same segments: radial N, axial N, tilting N m
BEARING = [(2000.0, 500.0, 100.0), (1000.0, 300.0, 50.0), (2200.0, 400.0, 120.0)]


def test_cubic_mean_torque_of_the_catalogue_example():
    torque, speed, dt = (np.array(v + (0.0,)) for v in zip(*SEGMENTS, strict=True))
    dt[-1] = 0.5                                              # the rest counts in no average but speed's
    by_hand = ((10 * 0.2 * 150 ** 3 + 20 * 3 * 82 ** 3 + 10 * 0.3 * 130 ** 3)
               / (10 * 0.2 + 20 * 3 + 10 * 0.3)) ** (1 / 3)
    assert by_hand == pytest.approx(89.4, abs=0.05)
    assert catalogue.average_torque(torque, speed, dt) == pytest.approx(by_hand, rel=1e-12)
    assert catalogue.average_speed(speed, dt) == pytest.approx((2 + 60 + 3) / 4.0, rel=1e-12)


def hub():
    """One massless revolute joint about z: its loads are exactly the reaction to the external wrench."""
    return nedyn.Robot(bodies=(nedyn.Body("hub", "axis", -1),), name="hub")


def piecewise_cycle():
    """Samples every H s, rest at both ends, each segment held for a whole number of samples."""
    rest = 10
    counts = [round(d / H) for *_, d in SEGMENTS]
    qd, wrench = [np.zeros(rest)], [np.zeros((rest, 6))]
    for (torque, rpm, _), (radial, axial, tilting), k in zip(SEGMENTS, BEARING, counts, strict=True):
        qd.append(np.full(k, rpm * RPM))
        # the environment pushes on the body; the joint answers with the opposite wrench
        wrench.append(np.tile([-radial, 0.0, -axial, -tilting, 0.0, -torque], (k, 1)))
    qd.append(np.zeros(rest))
    wrench.append(np.zeros((rest, 6)))
    qd, wrench = np.concatenate(qd)[:, None], np.concatenate(wrench)[:, None, :]
    t = H * np.arange(qd.shape[0])
    q = np.cumsum(qd, axis=0) * H
    return t, q, qd, wrench


def test_duty_cycle_of_the_piecewise_cycle():
    t, q, qd, wrench = piecewise_cycle()
    duty = nedyn.duty_cycle(hub(), t, q, qd, np.zeros_like(qd), f_ext=wrench, f_ext_axes="local")
    torque, rpm, dur = (np.array(v) for v in zip(*SEGMENTS, strict=True))
    t_av = (np.sum(rpm * dur * torque ** 3) / np.sum(rpm * dur)) ** (1 / 3)
    assert duty.average_torque[0] == pytest.approx(t_av, rel=1e-9)
    assert duty.peak_torque[0] == pytest.approx(150.0) and 0.1 <= duty.peak_torque_time[0] <= 0.3
    assert duty.rms_torque[0] == pytest.approx(np.sqrt(np.sum(dur * torque ** 2) / t[-1]), rel=1e-9)
    assert duty.average_speed[0] == pytest.approx(np.sum(rpm * dur) * RPM / t[-1], rel=1e-9)
    assert duty.peak_speed[0] == pytest.approx(20 * RPM)
    assert duty.peak_power[0] == pytest.approx(max(torque * rpm * RPM))
    assert duty.peak_radial[0] == pytest.approx(2200.0) and duty.peak_axial[0] == pytest.approx(500.0)
    assert duty.peak_tilting[0] == pytest.approx(120.0)
    table = duty.table()
    assert list(table["joint"]) == ["axis"] and float(np.asarray(table["peak_torque"])[0]) == pytest.approx(150.0)


RATINGS = {"axis": {
    "gear": {"ratio": 100, "rated_torque": 120.0, "rated_input_speed": 2000, "rated_life_h": 7000,
             "average_torque_limit": 100.0, "repeated_peak_torque": 140.0, "required_life_h": 5000},
    "bearing": {"dynamic_rating": 25000.0, "static_rating": 30000.0, "pitch_diameter": 0.1,
                "load_factor": 1.2, "required_life_h": 20000},
    "motor": {"peak_torque": 2.0}}}


def test_ratings_check_lives_and_utilisations_by_hand():
    t, q, qd, wrench = piecewise_cycle()
    duty = nedyn.duty_cycle(hub(), t, q, qd, np.zeros_like(qd), f_ext=wrench, f_ext_axes="local")
    check = duty.check(RATINGS)
    torque, rpm, dur = (np.array(v) for v in zip(*SEGMENTS, strict=True))
    radial, axial, tilting = (np.array(v) for v in zip(*BEARING, strict=True))
    cycle = t[-1]                                    # rests included: the life is in hours of this cycle
    t_av = (np.sum(rpm * dur * torque ** 3) / np.sum(rpm * dur)) ** (1 / 3)
    n_out = np.sum(rpm * dur) / cycle                # rpm, time-weighted
    gear_life = 7000 * (2000 / (100 * n_out)) * (120 / t_av) ** 3
    assert check.gear_life_h[0] == pytest.approx(gear_life, rel=1e-9)

    def mean(x):
        return (np.sum(rpm * dur * x ** (10 / 3)) / np.sum(rpm * dur)) ** 0.3

    fr, fa, m = mean(radial), mean(axial), mean(tilting)
    assert fa / (fr + 2 * m / 0.1) <= 1.5                          # so x = 1, y = 0.45
    p_c = 1.0 * (fr + 2 * m / 0.1) + 0.45 * fa
    bearing_life = 1e6 / (60 * n_out) * (25000 / (1.2 * p_c)) ** (10 / 3)
    assert check.bearing_life_h[0] == pytest.approx(bearing_life, rel=1e-9)
    p0 = max(radial + 2 * tilting / 0.1 + 0.44 * axial)            # the loads act together within a segment
    assert check.static_safety[0] == pytest.approx(30000 / p0, rel=1e-12)
    u = check.utilisation
    assert u["gear.average_torque_limit"][0] == pytest.approx(t_av / 100, rel=1e-9)     # T_A, not T_N
    assert u["gear.repeated_peak_torque"][0] == pytest.approx(150 / 140)             # fails
    assert u["gear.required_life_h"][0] == pytest.approx(5000 / gear_life, rel=1e-9)
    assert u["bearing.static_rating"][0] == pytest.approx(1.5 * p0 / 30000, rel=1e-12)   # default f_s >= 1.5
    assert u["motor.peak_torque"][0] == pytest.approx(150 / 100 / 2.0)
    assert np.isnan(u["gear.max_input_speed"][0]) and np.isnan(u["motor.max_speed"][0])
    assert not check.passed and check.limiting == ["gear.repeated_peak_torque"]
    assert [f[1] for f in check.failures()] == ["gear.repeated_peak_torque"]
    report = check.report()
    assert "FAILED" in report and "gear.max_input_speed" in report       # says what was not checked
    relaxed = {"axis": {**RATINGS["axis"], "gear": {**RATINGS["axis"]["gear"], "repeated_peak_torque": 160.0}}}
    assert duty.check(relaxed).passed


def test_dynamic_equivalent_load_switches_factors_above_the_axial_ratio():
    # F_a / (F_r + 2M/d_p) = 4000 / (1000 + 2*50/0.1) = 2 > 1.5: x = y = 0.67
    assert catalogue.dynamic_equivalent_load(4000.0, 1000.0, 50.0, 0.1) == pytest.approx(0.67 * 2000 + 0.67 * 4000)
    assert catalogue.dynamic_equivalent_load(2000.0, 1000.0, 50.0, 0.1) == pytest.approx(2000 + 0.45 * 2000)


def test_rates_from_positions_by_the_identification_filter():
    arm = nedyn.planar_2r(m1=2, m2=1, l1=1, l2=0.8)
    t = np.arange(0, 4, 0.002)
    w = 2 * np.pi * 0.5
    q = np.stack([0.8 * np.sin(w * t), 0.5 * np.cos(w * t)], axis=1)
    qd = np.stack([0.8 * w * np.cos(w * t), -0.5 * w * np.sin(w * t)], axis=1)
    qdd = -w ** 2 * q
    exact = nedyn.duty_cycle(arm, t, q, qd, qdd)
    estimated = nedyn.duty_cycle(arm, t, q)
    np.testing.assert_allclose(estimated.peak_torque, exact.peak_torque, rtol=1e-4)
    np.testing.assert_allclose(estimated.average_torque, exact.average_torque, rtol=1e-4)
    np.testing.assert_allclose(estimated.qdd, qdd, atol=1e-3 * np.abs(qdd).max())   # window ends: 7e-4
    tau = nedyn.inverse_dynamics(arm, q, qd, qdd)
    np.testing.assert_allclose(exact.peak_torque, np.abs(tau).max(axis=0), rtol=1e-12)


@pytest.mark.parametrize("ratings, message", [
    ({"elbow": {"gear": {"ratio": 100}}}, "no joint named 'elbow'"),
    ({"axis": {"gear": {"rated_torque": 0}}}, "gear.rated_torque: must be positive"),
    ({"axis": {"bearing": {"static_rating": -5, "pitch_diameter": 0.1}}}, "bearing.static_rating: must be positive"),
    ({"axis": {"gear": {"rated_torq": 5}}}, r"unknown key gear.rated_torq \(did you mean gear.rated_torque\?"),
    ({"axis": {"gear": {"limit_for_average_torque": 49}}}, "did you mean gear.average_torque_limit"),
    ({"axis": {"brake": {"torque": 5}}}, "did you mean brake.holding_torque"),
    ({"axis": {"clutch": {"torque": 5}}}, "unknown table 'clutch'"),
    ({"axis": {"gear": {"estop_torque": 9, "estop_deceleration": 20}}}, "not both"),
    ({"axis": {"motor": {"torque_speed": [[0, 2], [0, 1]]}}}, "speeds must start at 0 or more and increase"),
    ({"axis": {"motor": {"torque_speed": [1, 2]}}}, r"expected at least two \[speed rpm, torque N m\] pairs"),
    ({"axis": {"gear": {"max_input_speed": 3000}}}, "gear.max_input_speed needs gear.ratio"),
    ({"axis": {"gear": {"ratio": "100"}}}, "expected a number"),
    ({"axis": {"gear": {"efficiency": 1.2}}}, r"in \(0, 1\]"),
])
def test_bad_ratings_are_named(ratings, message):
    t, q, qd, wrench = piecewise_cycle()
    duty = nedyn.duty_cycle(hub(), t, q, qd, np.zeros_like(qd), f_ext=wrench, f_ext_axes="local")
    with pytest.raises(ValueError, match=message):
        duty.check(ratings)


def test_ratings_from_a_toml_file(tmp_path):
    t, q, qd, wrench = piecewise_cycle()
    duty = nedyn.duty_cycle(hub(), t, q, qd, np.zeros_like(qd), f_ext=wrench, f_ext_axes="local")
    path = tmp_path / "r.toml"
    path.write_text('[axis.gear]\nrepeated_peak_torque = 160.0\n')
    check = duty.check(str(path))
    assert check.passed and check.utilisation["gear.repeated_peak_torque"][0] == pytest.approx(150 / 160)
    path.write_text('[axis.gear]\nrepeated_peak_torque = \n')
    with pytest.raises(ValueError, match="not valid TOML"):
        duty.check(str(path))


def test_bad_motion_is_named():
    arm = nedyn.planar_2r()
    t = np.linspace(0, 1, 100)
    with pytest.raises(ValueError, match=r"q: expected shape \(100, 2\)"):
        nedyn.duty_cycle(arm, t, np.zeros((100, 3)))
    with pytest.raises(ValueError, match="qd: give qd with qdd"):
        nedyn.duty_cycle(arm, t, np.zeros((100, 2)), qdd=np.zeros((100, 2)))
    with pytest.raises(ValueError, match="t: time stamps must be finite and increasing"):
        nedyn.duty_cycle(arm, t[::-1], np.zeros((100, 2)))
