"""Ratings outside the range a rating can have, and bearing offsets beyond any joint, are refused by name
before anything is computed (they over- or underflowed the checks: 'every given rating holds' with a
gear ratio of 1e-320, matplotlib's 'arange: cannot compute length' for a pitch diameter of 1e308)."""

import warnings

import numpy as np
import pytest

import nedyn
from nedyn.design.ratings import parse_ratings


@pytest.fixture(scope="module")
def duty():
    t = np.arange(0, 2.0, 0.01)
    q = np.stack([0.8 * np.sin(np.pi * t), 0.5 * np.cos(np.pi * t)], axis=1)
    return nedyn.duty_cycle(nedyn.lecture_arm(), t, q)


@pytest.mark.parametrize("ratings, message", [
    ({"joint1": {"gear": {"ratio": 1e-320, "max_input_speed": 3000}}},
     r"joint 'joint1': gear.ratio: 1e-320 is outside 1e-06 .. 1e\+09, the range a rating can have"),
    ({"joint1": {"bearing": {"static_rating": 5000, "pitch_diameter": 1e308}}},
     r"joint 'joint1': bearing.pitch_diameter: 1e\+308 is outside 1e-06 .. 1e\+09"),
    ({"joint1": {"gear": {"ratio": 100, "efficiency": 1e-300}, "motor": {"peak_torque": 3}}},
     r"gear.efficiency: 1e-300 is outside 1e-06 .. 1"),
    ({"joint1": {"bearing": {"offset": 1e300}}}, r"bearing.offset: 1e\+300 is outside -1000 .. 1000"),
    ({"joint2": {"bearing": {"load_factor": 1e12, "dynamic_rating": 1e4, "pitch_diameter": 0.1}}},
     r"bearing.load_factor: 1000000000000.0 is outside 1 .. 1e\+09"),
])
def test_a_rating_outside_its_range_is_refused(duty, ratings, message):
    with pytest.raises(ValueError, match=message):
        duty.check(ratings)


def test_ratings_at_the_ends_of_the_range_compute_finite_checks_without_warnings(duty):
    ratings = {"joint1": {"gear": {"ratio": 1e-6, "max_input_speed": 1e9, "efficiency": 1e-6},
                          "motor": {"peak_torque": 1e-6, "max_speed": 1e9},
                          "bearing": {"static_rating": 1e9, "pitch_diameter": 1e-6, "offset": -1e3}}}
    assert set(parse_ratings(duty.robot, ratings)) == {0}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check = duty.check(ratings)
    values = np.concatenate([u[np.isfinite(u)] for u in check.utilisation.values()])
    assert values.size and np.all(np.isfinite(values))
    tau, qd = duty.tau[:, 0], duty.qd[:, 0]
    # the motor's torque through ratio and efficiency: divided by it when the motor drives, times it when driven
    motor = np.where(tau * qd >= 0, np.abs(tau) / (1e-6 * 1e-6), np.abs(tau) * 1e-6 / 1e-6)
    assert check.utilisation["motor.peak_torque"][0] == pytest.approx(motor.max() / 1e-6)


@pytest.mark.parametrize("offset", [1e300, -1e4, [0.0, 2e3]])
def test_a_bearing_offset_beyond_any_joint_is_named(offset):
    t = np.arange(0, 1.0, 0.01)
    with pytest.raises(ValueError, match=r"^offset: a bearing centre -?[0-9e+.]+ m along the joint axis; at most "
                                         r"1000 m either way"):
        nedyn.duty_cycle(nedyn.lecture_arm(), t, np.zeros((100, 2)), offset=offset)
