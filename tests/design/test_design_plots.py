"""The design figures show what the checks use: a planted failing rating is red in the plot data, and
nothing else is; limits far beyond the data do not stretch the axes."""

import numpy as np
from matplotlib.colors import to_rgba
from matplotlib.text import Text

import nedyn
from nedyn.plotting.design import FAIL, plot_bearing_loads, plot_torque_speed

RED = to_rgba(FAIL)


def cycle():
    arm = nedyn.lecture_arm()
    t = np.linspace(0, 2, 201)
    q, qd, qdd = nedyn.quintic([0.0, 0.0], [1.0, -0.8], 2.0)(t)
    return nedyn.duty_cycle(arm, t, q, qd, qdd, offset=0.02)


def lines(fig):
    return [line for ax in fig.axes for line in ax.get_lines()]


def test_a_failing_torque_limit_is_red_and_the_passing_ones_are_not():
    duty = cycle()
    peak = float(duty.peak_torque[0])
    check = duty.check({"joint1": {"gear": {"repeated_peak_torque": 0.9 * peak, "momentary_peak_torque": 3 * peak,
                                            "estop_torque": 1.2 * peak}},
                        "joint2": {"gear": {"repeated_peak_torque": 2 * float(duty.peak_torque[1])}}})
    fig = plot_torque_speed(duty, check)
    by_label = {line.get_label().split(":")[0]: line for line in lines(fig) if not line.get_label().startswith("_")}
    failing = [line for line in lines(fig) if line.get_label().startswith("gear.repeated_peak_torque")
               and "FAILS" in line.get_label()]
    assert len(failing) == 1 and to_rgba(failing[0].get_color()) == RED
    others = [line for line in lines(fig) if "FAILS" not in line.get_label() and not line.get_label().startswith("_")]
    assert others and all(to_rgba(line.get_color()) != RED for line in others), [o.get_label() for o in others]
    assert "gear.momentary_peak_torque" in by_label
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert "FAILS: gear.repeated_peak_torque 1.11x" in titles[0] and "FAILS" not in titles[1]
    ax = fig.axes[0]
    assert ax.get_ylim()[1] < 3 * peak                  # the momentary limit (3x the data) does not stretch it
    named = [text for text in ax.findobj(Text) if text.get_text().startswith("1: joint1\nFAILS")]
    assert len(named) == 1 and to_rgba(named[0].get_color()) == RED


def test_the_torque_speed_panel_draws_the_averages_the_checks_compare():
    duty = cycle()
    check = duty.check({"joint1": {"gear": {"ratio": 50, "average_torque_limit": 2 * float(duty.average_torque[0])},
                                   "motor": {"rated_torque": 1.0, "peak_torque": 2.0}}})
    labels = [line.get_label() for line in lines(plot_torque_speed(duty, check))]
    assert any(label.startswith(f"T_av of the cycle: {duty.average_torque[0]:.4g} N m") for label in labels)
    rms = check.values["motor.rated_torque"][0] * 50
    assert any(label.startswith(f"rms motor torque x ratio: {rms:.4g} N m") for label in labels)
    assert "motor torque x ratio (motor checks)" in labels


def test_a_failing_bearing_limit_is_red_on_its_own_scale():
    duty = cycle()
    tilt = float(duty.peak_tilting[0])
    check = duty.check({"joint1": {"bearing": {"allowable_tilting_moment": 0.8 * tilt, "static_rating": 1e6,
                                               "pitch_diameter": 0.05, "offset": 0.02}}})
    fig = plot_bearing_loads(duty, check)
    tilting = fig.axes[2]                              # joint 1: axial, radial, tilting, P0
    drawn = [line for line in tilting.get_lines() if line.get_label() == "bearing.allowable_tilting_moment"]
    assert len(drawn) == 1 and to_rgba(drawn[0].get_color()) == RED
    assert any("FAILS" in text.get_text() and to_rgba(text.get_color()) == RED for text in tilting.texts)
    p0 = fig.axes[3]
    assert not [line for line in p0.get_lines() if line.get_label() == "bearing.static_rating"]   # off scale
    assert any("off scale" in text.get_text() for text in p0.texts)
    assert p0.get_ylim()[1] < 1e4                      # C0 / f_s = 6.7e5 N does not stretch the axis
