"""Checking identification logs, and velocities and accelerations from measured positions.

Derivatives come from a Savitzky-Golay filter (SciPy's ``savgol_filter``): a polynomial of
degree 4 fitted by least squares over a sliding window of ``smoothing`` seconds, centred on
each sample, so it has no phase lag (zero-phase), and differentiated analytically.  Over a
window much shorter than the motion's fastest period it leaves the motion intact (an
excitation trajectory's harmonics are below a few hertz) while it averages the quantisation
and sensor noise: with noise sigma on q the acceleration noise falls as the window's
length to the power 2.5.  The window's ends use the polynomial fitted to the first and
last window (``mode="interp"``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from nedyn.model.robot import Robot

POLYORDER = 4
MIN_SAMPLES = 50
# The sampling periods a log can have, s: the filter's coefficients scale with 1/step^2, which over- or
# underflows far outside this range (stamps around 1e300 s, or nanoseconds read as seconds)
MIN_STEP, MAX_STEP = 1e-9, 1e6


def check_log(robot: Robot, t: ArrayLike,
              arrays: Mapping[str, ArrayLike | None]) -> tuple[np.ndarray, dict[str, np.ndarray | None]]:
    """Validate time stamps and per-joint arrays of a log; return (t, {name: (N, n) array or None}).

    ``arrays`` maps names (``q``, ``tau``, ...) to array_like or None.  Raises ValueError naming
    the array and the problem: wrong shape, NaN or infinite values, too few samples,
    time stamps that do not increase.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t: expected shape (samples,), got {t.shape}")
    if t.size < MIN_SAMPLES:
        raise ValueError(f"t: {t.size} samples are too few for identification (need at least {MIN_SAMPLES}; "
                         "record a few seconds of excitation)")
    out: dict[str, np.ndarray | None] = {}
    for name, x in arrays.items():
        if x is None:
            out[name] = None
            continue
        x = np.asarray(x, dtype=float)
        if x.shape != (t.size, robot.n):
            raise ValueError(f"{name}: expected shape ({t.size}, {robot.n}) (one row per time stamp, "
                             f"one column per joint), got {x.shape}")
        bad = ~np.isfinite(x)
        if bad.any():
            row, col = np.argwhere(bad)[0]
            raise ValueError(f"{name}: NaN or infinite value at sample {row}, joint {col + 1}; "
                             "drop or repair those samples first")
        out[name] = x
    check_increasing(t)
    return t, out


def check_increasing(t: np.ndarray) -> None:
    """ValueError unless the time stamps ``t`` (s) are finite and increase, naming the first that does not."""
    if not np.all(np.isfinite(t)):
        raise ValueError(f"t: NaN or infinite time stamp at sample {int(np.argmax(~np.isfinite(t)))}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        order = "decrease throughout (a log written backwards?)" if np.all(dt < 0) else "must increase"
        raise ValueError(f"t: time stamps {order}, but t[{k + 1}] = {t[k + 1]:.6g} s follows "
                         f"t[{k}] = {t[k]:.6g} s; sort the log and remove repeated samples")


def uniform_step(t: np.ndarray, rtol: float = 1e-3) -> float:
    """The sampling period of evenly spaced, increasing stamps; ValueError when they are too few, not increasing,
    uneven (filters need a fixed step) or spaced outside MIN_STEP .. MAX_STEP."""
    if t.size < 2:
        raise ValueError(f"t: {t.size} time stamp{'s' * (t.size != 1)}; a sampling period needs at least two")
    check_increasing(t)
    dt = np.diff(t)
    step = float(np.median(dt))
    if not MIN_STEP <= step <= MAX_STEP:
        raise ValueError(f"t: time stamps {step:.3g} s apart; a sampling period from {MIN_STEP:g} to {MAX_STEP:g} s "
                         "is expected (time stamps in seconds)")
    worst = int(np.argmax(np.abs(dt - step)))
    if abs(dt[worst] - step) > rtol * step:
        raise ValueError(f"t: uneven time stamps (step {dt[worst]:.6g} s at sample {worst} against a median of "
                         f"{step:.6g} s); resample the log to a fixed rate (nedyn.read_log(..., resample=RATE), "
                         "--resample RATE), or give qd and qdd")
    return step


def window_length(step: float, smoothing: float) -> int:
    """Odd number of samples covering about ``smoothing`` seconds (at least POLYORDER + 3)."""
    w = max(round(smoothing / step), POLYORDER + 3)
    return w + 1 - w % 2


def derivatives(t: np.ndarray, q: np.ndarray, smoothing: float = 0.1,
                qd: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Smoothed positions, velocities and accelerations from sampled positions (zero-phase Savitzky-Golay).

    Parameters
    ----------
    t : (N,) evenly spaced time stamps (s)
    q : (N, n) joint positions (rad, m)
    smoothing : float
        Window of the filter (s); 0.1 s at 500 Hz is 51 samples.
    qd : (N, n), optional
        Measured velocities: when given, they are kept and only differentiated once for qdd.

    Returns
    -------
    q, qd, qdd : (N, n) each
    """
    if t.size < POLYORDER + 3:
        raise ValueError(f"t: {t.size} sample{'s' * (t.size != 1)} cannot give qd and qdd (the filter fits a "
                         f"degree-{POLYORDER} polynomial to at least {POLYORDER + 3}); record longer or give the rates")
    step = uniform_step(t)
    w = window_length(step, smoothing)
    if w > t.size:
        raise ValueError(f"t: {t.size} samples are fewer than the {w}-sample smoothing window "
                         f"({smoothing} s); record longer or pass a smaller smoothing")
    import scipy.signal  # here, not at import: scipy.signal pulls in scipy.stats and scipy.integrate

    kw = dict(window_length=w, polyorder=POLYORDER, delta=step, axis=0, mode="interp")
    qs = scipy.signal.savgol_filter(q, deriv=0, **kw)
    if qd is None:
        qd = scipy.signal.savgol_filter(q, deriv=1, **kw)
        qdd = scipy.signal.savgol_filter(q, deriv=2, **kw)
    else:
        qdd = scipy.signal.savgol_filter(qd, deriv=1, **kw)
    return qs, qd, qdd
