"""Two runs of one motion aligned: the shift to a fraction of a sample, the common span, the same-motion check;
Log.resample onto another log's stamps keeps the common span."""

import numpy as np
import pytest

import nedyn
from nedyn.logs.align import SAME_MOTION, align_runs, estimate_shift


def _motion(t):
    """A smooth three-joint motion (rad) with several frequencies, and a torque that follows it."""
    q = np.column_stack([0.8 * np.sin(1.3 * t) + 0.2 * np.sin(4.1 * t), 0.5 * np.cos(0.9 * t + 0.3),
                         0.3 * np.sin(2.7 * t) * np.cos(0.4 * t)])
    return q, 10.0 * q + 2.0


def _log(t, shift=0.0, noise=0.0, seed=0):
    q, tau = _motion(t - t[0] - shift)
    q = q + noise * np.random.default_rng(seed).normal(size=q.shape)
    return nedyn.Log(t=t, q=q, tau=tau, joint_names=("a", "b", "c"))


@pytest.mark.parametrize("shift", [0.007, -0.0123, 2.37 / 250])
def test_the_shift_is_found_to_a_fraction_of_a_sample(shift):
    t = np.arange(2501) / 250.0
    a, b = _log(t), _log(t + 812.5, shift=shift, noise=1e-5, seed=1)     # its own clock, the motion later
    found = estimate_shift(a.t - a.t[0], a.q, b.t - b.t[0], b.q)
    assert found == pytest.approx(shift, abs=2e-6)                      # 1/2000 of the 4 ms step


def test_aligned_runs_share_the_loaded_stamps_over_their_common_span():
    t = np.arange(2501) / 250.0
    loaded, unloaded = _log(t), _log(t[:-1] + 3000.0, shift=0.007)          # one sample shorter, 7 ms later
    a, b, info = align_runs(loaded, unloaded)
    np.testing.assert_array_equal(a.t, b.t)
    assert info["shift"] == pytest.approx(0.007, abs=1e-6)
    # the unloaded run covers loaded time [-0.007, 9.989]: the loaded samples at 9.992, 9.996, 10 fall outside
    assert info["dropped"] == (0, 3) and a.t[-1] == t[-4]
    q_true, tau_true = _motion(a.t)
    np.testing.assert_allclose(b.q, q_true, atol=1e-6)                      # the spline's error only
    np.testing.assert_allclose(b.tau, tau_true, atol=2e-3)                 # linear interpolation of the torque
    assert info["rms"].max() < 1e-6 and "shifted by 7 ms" in a.notes[-1]
    assert "(0 + 3 loaded samples outside it dropped)" in a.notes[-1]


def test_equal_stamps_and_no_shift_are_left_as_they_are():
    t = np.arange(1001) / 500.0
    loaded, unloaded = _log(t, noise=1e-6, seed=2), _log(t + 50e-6 + 100.0, noise=1e-6, seed=3)
    a, b, info = align_runs(loaded, unloaded)
    assert info["shift"] == 0.0
    np.testing.assert_array_equal(b.tau, unloaded.tau)                       # nothing interpolated
    np.testing.assert_array_equal(a.t, t)


def test_runs_that_are_not_the_same_motion_are_refused():
    t = np.arange(1001) / 250.0
    other = nedyn.Log(t=t, q=_motion(t)[0] * 1.1, tau=_motion(t)[1], joint_names=("a", "b", "c"))
    with pytest.raises(ValueError, match=r"tau_unloaded: the loaded and unloaded runs are not the same motion: "
                                         r"joint 'a' differs by 0\.0\d+ rad \(or m\) rms.*within 0\.01 rms"):
        align_runs(_log(t), other)
    assert SAME_MOTION == 0.01


def test_resample_onto_a_grid_beyond_the_log_keeps_the_common_span():
    t = np.arange(1000) / 250.0                  # ends one sample before the grid does
    log = _log(t).resample(t=np.arange(1001) / 250.0)
    assert log.t.size == 1000 and log.resampling["cut"] == (0, 1)
    assert "1 after the log's stamps" in log.notes[-1]
    with pytest.raises(ValueError, match="fewer than two points in common"):
        _log(t).resample(t=np.arange(10) / 250.0 + 100.0)
