"""Rates estimated from positions: stamps that cannot give them are refused, naming t and the rule."""

import numpy as np
import pytest

from nedyn.logs.signals import derivatives, uniform_step


def _q(t):
    return np.stack([np.sin(t), np.cos(2 * t)], axis=1)


@pytest.mark.parametrize("t, message", [
    (np.zeros(100), r"^t: time stamps must increase, but t\[1\] = 0 s follows t\[0\] = 0 s"),   # was ZeroDivision
    (1.0 - 0.01 * np.arange(100), r"^t: time stamps decrease throughout \(a log written backwards\?\), but "
                                  r"t\[1\] = 0.99 s follows t\[0\] = 1 s"),       # was "uneven (step -0.01 ...)"
    (np.array([0.0]), r"^t: 1 sample cannot give qd and qdd \(the filter fits a degree-4 polynomial to at least 7\); "
                      r"record longer or give the rates"),   # was "argmax of an empty sequence"
    (np.linspace(1e300, 2e300, 100), r"^t: time stamps 1.01e\+298 s apart; a sampling period from 1e-09 to 1e\+06 s "
                                     r"is expected \(time stamps in seconds\)"),     # was scipy's OverflowError
    (np.arange(100) * 1e-12, r"^t: time stamps 1e-12 s apart; a sampling period from 1e-09"),
    (np.array([0, 0.1, 0.2, 0.3, 0.4, 0.1, 0.6, 0.7]), r"^t: time stamps must increase, but t\[5\] = 0.1 s follows"),
])
def test_stamps_that_cannot_give_rates_are_named(t, message):
    with pytest.raises(ValueError, match=message):
        derivatives(t, _q(t))


def test_the_checks_leave_good_stamps_alone():
    """A second-order polynomial is differentiated exactly by the degree-4 filter (the oracle: its derivatives)."""
    for step in (1e-9, 1e-3, 1.0, 1e6):
        t = np.arange(60) * step
        q = np.stack([2 * (t / step) ** 2, t / step], axis=1)
        _, qd, qdd = derivatives(t, q, smoothing=7 * step)
        np.testing.assert_allclose(qd[:, 0], 4 * t / step ** 2, rtol=1e-9, atol=1e-9 / step)
        np.testing.assert_allclose(qdd[:, 0], 4 / step ** 2, rtol=1e-8)
    assert uniform_step(np.arange(7) * 0.5) == 0.5
    with pytest.raises(ValueError, match=r"^t: 1 time stamp; a sampling period needs at least two"):
        uniform_step(np.array([0.0]))
